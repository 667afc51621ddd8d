"""The shared vocabulary: failure types, AHA failure modes, answer words.

A light module (no simulation imports) that every package may use: the generator, the importers,
the store, the consistency checks and the evaluation read labels and failure types out of answer
texts with the same definitions (:func:`answer_word`, :func:`named_failure_types`,
:func:`keyword_failure_type`). The failure types and their phrases come from the specs of
:mod:`failgen_core.failures.spec`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from failgen_core.failures.spec import REGISTRY, RegistryNames, RegistryView, registry_version

# Every failure type's spec, by name: the light packages (store, annotations, evaluation) read them here.
FAILURE_SPECS = REGISTRY
NOMINAL = "none"  # failure_type and failure_mode of a nominal episode
# failure_type (and failure_mode) of a QA pair whose answer says "no" but names no failure type
# this vocabulary knows: imported data (failgen_core/importers). Checks never read it as a contradiction.
UNKNOWN = "unknown"

# The tables below are views of the registry (failgen_core/failures/spec.py): they follow a type
# registered after import. The registered failure types and their AHA failure modes:
FAILURE_MODES: Mapping[str, str] = RegistryView(lambda: {name: spec.mode for name, spec in REGISTRY.items()})
FAILURE_TYPES: RegistryNames = RegistryNames(lambda: tuple(REGISTRY))
MODES: RegistryNames = RegistryNames(lambda: tuple(dict.fromkeys(spec.mode for spec in REGISTRY.values())))
# Every failure type a stored row may carry, with its mode: "none" and "unknown" are their own mode.
STORED_MODES: Mapping[str, str] = RegistryView(lambda: {NOMINAL: NOMINAL, **FAILURE_MODES, UNKNOWN: UNKNOWN})
STORED_TYPES: RegistryNames = RegistryNames(lambda: tuple(STORED_MODES))

# Phrases that clearly name a failure type in an answer text (lower-cased), from the specs: one
# table for ``failatlas check``, the importers (failgen_core/importers) and ``failatlas eval``.
TYPE_PATTERNS: Mapping[str, tuple[str, ...]] = RegistryView(
    lambda: {name: spec.patterns for name, spec in REGISTRY.items()})
# When an answer names several types, the one read is the first of this order (the more specific first).
TYPE_PRIORITY: RegistryNames = RegistryNames(lambda: sorted(REGISTRY, key=lambda t: REGISTRY[t].priority))
_COMPILED_AT: list[tuple[int, dict[str, re.Pattern[str]]]] = []


def _compiled() -> dict[str, re.Pattern[str]]:
    """The phrase table compiled, one regex per type (recompiled when the registry changes)."""
    version = registry_version()
    if not _COMPILED_AT or _COMPILED_AT[0][0] != version:
        compiled = {t: re.compile("|".join(f"(?:{p})" for p in ps)) for t, ps in TYPE_PATTERNS.items()}
        _COMPILED_AT[:] = [(version, compiled)]
    return _COMPILED_AT[0][1]


# Sub-task texts are quoted or follow these verbs in answers ("failed to pick up the cube"); they
# can contain words of a failure phrase ("let go of the cube"), so they are masked before looking
# for a failure type. What the gripper itself failed to do ("the gripper fails to close") is no
# sub-task text: AHA's own sentences name the failure that way, so it is not masked.
_SUBTASK_CLAUSE = re.compile(
    r'"[^"]*"|(?<!gripper )\b(?:failed to|fails to|fail to|could not|couldn\'t|managed to|tried to|was unable to'
    r'|able to)\s[^,.;:!?"]*?'
    r"(?=\s+because\b|\s+so\b|\s+and\b|\s+but\b|[,.;:!?\"]|$)"
)


def failure_mode_of(failure_type: str | None) -> str | None:
    """The AHA failure mode of a stored failure type ("none" and "unknown" are their own mode).

    None for None and for a name that is no failure type.
    """
    return None if failure_type is None else STORED_MODES.get(failure_type)


def mask_subtask_clauses(text: str) -> str:
    """The lower-cased text with quoted text and sub-task clauses blanked (see ``_SUBTASK_CLAUSE``)."""
    return _SUBTASK_CLAUSE.sub(" ", text.lower())


def named_failure_types(text: str, *, mask_subtasks: bool = False) -> set[str]:
    """The failure types an answer text clearly names (see :data:`TYPE_PATTERNS`).

    Args:
        text: An answer text.
        mask_subtasks: Ignore quoted text and the clause after "failed to" / "could not" /
            "managed to" (where answers quote sub-task texts).
    """
    lowered = mask_subtask_clauses(text) if mask_subtasks else text.lower()
    return {t for t, rx in _compiled().items() if rx.search(lowered)}


def keyword_failure_type(text: str) -> str | None:
    """The one failure type an answer's words name, sub-task clauses masked, or None.

    When several types are named, the first of :data:`TYPE_PRIORITY` (the more specific) wins.
    """
    lowered = mask_subtask_clauses(text)
    compiled = _compiled()
    return next((t for t in TYPE_PRIORITY if compiled[t].search(lowered)), None)


def answer_word(text: str) -> str:
    """The leading yes/no word of an answer ("No, the ..." -> "no"; "Yes." -> "yes"), else ""."""
    match = re.match(r"\s*(yes|no)\b", text, flags=re.IGNORECASE)
    return match.group(1).lower() if match else ""
