"""The dataset's answer templates on the evaluation side: parsing answers and writing them.

A dataset records its template set in ``dataset.json`` (``template_set.source``); when that file is
gone the packaged default set is used. :func:`answer_parser` matches those sentences first;
:func:`template_answer` writes the answer a classifier (the baseline) gives for a predicted class.
"""

from __future__ import annotations

import json
import re
import string
from pathlib import Path

from evaluation.parsing import AnswerParser
from failgen_core.qa.templates import TemplateError, TemplateSet, load_templates
from failgen_core.vocabulary import FAILURE_TYPES

__all__ = ["answer_parser", "dataset_templates", "subtask_clause", "template_answer"]

# Values for placeholders a classifier cannot know (the sampled parameters, the objects).
_UNKNOWN = {
    "object": "object", "distance": "a few centimetres", "direction": "off target", "axis": "one",
    "angle": "a wrong angle", "angle_name": "angle", "rotation_direction": "the wrong way",
    "fail_after": "a few", "fail_after_steps": "a few steps", "previous_keyframe": "the previous keyframe",
    "previous_subtask": "the previous step", "first_subtask": "the earlier step", "second_subtask": "a later step",
    "original": "target object", "alternative": "other object", "failed_subtask_text": "an earlier sub-task",
}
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


def answer_parser(templates: TemplateSet) -> AnswerParser:
    """A parser that recognises this template set's failure sentences."""
    return AnswerParser.from_templates(
        {t: (templates.template(t, "terse"), templates.template(t, "descriptive")) for t in FAILURE_TYPES}
    )


def subtask_clause(question: str) -> str:
    """The sub-task clause of one of our questions ("pick up the red block"), or "do the sub-task"."""
    match = _QUESTION_CLAUSE.search(question)
    return match.group(1).strip() if match else "do the sub-task"


class _Fill(dict):
    def __missing__(self, key: str) -> str:
        return _UNKNOWN.get(key, key.replace("_", " "))


def template_answer(templates: TemplateSet, predicted: str, question: str) -> str:
    """The answer for a predicted class: "yes", "after_failure" or a failure type.

    The sub-task clause comes from the question; parameters a classifier cannot know get neutral words.
    """
    fill = _Fill(subtask_text=subtask_clause(question))
    if predicted == "yes":
        template = templates.template("success", "descriptive")
    elif predicted == "after_failure":
        template = templates.template("after_failure", "terse")
    else:
        template = templates.template(predicted, "descriptive")
    return string.Formatter().vformat(template, (), fill)
