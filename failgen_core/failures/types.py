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
from typing import Any, ClassVar

import numpy as np

from failgen_core.dataset.vocabulary import FAILURE_MODES, FAILURE_TYPES
from failgen_core.episode import PlannedKeyframe, Target
from failgen_core.failures.spec import AXES, FailureTypeSpec, spec_of, unregister_spec
from failgen_core.rotations import rotate_about, twist_between
from failgen_core.sim.world import FINGER_OPEN_M, World

__all__ = ["AXES", "FAILURE_CLASSES", "FAILURE_MODES", "FAILURE_TYPES", "FailureType", "make_injection", "register",
           "unregister"]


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
    """``rotation_<axis>``: keyframe k's roll (x), pitch (y) or yaw (z) is offset.

    The offset is a turn about the named axis (the gripper's own x or y, the world's z:
    :data:`failgen_core.rotations.AXIS_FRAMES`), composed on the quaternion: adding to an Euler
    angle would turn about another axis near a pitch of 90 degrees.
    """

    def modify_target(self, k: int, target: Target, previous: Target | None) -> Target:
        if k != self.keyframe:
            return target
        quat = rotate_about(target.quat, str(self.params["axis"]), float(self.params["delta_rad"]))
        return dataclasses.replace(target, quat=quat)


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


# ----------------------------------------------------------------------------- the registry
class FailureType(BaseInjection):
    """A registered failure type: its spec (:mod:`failgen_core.failures.spec`) and its simulator side.

    Its injection behaviour is inherited from one of the injection classes above; the class methods
    say how its parameters are sampled, what the planned spec records, what the recorded state
    says it really did (the outcome description used by the descriptive answers) and when a rollout
    is no meaningful example of the type (its discard reasons). Everything else (mode, config fields,
    phrases, placeholders) is read from ``spec``.
    """

    spec: ClassVar[FailureTypeSpec]
    name: ClassVar[str]
    mode: ClassVar[str]
    config_fields: ClassVar[tuple[str, ...]]

    @classmethod
    def spec_extras(cls, entry: Any, variant: Any) -> dict[str, Any]:
        """What the planned spec (``FailureVariant.key``) records beyond type and keyframe: its ranges."""
        return {r.name: list(getattr(entry, r.name)) for r in cls.spec.ranges}

    @classmethod
    def sample(cls, variant: Any, task: Any, rng: np.random.Generator, anchor: str | None) -> dict[str, Any]:
        """The sampled parameters of a variant (``anchor``: the injected keyframe's body, if any)."""
        return {"object": anchor}

    @classmethod
    def describe_outcome(cls, reached_offset_m: np.ndarray, reached_quat: np.ndarray,
                         expected_quat: np.ndarray) -> dict[str, Any]:
        """Realised quantities of the perturbed keyframe for the descriptive answer (measured)."""
        return {}

    @classmethod
    def invalid_reason(cls, rec: Any, params: dict[str, Any]) -> str | None:
        """Why a recorded rollout (``failgen_core.outcomes.Recording``) is no meaningful example of this
        type, or None; the reasons that need the held body come from :meth:`held_body_reason`."""
        return cls.held_body_reason(rec, params) if rec.held is not None else None

    @classmethod
    def held_body_reason(cls, rec: Any, params: dict[str, Any]) -> str | None:
        """A discard reason read from the recorded held body (only called when it was recorded), or None.

        A type with such a reason names the ``failatlas check`` rule that reports it in its spec
        (``held_body_rule``).
        """
        return None


FAILURE_CLASSES: dict[str, type[FailureType]] = {}


def register(name: str, base: type[FailureType]) -> type[FailureType]:
    """Attach the simulator side ``base`` to the spec registered as ``name``; returns the class.

    Raises:
        ValueError: no spec of that name is registered.
    """
    spec = spec_of(name)
    title = "".join(part.capitalize() for part in name.split("_"))
    doc = f"``{name}``: {spec.summary}."
    cls = type(title, (base,), {"spec": spec, "name": name, "mode": spec.mode, "config_fields": spec.config_fields,
                                "__doc__": doc, "__module__": base.__module__})
    FAILURE_CLASSES[name] = cls
    return cls


def unregister(name: str) -> None:
    """Remove a registered failure type, its simulator side and its spec (a plug-in's or a test's).

    Raises:
        ValueError: the type is not registered.
    """
    unregister_spec(name)
    FAILURE_CLASSES.pop(name, None)


def _signed(rng: np.random.Generator, low: float, high: float) -> float:
    sign = 1.0 if rng.random() < 0.5 else -1.0
    return sign * float(rng.uniform(low, high))


def _angle_about(axis: int, reached_quat: np.ndarray, expected_quat: np.ndarray) -> float:
    """The signed twist about the named axis of the turn from the expected to the reached orientation."""
    return twist_between(reached_quat, expected_quat, AXES[axis])


class _Grasp(GraspInjection, FailureType):
    """The close command of keyframe k is dropped."""


