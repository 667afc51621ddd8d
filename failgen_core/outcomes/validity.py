"""Physically meaningful perturbations: discard reasons and what a perturbed keyframe really did."""

from __future__ import annotations

from typing import Any

import numpy as np

from failgen_core.outcomes.explain import quat_angle
from failgen_core.outcomes.recording import Recording

UNEXPLAINED_M = 0.08  # a perturbed keyframe ending further than this from both its commanded and its
# expected pose with no contact that could have stopped it is an unexplainable rollout


def _failure_class(failure_type: str) -> Any:
    """The registered simulator side of a failure type, or None (nominal, or no such type)."""
    from failgen_core.failures.types import FAILURE_CLASSES

    return FAILURE_CLASSES.get(failure_type)


def invalid_reason(rec: Recording, failure_type: str, params: dict[str, Any], injected_k: int) -> str | None:
    """Why a failure rollout is not a meaningful example of its type (a discard reason), or None.

    * the type's own reasons, from its recording (``FailureType.invalid_reason``: a release that
      never fired or let go of nothing, a wrong object that is already in the hand, ...);
    * every perturbed keyframe: ending far from both its commanded and its expected pose without a
      contact that stopped it is unexplainable (``unexplained_motion``).
    """
    cls = _failure_class(failure_type)
    reason = cls.invalid_reason(rec, params) if cls is not None else None
    if reason is not None:
        return reason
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
    # "keyframe": where the perturbation acted, so that an answer about a later sub-task names it as the cause.
    out: dict[str, Any] = {"keyframe": injected_k, "reached_offset_m": [round(float(v), 4) for v in reached - expected]}
    rq, eq = np.array(kf["reached_quat"], float), np.array(kf["expected_quat"], float)
    out["angle_rad"] = round(quat_angle(rq, eq), 4)
    cls = _failure_class(failure_type)
    if cls is not None:
        out.update(cls.describe_outcome(reached - expected, rq, eq))
    return out


def held_body_reason(rec: Recording, failure_type: str, params: dict[str, Any]) -> str | None:
    """The discard reason a failure type reads from the recorded held body, or None.

    None too when the held body was not recorded; ``failatlas check`` reports a reason under the
    type's ``held_body_rule``.
    """
    cls = _failure_class(failure_type)
    return cls.held_body_reason(rec, params) if cls is not None and rec.held is not None else None
