"""The 11 failure types of AHA's seven failure modes, registered by name.

Each type turns a sampled parameter set into an :class:`~failgen_core.episode.Injection` that the
executor applies when keyframe k starts (before its motion is planned), except ``wrong_sequence``
and ``wrong_object`` which change the plan at episode start, and ``slip`` which acts on steps.

=================  ================  ==========================================================
type               mode              what it does (parameters)
=================  ================  ==========================================================
grasp              no_grasp          drops the close command of keyframe k (``object``)
slip               slip              ``fail_after`` steps into keyframe k, releases the held
                                     object and opens the gripper (``fail_after``, ``object``)
translation_x/y/z  translation       adds ``delta_m`` metres to keyframe k's world position on
                                     one axis (``axis``, ``delta_m``, ``object``)
rotation_x/y/z     rotation          adds ``delta_rad`` to keyframe k's roll/pitch/yaw
                                     (``axis``, ``delta_rad``)
no_rotation        no_rotation       keyframe k keeps keyframe k-1's orientation (the start
                                     orientation for k = 0) (``previous_keyframe``)
wrong_sequence     wrong_action      swaps keyframes a < b; the failure is at a (``pair``)
wrong_object       wrong_object      re-anchors the listed keyframes from ``original`` onto
                                     ``alternative`` with the same relative pose (``keyframes``)
=================  ================  ==========================================================
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from failgen_core.episode import PlannedKeyframe, Target
from failgen_core.sim.motion import euler_to_quat, quat_to_euler
from failgen_core.sim.world import FINGER_OPEN_M, World
from failgen_core.vocabulary import FAILURE_MODES, FAILURE_TYPES

__all__ = ["AXES", "FAILURE_MODES", "FAILURE_TYPES", "INJECTIONS", "make_injection"]

AXES = ("x", "y", "z")


@dataclass
class BaseInjection:
    """Common behaviour: nothing changes unless a subclass says so."""

    failure_type: str
    keyframe: int
    params: dict[str, Any] = field(default_factory=dict)

    def reorder(self, plan: list[PlannedKeyframe]) -> list[PlannedKeyframe]:
        """Change the plan at episode start (default: unchanged)."""
        return plan

    def modify_target(self, k: int, target: Target, previous: Target | None) -> Target:
        """Change keyframe k's target when it starts (default: unchanged)."""
        return target

    def on_step(self, world: World, k: int, steps_into_keyframe: int) -> None:
        """Act during keyframe k (default: nothing)."""

    def perturbed_keyframes(self) -> set[int]:
        """Executed keyframe indices this failure changed."""
        return {self.keyframe}

    @property
    def failed_subtask(self) -> int:
        """First sub-task that counts as failed."""
        return self.keyframe


@dataclass
class GraspInjection(BaseInjection):
    """``grasp``: the gripper arrives at keyframe k but never closes."""

    def modify_target(self, k: int, target: Target, previous: Target | None) -> Target:
        if k == self.keyframe:
            return dataclasses.replace(target, gripper="none")
        return target


@dataclass
class SlipInjection(BaseInjection):
    """``slip``: from ``fail_after`` steps into keyframe k, the first step at which the hand holds an object
    that touches nothing but the robot (it is off its support), the object is released and the gripper
    opens. If that never happens during keyframe k, nothing is done and the rollout is a discard
    (``discard_reason = "slip_not_fired"``): a slip needs something held in the air."""

    fired: bool = False
    slip_step: int | None = None
    discard_reason: str | None = None

    def on_step(self, world: World, k: int, steps_into_keyframe: int) -> None:
        if k != self.keyframe or self.fired or steps_into_keyframe < int(self.params["fail_after"]):
            return
        if world.attached is None:
            return
        held = world.bodies[world.attached[0]].uid
        if any(p[2] != world.robot for p in world.client.getContactPoints(bodyA=held)):
            return  # still on its support: a release here drops nothing
        self.fired = True
        self.slip_step = world.step_count
        self.params["object"] = world.detach()
        self.params["steps_into_keyframe"] = steps_into_keyframe
        world.command(finger_target_m=FINGER_OPEN_M)

    def finish(self) -> None:
        """Called when the rollout ends: a slip that never fired is a discard."""
        if not self.fired:
            self.discard_reason = "slip_not_fired"


