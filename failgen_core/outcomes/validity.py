"""Physically meaningful perturbations: discard reasons and what a perturbed keyframe really did."""

from __future__ import annotations

from typing import Any

import numpy as np

from failgen_core.outcomes.explain import quat_angle
from failgen_core.outcomes.recording import Recording

UNEXPLAINED_M = 0.08  # a perturbed keyframe ending further than this from both its commanded and its
# expected pose with no contact that could have stopped it is an unexplainable rollout


def invalid_reason(rec: Recording, failure_type: str, params: dict[str, Any], injected_k: int) -> str | None:
    """Why a failure rollout is not a meaningful example of its type (a discard reason), or None.

    * slip: it must fire while an object is held and off its support (``slip_not_fired`` when it never
      could during its keyframe, ``slip_nothing_held`` / ``slip_before_lift`` for a recording whose
      slip fired anyway);
    * wrong_object: the alternative must not be the body in the hand (``wrong_object_held``);
    * every perturbed keyframe: ending far from both its commanded and its expected pose without a
      contact that stopped it is unexplainable (``unexplained_motion``).
    """
    if failure_type == "slip":
        if rec.slip_step is None:
            return "slip_not_fired"
        if rec.held is not None:
            # The row of the slip step was recorded just before the release, in the same step.
            held = rec.held_at(rec.slip_step)
            if held is None:
                return "slip_nothing_held"
            if rec.held_contacts is not None and rec.held_contacts[rec.row(rec.slip_step)]:
                return "slip_before_lift"
    if failure_type == "wrong_object" and rec.held is not None:
        alternative = params.get("alternative")
        listed = params.get("keyframes") or []
        first = min(listed) if listed else None  # later keyframes may legitimately carry the alternative
        if first is not None and first < len(rec.keyframes) and \
                rec.held_at(int(rec.keyframes[first]["step_index"]) - 1) == alternative:
            return "wrong_object_held"
    for kf in rec.keyframes:
        if not kf.get("perturbed"):
            continue
        reached = np.array(kf["reached_pos"], float)
        far = min(float(np.linalg.norm(reached - np.array(kf["target_pos"], float))),
                  float(np.linalg.norm(reached - np.array(kf["expected_pos"], float))))
        if far > UNEXPLAINED_M and rec.finger_contacts is not None:
            touched = (rec.contacts("finger", int(kf["step_index"]), int(kf["end_step"]))
                       | rec.contacts("arm", int(kf["step_index"]), int(kf["end_step"])))
            if not touched:
                return "unexplained_motion"
    return None


def realised_perturbation(rec: Recording, failure_type: str, injected_k: int) -> dict[str, Any]:
    """What the perturbed keyframe really did: the reached offset from its expected pose, per axis."""
    if not 0 <= injected_k < len(rec.keyframes):
        return {}
    kf = rec.keyframes[injected_k]
    reached, expected = np.array(kf["reached_pos"], float), np.array(kf["expected_pos"], float)
    out: dict[str, Any] = {"reached_offset_m": [round(float(v), 4) for v in reached - expected]}
    from failgen_core.failures.types import FAILURE_CLASSES

    rq, eq = np.array(kf["reached_quat"], float), np.array(kf["expected_quat"], float)
    out["angle_rad"] = round(quat_angle(rq, eq), 4)
    if failure_type in FAILURE_CLASSES:
        out.update(FAILURE_CLASSES[failure_type].describe_outcome(reached - expected, rq, eq))
    return out
