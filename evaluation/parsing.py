"""Reading a predicted answer back: its yes/no label and the failure type it names.

Label (AHA's rule): the text before the first comma, stripped and lower-cased;
"yes" and "no" are labels, anything else ("yes.", "maybe") is no label. The failure type is read
first by matching the dataset's own answer templates (a predictor trained on them answers in their
words), then by the failure-type specs' phrases over the text with sub-task clauses masked out (sub-task
texts such as "let go of the cube" contain failure words): the same phrases ``failatlas check`` and
the importers read (:func:`failgen_core.dataset.vocabulary.keyword_failure_type`).
"""

from __future__ import annotations

import re
import string
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache

from failgen_core.dataset.vocabulary import TYPE_PRIORITY, keyword_failure_type, named_failure_types

__all__ = ["LABEL_RULE", "AnswerParser", "aha_word", "parse_label", "parse_failure_type"]

LABEL_RULE = "aha: text before the first comma, stripped, lower-cased; yes/no else no label"


def aha_word(text: str) -> str:
    """The word before the first comma, stripped and lower-cased (AHA's binary-success reading)."""
    return text.split(",", 1)[0].strip().lower()


def parse_label(text: str) -> str | None:
    """``"yes"`` / ``"no"`` read with AHA's rule, or None when the text starts with neither."""
    word = aha_word(text)
    return word if word in ("yes", "no") else None


def _template_regex(template: str) -> re.Pattern[str]:
    parts = []
    for literal, name, _spec, _conv in string.Formatter().parse(template):
        parts.append(re.escape(literal))
        if name is not None:
            parts.append(r".+?")
    return re.compile("".join(parts), flags=re.IGNORECASE | re.DOTALL)


@dataclass(frozen=True)
class AnswerParser:
    """Parses answers; matches the given failure templates first, then keyword patterns.

    Build one with :meth:`from_templates` from a template set's failure sentences.
    """

    templates: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # failure type -> sentences

    @classmethod
    def from_templates(cls, failures: Mapping[str, Iterable[str]]) -> AnswerParser:
        """A parser for these failure sentences (failure type -> template strings)."""
        return cls({t: tuple(v) for t, v in failures.items()})

    def failure_type(self, text: str) -> str | None:
        """The failure type an answer names, or None (a "yes" answer names none)."""
        if parse_label(text) == "yes":
            return None
        stripped = text.strip()
        matched = [t for t, sentences in self.templates.items()
                   if any(_compiled_template(s).fullmatch(stripped) for s in sentences)]
        if len(matched) == 1:
            return matched[0]
        if len(matched) > 1:
            # Paraphrases of sibling types can share their wording ("the gripper was {distance}
            # {direction} of where it should have been" is both an x and a y answer): the words the
            # slots were filled with decide, among the matched types only, so a measured outcome
            # that happens to name another type ("3 cm to the left of its target") cannot win.
            named = named_failure_types(stripped, mask_subtasks=True)
            among = [t for t in TYPE_PRIORITY if t in matched and t in named]
            if among:
                return among[0]
        return keyword_failure_type(stripped)


@lru_cache(maxsize=512)
def _compiled_template(template: str) -> re.Pattern[str]:
    return _template_regex(template)


def parse_failure_type(text: str) -> str | None:
    """The failure type an answer names (the specs' phrases only), or None."""
    return AnswerParser().failure_type(text)