MIN_TARGET_Z_M = 0.01  # no commanded grasp point lower than this above the table top


@dataclass
class TranslationInjection(BaseInjection):
    """``translation_<axis>``: keyframe k's world position is offset along one axis.

    A downward offset that would put the target below ``MIN_TARGET_Z_M`` (into the table) is applied
    upwards instead, with the same magnitude; ``params["delta_m"]`` records the offset applied.
    """

    def modify_target(self, k: int, target: Target, previous: Target | None) -> Target:
        if k != self.keyframe:
            return target
        pos = target.pos.copy()
        axis = AXES.index(self.params["axis"])
        delta = float(self.params["delta_m"])
        if axis == 2 and pos[2] + delta < MIN_TARGET_Z_M:
            delta = abs(delta)
            self.params["delta_m"] = delta
            self.params["flipped_from_below_table"] = True
        pos[axis] += delta
        return dataclasses.replace(target, pos=pos)


@dataclass
class RotationInjection(BaseInjection):
    """``rotation_<axis>``: keyframe k's roll (x), pitch (y) or yaw (z) is offset."""

    def modify_target(self, k: int, target: Target, previous: Target | None) -> Target:
        if k != self.keyframe:
            return target
        rpy = quat_to_euler(target.quat)
        rpy[AXES.index(self.params["axis"])] += float(self.params["delta_rad"])
        return dataclasses.replace(target, quat=euler_to_quat(rpy))


@dataclass
class NoRotationInjection(BaseInjection):
    """``no_rotation``: keyframe k keeps the orientation of keyframe k-1 (or of the start)."""

    def modify_target(self, k: int, target: Target, previous: Target | None) -> Target:
        # For k = 0 the executor passes the start pose as ``previous``.
        if k != self.keyframe or previous is None:
            return target
        return dataclasses.replace(target, quat=np.array(previous.quat))


@dataclass
class WrongSequenceInjection(BaseInjection):
    """``wrong_sequence``: keyframes a < b swap places; the failure is at a."""

    def reorder(self, plan: list[PlannedKeyframe]) -> list[PlannedKeyframe]:
        a, b = self.params["pair"]
        out = list(plan)
        out[a], out[b] = out[b], out[a]
        return out

    def perturbed_keyframes(self) -> set[int]:
        return set(self.params["pair"])


@dataclass
class WrongObjectInjection(BaseInjection):
    """``wrong_object``: keyframes anchored on ``original`` are re-anchored onto ``alternative``."""

    def reorder(self, plan: list[PlannedKeyframe]) -> list[PlannedKeyframe]:
        listed = set(self.params["keyframes"])
        return [
            dataclasses.replace(p, anchor=self.params["alternative"]) if i in listed else p
            for i, p in enumerate(plan)
        ]

    def perturbed_keyframes(self) -> set[int]:
        return set(self.params["keyframes"])


INJECTIONS: dict[str, type[BaseInjection]] = {
    "grasp": GraspInjection,
    "slip": SlipInjection,
    "translation_x": TranslationInjection,
    "translation_y": TranslationInjection,
    "translation_z": TranslationInjection,
    "rotation_x": RotationInjection,
    "rotation_y": RotationInjection,
    "rotation_z": RotationInjection,
    "no_rotation": NoRotationInjection,
    "wrong_sequence": WrongSequenceInjection,
    "wrong_object": WrongObjectInjection,
}


def make_injection(failure_type: str, keyframe: int, params: dict[str, Any]) -> BaseInjection:
    """Build the injection of a failure type with its sampled parameters.

    Raises:
        ValueError: for an unknown failure type.
    """
    if failure_type not in INJECTIONS:
        raise ValueError(f"unknown failure type {failure_type!r}; known: {', '.join(FAILURE_TYPES)}")
    return INJECTIONS[failure_type](failure_type, keyframe, dict(params))