class _Slip(SlipInjection, FailureType):
    """The held object is released once it is off its support, ``fail_after`` steps or later."""

    @classmethod
    def sample(cls, variant: Any, task: Any, rng: np.random.Generator, anchor: str | None) -> dict[str, Any]:
        lo, hi = variant.entry.fail_after
        return {"fail_after": int(rng.integers(lo, hi + 1)), "object": None}

    @classmethod
    def invalid_reason(cls, rec: Any, params: dict[str, Any]) -> str | None:
        # It must fire while an object is held and off its support: never firing during its keyframe is
        # one reason; a recording whose release fired anyway is re-checked from the held body.
        if rec.slip_step is None:
            return "slip_not_fired"
        return super().invalid_reason(rec, params)

    @classmethod
    def held_body_reason(cls, rec: Any, params: dict[str, Any]) -> str | None:
        if rec.slip_step is None:
            return None
        # The row of the release step was recorded just before the release, in the same step.
        if rec.held_at(rec.slip_step) is None:
            return "slip_nothing_held"
        if rec.held_contacts is not None and rec.held_contacts[rec.row(rec.slip_step)]:
            return "slip_before_lift"
        return None


class _Translation(TranslationInjection, FailureType):
    """Keyframe k's target moves along the spec's world axis (never below the table: MIN_TARGET_Z_M)."""

    @classmethod
    def sample(cls, variant: Any, task: Any, rng: np.random.Generator, anchor: str | None) -> dict[str, Any]:
        lo, hi = variant.entry.range_m
        return {"axis": cls.spec.axis, "delta_m": round(_signed(rng, lo, hi), 5), "object": anchor}

    @classmethod
    def describe_outcome(cls, reached_offset_m: np.ndarray, reached_quat: np.ndarray,
                         expected_quat: np.ndarray) -> dict[str, Any]:
        return {"delta_m": round(float(reached_offset_m[AXES.index(cls.spec.axis)]), 4)}


class _Rotation(RotationInjection, FailureType):
    """Keyframe k's roll (x), pitch (y) or yaw (z) is offset."""

    @classmethod
    def sample(cls, variant: Any, task: Any, rng: np.random.Generator, anchor: str | None) -> dict[str, Any]:
        lo, hi = variant.entry.range_rad
        return {"axis": cls.spec.axis, "delta_rad": round(_signed(rng, lo, hi), 5), "object": anchor}

    @classmethod
    def describe_outcome(cls, reached_offset_m: np.ndarray, reached_quat: np.ndarray,
                         expected_quat: np.ndarray) -> dict[str, Any]:
        return {"delta_rad": round(_angle_about(AXES.index(cls.spec.axis), reached_quat, expected_quat), 4)}


class _NoRotation(NoRotationInjection, FailureType):
    """Keyframe k keeps keyframe k-1's orientation."""

    @classmethod
    def sample(cls, variant: Any, task: Any, rng: np.random.Generator, anchor: str | None) -> dict[str, Any]:
        return {"previous_keyframe": variant.keyframe - 1, "object": anchor}


class _WrongSequence(WrongSequenceInjection, FailureType):
    """Keyframes a < b swap places."""

    @classmethod
    def spec_extras(cls, entry: Any, variant: Any) -> dict[str, Any]:
        return {"pair": list(variant.pair)}

    @classmethod
    def sample(cls, variant: Any, task: Any, rng: np.random.Generator, anchor: str | None) -> dict[str, Any]:
        return {"pair": list(variant.pair)}


class _WrongObject(WrongObjectInjection, FailureType):
    """The listed keyframes are re-anchored from ``original`` onto ``alternative``."""

    @classmethod
    def spec_extras(cls, entry: Any, variant: Any) -> dict[str, Any]:
        return {"alternative": variant.alternative, "original": entry.original}

    @classmethod
    def sample(cls, variant: Any, task: Any, rng: np.random.Generator, anchor: str | None) -> dict[str, Any]:
        entry = variant.entry
        listed = entry.keyframes or [i for i, kf in enumerate(task.keyframes) if kf.anchor == entry.original]
        return {"original": entry.original, "alternative": variant.alternative, "keyframes": sorted(listed)}

    @classmethod
    def held_body_reason(cls, rec: Any, params: dict[str, Any]) -> str | None:
        # The alternative must not be the body in the hand when the first re-anchored keyframe starts
        # (later keyframes may legitimately carry it).
        listed = params.get("keyframes") or []
        first = min(listed) if listed else None
        if first is not None and first < len(rec.keyframes) and \
                rec.held_at(int(rec.keyframes[first]["step_index"]) - 1) == params.get("alternative"):
            return "wrong_object_held"
        return None


# In the order of the spec registry (which fixes FAILURE_TYPES): the six axis types in one loop each.
register("grasp", _Grasp)
register("slip", _Slip)
for _axis in AXES:
    register(f"translation_{_axis}", _Translation)
for _axis in AXES:
    register(f"rotation_{_axis}", _Rotation)
register("no_rotation", _NoRotation)
register("wrong_sequence", _WrongSequence)
register("wrong_object", _WrongObject)
del _axis


def make_injection(failure_type: str, keyframe: int, params: dict[str, Any]) -> BaseInjection:
    """Build the injection of a failure type with its sampled parameters.

    Raises:
        ValueError: for an unknown failure type.
    """
    if failure_type not in FAILURE_CLASSES:
        raise ValueError(f"unknown failure type {failure_type!r}; known: {', '.join(FAILURE_CLASSES)}")
    return FAILURE_CLASSES[failure_type](failure_type, keyframe, dict(params))
