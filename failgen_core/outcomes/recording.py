"""The recorded state of one episode as outcome rules read it: poses, held body, contacts, release step."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from failgen_core.sim import assets, shapes
from failgen_core.tasks.predicates import rotation_matrix
from failgen_core.tasks.schema import TaskSpec

CARRY_MIN_M = 0.02  # the hand must move this far (and the body rise half of it) for a carry by contact to count
CARRY_FOLLOW_M = 0.01  # a carried body's displacement stays this close to the hand's (plus a quarter of it)


@dataclass
class _BodyGeometry:
    """The geometry predicates read from a body (a subset of :class:`~failgen_core.sim.world.Body`)."""

    name: str
    kind: str
    description: str
    half_extents: tuple[float, float, float]
    points: dict[str, float] = field(default_factory=dict)
    is_fixture: bool = False
    joint: int | None = None


def body_geometry(task: TaskSpec) -> dict[str, _BodyGeometry]:
    """Geometry of every body of a task, from the task file and the fixture builders."""
    out: dict[str, _BodyGeometry] = {}
    for obj in task.objects:
        if obj.shape == "box":
            half = (obj.size[0] / 2, obj.size[1] / 2, obj.size[2] / 2)
        elif obj.shape == "cylinder":
            half = (obj.size[0], obj.size[0], obj.size[1] / 2)
        else:  # sphere or a generated mesh shape
            half = shapes.half_extents(obj.shape, obj.size)
        out[obj.name] = _BodyGeometry(obj.name, obj.shape, obj.description, half)
    builders = assets.FIXTURE_BUILDERS
    for fx in task.fixtures:
        _, points = builders[fx.kind](assets.rgba(fx.color))
        joint = 0 if fx.kind in assets.JOINT_UNITS else None
        out[fx.name] = _BodyGeometry(fx.name, fx.kind, fx.description, (0.0, 0.0, 0.0), points, True, joint)
    return out


@dataclass
class Recording:
    """The recorded state of one episode, as outcome rules read it.

    ``held`` and the contact lists are ``None`` when the recording lacks them (datasets written
    before generator 0.2); object poses may be strided (older datasets kept every 4th step): a
    query at step s reads the last pose recorded at or before s.
    """

    task: TaskSpec
    keyframes: list[dict[str, Any]]  # KeyframeRecord fields (k, reached_pos, expected_pos, end_step, ...)
    step: np.ndarray  # (n,) simulation step of each steps row
    q: np.ndarray  # (n, 9)
    held: list[str | None] | None  # per steps row
    finger_contacts: list[str] | None
    arm_contacts: list[str] | None
    held_contacts: list[str] | None
    objects: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]  # name -> steps, pos, quat, joint
    press_steps: dict[str, int]  # button -> first pressed step
    slip_step: int | None = None
    ee_pos: np.ndarray | None = None  # (n, 3) grasp point per steps row; None in recordings that lack it

    @property
    def final_step(self) -> int:
        """The last recorded step (the settled end state, frame K)."""
        return int(self.step[-1])

    def row(self, step: int) -> int:
        """Index of the steps row at (or last before) ``step``."""
        return max(0, int(np.searchsorted(self.step, step, side="right")) - 1)

    def held_at(self, step: int) -> str | None:
        """The held body after ``step`` (raises if not recorded)."""
        assert self.held is not None
        return self.held[self.row(step)]

    def pose(self, name: str, step: int) -> tuple[np.ndarray, np.ndarray, float]:
        """Position, quaternion and joint of a body at (or last before) ``step``."""
        steps, pos, quat, joint = self.objects[name]
        i = max(0, int(np.searchsorted(steps, step, side="right")) - 1)
        return pos[i].astype(float), quat[i].astype(float), float(joint[i])

    def initial_step(self) -> int:
        """The step of frame 0: just before keyframe 0 starts."""
        return int(self.keyframes[0]["step_index"]) - 1 if self.keyframes else int(self.step[0])

    def contacts(self, which: str, first: int, last: int) -> set[str]:
        """Bodies in ``which`` contacts ("finger", "arm", "held") at any step in [first, last]."""
        col = {"finger": self.finger_contacts, "arm": self.arm_contacts, "held": self.held_contacts}[which]
        if col is None:
            return set()
        a, b = self.row(first), self.row(last)
        out: set[str] = set()
        for text in col[a:b + 1]:
            if text:
                out.update(text.split(","))
        return out


    def carried_by_contact(self, name: str, first: int, last: int) -> bool:
        """Whether the fingers carried ``name`` without the attach constraint (friction, a hooked ring) in [first, last].

        Carried means: a finger touches the body at both ends of the window, the hand moved at
        least ``CARRY_MIN_M``, the body followed it (its displacement within ``CARRY_FOLLOW_M``
        plus a quarter of the hand's displacement) and it rose off where it was.
        Pushing a body along the table is not carrying it.
        """
        if self.finger_contacts is None or self.ee_pos is None or name not in self.objects:
            return False
        a, b = self.row(first), self.row(last)
        if b <= a:
            return False
        touching = [name in (self.finger_contacts[i] or "").split(",") for i in (a, b)]
        if not all(touching):
            return False
        hand = self.ee_pos[b].astype(float) - self.ee_pos[a].astype(float)
        body = self.pose(name, int(self.step[b]))[0] - self.pose(name, int(self.step[a]))[0]
        moved = float(np.linalg.norm(hand))
        follows = float(np.linalg.norm(body - hand)) <= CARRY_FOLLOW_M + 0.25 * moved
        return bool(moved >= CARRY_MIN_M and follows and body[2] >= CARRY_MIN_M / 2)

    def held_by(self, name: str, first: int, last: int) -> str | None:
        """How the hand held ``name`` at ``last``: "attach" (the grasp constraint), "contact" (carried by
        the fingers without it, over [first, last]) or None (not held; also when not recorded)."""
        if self.held is not None and self.held_at(last) == name:
            return "attach"
        return "contact" if self.carried_by_contact(name, first, last) else None


class RecordedScene:
    """A :class:`~failgen_core.tasks.predicates.SceneState` of one recorded step."""

    def __init__(self, rec: Recording, geometry: dict[str, _BodyGeometry], step: int) -> None:
        self.rec = rec
        self.bodies = geometry
        self.step = step
        held = rec.held_at(step) if rec.held is not None else None
        self.attached = (held, -1) if held else None

    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        pos, quat, _ = self.rec.pose(name, self.step)
        return pos, quat

    def link_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        pos, quat, joint = self.rec.pose(name, self.step)
        if self.bodies[name].kind == "drawer":  # prismatic along the cabinet's -x, link frame = base at q = 0
            return pos + rotation_matrix(quat) @ np.array([-joint, 0.0, 0.0]), quat
        return pos, quat

    def joint_position(self, name: str) -> float:
        return self.rec.pose(name, self.step)[2]


def recording_from_rollout(rollout: Any) -> Recording:
    """A :class:`Recording` of a live rollout, with the float precision its Parquet files keep."""
    obj = rollout.objects
    names = np.array(obj["object"])
    objects: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    for name in dict.fromkeys(obj["object"]):
        sel = names == name
        objects[name] = (obj["step"][sel], obj["pos"][sel].astype(np.float32), obj["quat"][sel].astype(np.float32),
                         obj["joint"][sel].astype(np.float32))
    f32 = ("nominal_pos", "nominal_quat", "target_pos", "target_quat", "reached_pos", "reached_quat",
           "expected_pos", "expected_quat")
    keyframes = [{k: (tuple(float(np.float32(x)) for x in v) if k in f32 else v) for k, v in kf.items()}
                 for kf in rollout.keyframes]
    steps = rollout.steps
    return Recording(
        task=rollout.task, keyframes=keyframes, step=steps["step"], q=steps["q"].astype(np.float32),
        held=list(steps["held"]), finger_contacts=list(steps["finger_contacts"]),
        arm_contacts=list(steps["arm_contacts"]), held_contacts=list(steps["held_contacts"]),
        objects=objects, press_steps=dict(rollout.scene.get("press_steps", {})), slip_step=rollout.slip_step,
        ee_pos=np.asarray(steps["ee_pos"], dtype=np.float32) if "ee_pos" in steps else None,
    )
