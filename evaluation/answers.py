"""The dataset's answer templates on the evaluation side: parsing answers and writing them.

A dataset records its template set in ``dataset.json`` (``template_set.source``); when that file is
gone the packaged default set is used. :func:`answer_parser` matches those sentences first;
:func:`template_answer` writes the answer a classifier (the baseline) gives for a predicted class.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from evaluation.parsing import AnswerParser
from failgen_core.dataset.vocabulary import FAILURE_TYPES
from failgen_core.qa.templates import TemplateError, TemplateSet, load_templates, neutral_values

__all__ = ["answer_parser", "dataset_templates", "failure_sentences", "subtask_clause", "template_answer"]

_QUESTION_CLAUSE = re.compile(r"Did the robot successfully (.+?)\? Answer yes or no", re.DOTALL)


def dataset_templates(root: Path) -> TemplateSet:
    """The template set recorded in ``root/dataset.json``, else the packaged default."""
    try:
        meta = json.loads((Path(root) / "dataset.json").read_text(encoding="utf-8"))
        tset = meta.get("template_set") if isinstance(meta, dict) else None
        source = tset.get("source") if isinstance(tset, dict) else None
        if isinstance(source, str) and Path(source).is_file():
            return load_templates(source)
    except (OSError, ValueError, TemplateError):
        pass
    return load_templates(None)


def failure_sentences(templates: TemplateSet, failure_type: str) -> tuple[str, ...]:
    """Every answer template that names ``failure_type``: the terse one, each descriptive and
    commanded paraphrase, and each ``earlier_cause`` answer with the type's cause clause in it.

    The seed picks any of these for an answer, so a parser must know them all.
    """
    variants = templates.variants(failure_type)
    if variants is None:
        raise ValueError(f"template set {templates.name!r} has no answers for failure type {failure_type!r}")
    sentences = [variants.terse, *variants.all_descriptive(), *variants.commanded]
    if variants.cause:
        # The cause clause may itself hold braces ({object}); splicing it in keeps them placeholders.
        sentences += [answer.replace("{cause}", variants.cause) for answer in templates.earlier_cause]
    return tuple(dict.fromkeys(sentences))


def answer_parser(templates: TemplateSet) -> AnswerParser:
    """A parser that recognises every failure sentence of this template set (:func:`failure_sentences`)."""
    return AnswerParser.from_templates({t: failure_sentences(templates, t) for t in FAILURE_TYPES})


def subtask_clause(question: str) -> str:
    """The sub-task clause of one of our questions ("pick up the red block"), or "do the sub-task"."""
    match = _QUESTION_CLAUSE.search(question)
    return match.group(1).strip() if match else "do the sub-task"


def template_answer(templates: TemplateSet, predicted: str, question: str) -> str:
    """The answer for a predicted class: "yes", "after_failure" or a failure type.

    The sub-task clause comes from the question; what a classifier cannot know (the sampled
    parameters, the objects, what the frames show) gets the neutral words of
    :func:`~failgen_core.qa.templates.neutral_values`, so no placeholder is left unfilled.
    """
    if predicted == "yes":
        key, variant = "success", "descriptive"
    elif predicted == "after_failure":
        key, variant = "after_failure", "terse"
    else:
        key, variant = predicted, "descriptive"
    values = {**neutral_values(key), "subtask_text": subtask_clause(question)}
    return templates.template(key, variant).format_map(values)
