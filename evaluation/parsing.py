"""Reading a predicted answer back: its yes/no label and the failure type it names.

Label (AHA's rule, PITFALLS "Metrics"): the text before the first comma, stripped and lower-cased;
"yes" and "no" are labels, anything else ("yes.", "maybe") is no label. The failure type is read
first by matching the dataset's own answer templates (a predictor trained on them answers in their
words), then by keyword patterns over the text with sub-task clauses masked out (sub-task texts such
as "let go of the cube" contain failure words).
"""

from __future__ import annotations

import re
import string
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache

from failgen_core.vocabulary import FAILURE_TYPES

__all__ = ["LABEL_RULE", "AnswerParser", "aha_word", "parse_label", "parse_failure_type"]

LABEL_RULE = "aha: text before the first comma, stripped, lower-cased; yes/no else no label"


def aha_word(text: str) -> str:
    """The word before the first comma, stripped and lower-cased (AHA's binary-success reading)."""
    return text.split(",", 1)[0].strip().lower()


def parse_label(text: str) -> str | None:
    """``"yes"`` / ``"no"`` read with AHA's rule, or None when the text starts with neither."""
    word = aha_word(text)
    return word if word in ("yes", "no") else None


# Keyword patterns per failure type (lower-cased text, sub-task clauses masked).
_PATTERNS: dict[str, tuple[str, ...]] = {
    "grasp": (r"never closed", r"did not close", r"didn't close", r"failed to grasp", r"(?:no|missed the) grasp",
              r"came away empty", r"not grasp", r"never (?:grasped|gripped)"),
    "slip": (r"\bslip", r"\blet go\b", r"\bdropped\b", r"fell (?:out|from)", r"released (?:the|it) too early"),
    "translation_x": (r"along the x\b", r"\bx[- ]axis\b(?!.*\brot)", r"forward \(away", r"backward \(toward",
                      r"too far (?:forward|backward)"),
    "translation_y": (r"along the y\b", r"\by[- ]axis\b", r"to the (?:left|right) of where", r"(?:left|right) of where it should"),
    "translation_z": (r"along the z\b", r"\bz[- ]axis\b", r"wrong height", r"too (?:high|low)\b", r"too far (?:up|down)"),
    "rotation_x": (r"\broll(?:ed)?\b",),
    "rotation_y": (r"\bpitch(?:ed)?\b",),
    "rotation_z": (r"\byaw(?:ed)?\b", r"about the vertical axis"),
    "no_rotation": (r"did not (?:turn|rotate)", r"didn't (?:turn|rotate)", r"instead of turning",
                    r"kept the orientation", r"new orientation", r"without (?:turning|rotating)"),
    "wrong_sequence": (r"wrong order", r"out of order", r"wrong sequence", r"before it had done"),
    "wrong_object": (r"wrong object", r"instead of the", r"went for the"),
}
_COMPILED = {t: re.compile("|".join(f"(?:{p})" for p in ps)) for t, ps in _PATTERNS.items()}
_QUOTED = re.compile(r'"[^"]*"')
_CLAUSE = re.compile(
    r"\b(?:failed to|could not|managed to|tried to|fail to)\s[^,.;:!?\"]*?(?=\s+because\b|\s+so\b|[,.;:!?\"]|$)"
)
# Order of preference when several types match (the more specific first).
_PRIORITY = ("wrong_sequence", "wrong_object", "no_rotation", "rotation_x", "rotation_y", "rotation_z",
             "translation_x", "translation_y", "translation_z", "slip", "grasp")


def _keyword_type(text: str) -> str | None:
    lowered = _CLAUSE.sub(" ", _QUOTED.sub(" ", text.lower()))
    for t in _PRIORITY:
        if _COMPILED[t].search(lowered):
            return t
    return None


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
        return _keyword_type(stripped)


@lru_cache(maxsize=512)
def _compiled_template(template: str) -> re.Pattern[str]:
    return _template_regex(template)


def parse_failure_type(text: str) -> str | None:
    """The failure type an answer names (keyword patterns only), or None."""
    return AnswerParser().failure_type(text)


assert set(_PATTERNS) == set(FAILURE_TYPES) == set(_PRIORITY), "every failure type needs patterns"
