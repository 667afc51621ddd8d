"""The recorded state of one episode as outcome rules read it: poses, held body, contacts, release step."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from failgen_core.sim import assets, shapes
from failgen_core.tasks.predicates import rotation_matrix
from failgen_core.tasks.schema import TaskSpec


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
    )
