"""Measured outcomes: what each sub-task achieved, read from the recorded state of an episode.

Every keyframe of a task has an expected effect that follows from the task file alone
(:func:`expected_effects`):

* ``reach``: the grasp point ends within a tolerance of the keyframe's target (the task file's
  keyframe k, resolved when it starts), for motions whose effect is not measured otherwise;
* ``holds``: after closing on a graspable body (an object's centre, a drawer or lid handle) the hand
  holds it, and keeps holding it through the keyframes that carry it;
* ``closed``: a close in free space closes the fingers;
* ``released``: an open after carrying lets the body go;
* success terms: each leaf of the success predicate becomes expected at one keyframe (the release of
  the object it is about, the last keyframe anchored on the fixture or button it names, the last
  carrying keyframe for ``lifted``) and must stay true from then on; negated leaves (``not``) must
  hold from the start;
* ``undisturbed``: bodies the task never touches (no keyframe anchor, no positive success term)
  stay within 2 cm of where they started.

:func:`measure` evaluates these rules on a :class:`Recording` (built from a live rollout by the
generator, or from a shard's Parquet files by ``failatlas check``) at the end step of every
keyframe (the last sub-task at the settled final step, the state frame K shows). The failed
sub-task is the first one with a failing rule. Rules that need a quantity the recording lacks
(older datasets did not record the held body) are reported as not computable, never as passing.
"""

from __future__ import annotations

from failgen_core.outcomes.checks import (
    CLOSED_FINGER_M,
    DISTURBED_M,
    TERM_SETTLE_STEPS,
    CheckResult,
    EpisodeOutcome,
    SubtaskOutcome,
    measure,
)
from failgen_core.outcomes.recording import RecordedScene, Recording, body_geometry, recording_from_rollout
from failgen_core.outcomes.rules import (
    GRASP_OFFSET_M,
    GRASPABLE_FIXTURE_POINTS,
    REACH_TOLERANCE_M,
    REACH_TOLERANCE_RAD,
    Rule,
    expected_effects,
    graspable,
    holding,
)
from failgen_core.outcomes.validity import (
    UNEXPLAINED_M,
    held_body_reason,
    invalid_reason,
    realised_perturbation,
)

__all__ = [
    "CLOSED_FINGER_M", "DISTURBED_M", "GRASPABLE_FIXTURE_POINTS", "GRASP_OFFSET_M", "REACH_TOLERANCE_M",
    "REACH_TOLERANCE_RAD", "TERM_SETTLE_STEPS", "UNEXPLAINED_M",
    "CheckResult", "EpisodeOutcome", "RecordedScene", "Recording", "Rule", "SubtaskOutcome", "body_geometry",
    "expected_effects", "graspable", "held_body_reason", "holding", "invalid_reason", "measure", "realised_perturbation",
    "recording_from_rollout",
]
