"""Question and answer text of the QA pairs: questions, labels and answer templates.

Typical use by the generation runner, per episode and sub-task k::

    texts = [choose_paraphrase(p, seed=seed, subtask=j) for j, p in enumerate(paraphrases)]
    question = build_question(paraphrases[k], seed=seed, subtask=k,
                              camera_order=cameras, num_frames=K + 1)
    label = label_for(k, failed_subtask)
    context = AnswerContext(subtask_text=texts[k], params=params, object_descriptions=descriptions,
                            subtask_texts=texts, subtask=k, failed_subtask=failed_subtask)
    explanation, terse = templates.answer_pair(label=label, failure_type=failure_type, context=context)
"""

from __future__ import annotations

from failgen_core.qa.labels import answer_label, label_for
from failgen_core.qa.questions import build_question, choose_paraphrase
from failgen_core.qa.templates import (
    DEFAULT_TEMPLATES_PATH,
    FAILURE_TYPES,
    PLACEHOLDERS,
    AnswerContext,
    TemplateError,
    TemplateSet,
    Variants,
    describe_object,
    format_angle,
    format_distance,
    load_templates,
    placeholder_values,
)

TERSE_ONLY_TEMPLATES_PATH = DEFAULT_TEMPLATES_PATH.with_name("terse_only.yaml")

__all__ = [
    "DEFAULT_TEMPLATES_PATH",
    "FAILURE_TYPES",
    "PLACEHOLDERS",
    "TERSE_ONLY_TEMPLATES_PATH",
    "AnswerContext",
    "TemplateError",
    "TemplateSet",
    "Variants",
    "answer_label",
    "build_question",
    "choose_paraphrase",
    "describe_object",
    "format_angle",
    "format_distance",
    "label_for",
    "load_templates",
    "placeholder_values",
]
