"""The shared vocabulary of DESIGN.md section 2: failure types, AHA failure modes, answer words.

A light module (no simulation imports) that every package may use: the generator, the importers,
the store and the consistency checks read labels and failure types out of answer texts with the
same definitions (:func:`answer_word`, :func:`named_failure_types`).
"""

from __future__ import annotations

import re

# The 11 failure types grouped in AHA's 7 failure modes.
FAILURE_MODES: dict[str, str] = {
    "grasp": "no_grasp",
    "slip": "slip",
    "translation_x": "translation",
    "translation_y": "translation",
    "translation_z": "translation",
    "rotation_x": "rotation",
    "rotation_y": "rotation",
    "rotation_z": "rotation",
    "no_rotation": "no_rotation",
    "wrong_sequence": "wrong_action",
    "wrong_object": "wrong_object",
}
FAILURE_TYPES: tuple[str, ...] = tuple(FAILURE_MODES)
MODES: tuple[str, ...] = tuple(dict.fromkeys(FAILURE_MODES.values()))
NOMINAL = "none"  # failure_type and failure_mode of a nominal episode
# failure_type (and failure_mode) of a QA pair whose answer says "no" but names no failure type
# this vocabulary knows: imported data (failgen_core/importers). Checks never read it as a contradiction.
UNKNOWN = "unknown"

# Phrases that clearly name a failure type in an answer text (lower-cased). They cover the
# default templates (failgen_core/qa/default.yaml) and common paraphrases; a test checks that
# every default template names its own type and no other. ``failatlas check`` and the importers
# (failgen_core/importers) read failure types out of answer texts with these same patterns.
TYPE_PATTERNS: dict[str, tuple[str, ...]] = {
    "grasp": (
        r"never (?:closed|closes|grasped|grasps|gripped)", r"(?:did not|didn't|does not|doesn't) (?:close|grasp|grip)\b",
        r"without (?:closing|grasping|gripping)", r"\bno grasp\b", r"came away empty", r"empty[- ]handed",
        r"(?:stayed|remained) open",
    ),
    "slip": (
        r"\bslip", r"slid (?:out|from|off)", r"\bdropped\b", r"\bfell\b", r"lost (?:its |the )?(?:grip|hold)",
        r"\blet go\b", r"released .{0,40}too (?:early|soon)",
    ),
    "translation_x": (
        r"(?:along|in|on) (?:the )?x(?:[- ]?axis| direction)?\b", r"\bx[- ]offset", r"offset in x\b",
        r"\b(?:mm|cm|m) (?:forward|backward)s?\b", r"too far (?:forward|backward|back)s?\b",
    ),
    "translation_y": (
        r"(?:along|in|on) (?:the )?y(?:[- ]?axis| direction)?\b", r"\by[- ]offset", r"offset in y\b",
        r"\b(?:mm|cm|m) to the (?:left|right)\b", r"too far (?:to the )?(?:left|right|sideways)\b",
    ),
    "translation_z": (
        r"(?:along|in|on) (?:the )?z(?:[- ]?axis| direction)?\b", r"\bz[- ]offset", r"offset in z\b",
        r"too far (?:up|down)\b", r"too (?:high|low)\b", r"wrong height",
    ),
    "rotation_x": (
        r"\broll\b(?! (?:off|away|over|out))", r"\brolled (?:by )?\d", r"(?:about|around) (?:the )?x(?:[- ]?axis)?\b",
    ),
    "rotation_y": (r"\bpitch(?:ed)?\b", r"(?:about|around) (?:the )?y(?:[- ]?axis)?\b"),
    "rotation_z": (
        r"\byaw(?:ed)?\b", r"(?:about|around) (?:the )?(?:z(?:[- ]?axis)?|vertical axis)\b",
    ),
    "no_rotation": (
        r"(?:did not|didn't|does not|doesn't|never) (?:rotate|turn|re-?orient)", r"instead of (?:rotating|turning)",
        r"without (?:rotating|turning|re-?orienting)", r"\bno rotation\b",
        r"kept (?:its|the) (?:previous |old |earlier |same |last |prior )?(?:orientation|rotation)",
        r"(?:orientation|rotation) (?:was )?(?:unchanged|not changed|not updated)",
    ),
    "wrong_sequence": (
        r"wrong (?:order|sequence)", r"out of (?:order|sequence)", r"\bswapped\b", r"before it had (?:done|finished)",
        r"in (?:the )?(?:reverse|incorrect) order",
    ),
    "wrong_object": (
        r"wrong (?:object|item|block|cube|target)", r"\b(?:distractor|different object|another object)\b",
        r"\bwent for the\b.{0,80}\binstead of the\b", r"instead of the (?:target|correct|intended|right|requested)",
    ),
}
_COMPILED = {t: re.compile("|".join(f"(?:{p})" for p in ps)) for t, ps in TYPE_PATTERNS.items()}

# Sub-task texts are quoted or follow these verbs in answers ("failed to pick up the cube"); they
# can contain words of a failure phrase ("let go of the cube"), so they are masked before looking
# for a type other than the episode's.
_SUBTASK_CLAUSE = re.compile(
    r'"[^"]*"|\b(?:failed to|fails to|could not|couldn\'t|managed to|tried to|was unable to|able to)\s[^,.;:!?"]*?'
    r"(?=\s+because\b|\s+so\b|\s+and\b|\s+but\b|[,.;:!?\"]|$)"
)


def named_failure_types(text: str, *, mask_subtasks: bool = False) -> set[str]:
    """The failure types an answer text clearly names (see :data:`TYPE_PATTERNS`).

    Args:
        text: An answer text.
        mask_subtasks: Ignore quoted text and the clause after "failed to" / "could not" /
            "managed to" (where answers quote sub-task texts).
    """
    lowered = text.lower()
    if mask_subtasks:
        lowered = _SUBTASK_CLAUSE.sub(" ", lowered)
    return {t for t, rx in _COMPILED.items() if rx.search(lowered)}


def answer_word(text: str) -> str:
    """The leading yes/no word of an answer ("No, the ..." -> "no"; "Yes." -> "yes"), else ""."""
    match = re.match(r"\s*(yes|no)\b", text, flags=re.IGNORECASE)
    return match.group(1).lower() if match else ""
