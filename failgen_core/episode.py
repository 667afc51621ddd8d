"""One episode: build the scene of (task, seed), execute its keyframes, record, judge, render.

The rollout runs without rendering; the state at every frame (frame 0 = initial scene, frame k+1 =
after sub-task k) is snapshotted with ``saveState`` so that a kept episode can be rendered
afterwards and a discarded one costs no images. An optional failure injection changes the plan
at episode start (order, anchors) and each keyframe's target when it starts, and may act on
steps (a release during a carry). ``run_episode``'s ``on_keyframe`` callback sees the nominal run as
each keyframe starts (:class:`ResumePoint`); the generator continues failures from there in forked
copies of the process instead of simulating the nominal prefix again.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from failgen_core.sim import assets, shapes
from failgen_core.sim.camera import CameraCalibration, Renderer
from failgen_core.sim.motion import Controller, euler_to_quat
from failgen_core.sim.world import ARM_JOINTS, EE_LINK, FINGER_JOINTS, World, yaw_of
from failgen_core.tasks.predicates import PredicateContext, evaluate
from failgen_core.tasks.schema import KeyframeSpec, TaskSpec

INITIAL_SETTLE_STEPS = 30
FINAL_SETTLE_STEPS = 90  # after the last keyframe, before the success check
PRESS_FRACTION = 0.6  # a button counts as pressed past this fraction of its travel


@dataclass(frozen=True)
class PlannedKeyframe:
    """A keyframe as it will be executed: its spec, its index in the task file, its anchor."""

    spec: KeyframeSpec
    source_k: int
    anchor: str


@dataclass
class Target:
    """A resolved keyframe target in the world frame."""

    pos: np.ndarray
    quat: np.ndarray
    gripper: str


class Injection(Protocol):
    """What a failure type must provide to the executor (see :mod:`failgen_core.failures`)."""

    failure_type: str
    keyframe: int
    params: dict[str, Any]

    def reorder(self, plan: list[PlannedKeyframe]) -> list[PlannedKeyframe]:
        """Change the plan at episode start (order, anchors)."""
        ...

    def modify_target(self, k: int, target: Target, previous: Target | None) -> Target:
        """Change keyframe k's target when it starts."""
        ...

    def on_step(self, world: World, k: int, steps_into_keyframe: int) -> None:
        """Act during keyframe k (called after every step)."""
        ...

    def perturbed_keyframes(self) -> set[int]:
        """Executed keyframe indices this failure changed."""
        ...


@dataclass
class Rollout:
    """Everything an executed episode recorded; ``render`` needs the world still alive."""

    task: TaskSpec
    seed: int
    success: bool
    scene: dict[str, Any]
    keyframes: list[dict[str, Any]]
    steps: dict[str, np.ndarray]
    objects: dict[str, np.ndarray | list[str]]
    frame_states: list[int]
    sim_seconds: float
    world: World
    grasped: list[str | None] = field(default_factory=list)  # body attached after each keyframe
    slip_step: int | None = None  # the step at which an injected release let go of the object
    discard_reason: str | None = None  # set by an injection that could not act meaningfully (e.g. a release with nothing held)
    # Leading frames (0..shared_frames-1) that are the nominal run's: :meth:`render` leaves them out.
    shared_frames: int = 0

    @property
    def num_steps(self) -> int:
        """Number of recorded simulation steps."""
        return int(len(self.steps["step"]))

    def release(self) -> None:
        """Free the frame snapshots (call once rendering is done or not needed)."""
        for state in self.frame_states:
            try:
                self.world.client.removeState(state)
            except Exception:  # noqa: BLE001 - the world may have been reset already
                pass
        self.frame_states = []

    def render(
        self, renderer: Renderer, cameras: tuple[str, ...]
    ) -> tuple[dict[str, list[np.ndarray]], dict[str, CameraCalibration]]:
        """Images per camera of the frames with a snapshot (restoring each) and the first calibrations.

        That is frames 0..K, or ``shared_frames``..K for a resumed rollout (the nominal's images show the
        others).
        """
        frames: dict[str, list[np.ndarray]] = {c: [] for c in cameras}
        calib: dict[str, CameraCalibration] = {}
        for state in self.frame_states[self.shared_frames:]:
            self.world.client.restoreState(stateId=state)
            for cam in cameras:
                image, cal = renderer.render(self.world, cam)
                frames[cam].append(image)
                calib.setdefault(cam, cal)
        return frames, calib


def scene_rng(task_name: str, seed: int) -> np.random.Generator:
    """The scene randomiser of (task, seed): independent of Python's hash seed."""
    digest = hashlib.sha256(f"scene:{task_name}:{seed}".encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


def _sample(rng: np.random.Generator, low: float, high: float) -> float:
    return float(low if high == low else rng.uniform(low, high))


def build_scene(world: World, task: TaskSpec, seed: int) -> dict[str, Any]:
    """Reset the world and place the task's fixtures and objects for ``seed``.

    Returns:
        The sampled scene: per body its kind, position, yaw, colour and description.
    """
    world.reset()
    rng = scene_rng(task.name, seed)
    placed: dict[str, tuple[float, float, float]] = {}  # name -> x, y, yaw
    footprints: list[tuple[float, float, float]] = []  # x, y, radius
    scene: dict[str, Any] = {}

    def choose(name: str, place: Any, radius: float) -> tuple[float, float, float]:
        for _ in range(200):
            dx, dy, dyaw = (_sample(rng, r.low, r.high) for r in (place.x, place.y, place.yaw))
            if place.relative_to is not None:
                bx, by, byaw = placed[place.relative_to]
                x = bx + math.cos(byaw) * dx - math.sin(byaw) * dy
                y = by + math.sin(byaw) * dx + math.cos(byaw) * dy
                yaw = byaw + dyaw
            else:
                x, y, yaw = dx, dy, dyaw
            if all(math.hypot(x - fx, y - fy) >= max(task.min_separation_m, radius + fr) for fx, fy, fr in footprints):
                return x, y, yaw
        raise RuntimeError(f"task {task.name}: could not place {name!r} without overlap (seed {seed})")

    fixture_radius = {"drawer": 0.17, "lidbox": 0.12, "button": 0.06, "tray": 0.09, "plate": 0.07, "marker": 0.0,
                      "shelf": 0.15, "socket": 0.08, "door": 0.15, "knob": 0.06}
    for spec in placement_order(task):
        if hasattr(spec, "kind"):
            _place_fixture(world, spec, choose, placed, footprints, scene, fixture_radius[spec.kind])
        else:
            _place_object(world, spec, choose, placed, footprints, scene, rng)
    return scene


def placement_order(task: TaskSpec) -> list[Any]:
    """Fixtures and objects in file order, except that a body comes after the body it is placed on or
    relative to (the loader has rejected unknown references and cycles)."""
    specs: list[Any] = [*task.fixtures, *task.objects]
    ordered: list[Any] = []
    done: set[str] = set()

    def visit(spec: Any) -> None:
        if spec.name in done:
            return
        for ref in (spec.place.relative_to, getattr(spec, "on", None)):
            if ref is not None:
                visit(next(b for b in specs if b.name == ref))
        done.add(spec.name)
        ordered.append(spec)

    for spec in specs:
        visit(spec)
    return ordered


def _place_fixture(world: World, fx: Any, choose: Any, placed: dict, footprints: list, scene: dict,
                   radius: float) -> None:
    x, y, yaw = choose(fx.name, fx.place, radius)
    color = assets.rgba(fx.color)
    world.add_fixture(fx.name, kind=fx.kind, position=(x, y, 0.0), yaw=yaw, color=color,
                      description=fx.description, initial_joint=fx.joint)
    placed[fx.name] = (x, y, yaw)
    if fx.kind != "marker":
        footprints.append((x, y, radius))
    scene[fx.name] = {"kind": fx.kind, "x": x, "y": y, "yaw": yaw, "color": list(color),
                      "description": fx.description, "joint": fx.joint}


def _place_object(world: World, obj: Any, choose: Any, placed: dict, footprints: list, scene: dict,
                  rng: np.random.Generator) -> None:
    if obj.shape == "box":
        half_z, radius = obj.size[2] / 2, max(obj.size[0], obj.size[1]) * 0.6
    elif obj.shape == "cylinder":
        half_z, radius = obj.size[1] / 2, obj.size[0]
    else:  # sphere or a generated mesh shape
        half_z, radius = shapes.rest_extent(obj.shape, obj.size)
    if obj.on is not None:
        bx, by, byaw = placed[obj.on]
        x, y, yaw = bx, by, byaw + _sample(rng, obj.place.yaw.low, obj.place.yaw.high)
        support = world.bodies[obj.on]
        base_z = support.points.get("top_z", 2 * support.half_extents[2])
    else:
        x, y, yaw = choose(obj.name, obj.place, radius)
        base_z = 0.0
        footprints.append((x, y, radius))
    color = assets.rgba(obj.color)
    world.add_primitive(obj.name, shape=obj.shape, size=tuple(obj.size), position=(x, y, base_z + half_z + 0.001),
                        yaw=yaw, color=color, mass_kg=obj.mass, friction=obj.friction, description=obj.description)
    placed[obj.name] = (x, y, yaw)
    scene[obj.name] = {"kind": obj.shape, "x": x, "y": y, "yaw": yaw, "color": list(color),
                       "description": obj.description, "distractor": obj.distractor, "size": list(obj.size)}


def _anchor_point(world: World, anchor: str, spec: KeyframeSpec) -> tuple[np.ndarray, float]:
    """World position of the keyframe's anchor point and the anchor's (symmetry-reduced) yaw."""
    body = world.bodies[anchor]
    p = body.points
    point = spec.point
    if body.is_fixture:
        moving = point in ("handle", "drawer_interior", "drawer_front")
        pos, quat = world.link_pose(anchor) if moving else world.body_pose(anchor)
        yaw = yaw_of(quat) if not moving else yaw_of(world.body_pose(anchor)[1])
        local = _fixture_local_point(body.kind, p, spec)
        rot = np.array(world.client.getMatrixFromQuaternion(quat.tolist())).reshape(3, 3)
        return pos + rot @ local, yaw
    pos, quat = world.body_pose(anchor)
    yaw = yaw_of(quat)
    if body.yaw_symmetry_rad >= 2 * math.pi - 1e-6:
        yaw = 0.0
    elif body.yaw_symmetry_rad > 0:
        s = body.yaw_symmetry_rad
        yaw = (yaw + s / 2) % s - s / 2
    if point == "center":
        return pos, yaw
    if point == "top":
        return pos + np.array([0, 0, body.half_extents[2]]), yaw
    if point == "bottom":
        return pos - np.array([0, 0, body.half_extents[2]]), yaw
    raise ValueError(f"unknown point {point!r} of object {anchor!r}")


def _fixture_local_point(kind: str, p: dict[str, float], spec: KeyframeSpec) -> np.ndarray:
    point = spec.point
    if kind == "drawer" and point == "handle":
        return np.array([p["handle_x"], 0.0, p["handle_z"]])
    if kind == "drawer" and point == "drawer_interior":
        return np.array([-0.02, 0.0, p["floor_z"]])
    if kind == "drawer" and point == "drawer_front":
        return np.array([p["front_x"], 0.0, p["handle_z"]])
    if kind == "lidbox" and point == "lid_arc":
        # A point at 0.55 of the lid's length (clear of the knob), ``normal`` metres out of its top face.
        r = p["lid_length"] * 0.55
        a = spec.angle
        n = spec.normal + 0.014
        return np.array([p["hinge_x"] - r * math.cos(a) + n * math.sin(a), 0.0,
                         p["hinge_z"] + r * math.sin(a) + n * math.cos(a)])
    if kind == "lidbox" and point == "knob":
        r = p["knob_offset"]
        a = spec.angle
        base = np.array([p["hinge_x"] - r * math.cos(a), 0.0, p["hinge_z"] + r * math.sin(a)])
        normal = np.array([math.sin(a), 0.0, math.cos(a)])
        return base + normal * (p["knob_height"] - 0.012)
    if kind == "lidbox" and point == "interior":
        return np.array([0.0, 0.0, 0.01])
    if kind in ("button", "plate") and point in ("top", "center"):
        return np.array([0.0, 0.0, p["top_z"]])
    if kind == "tray" and point in ("interior", "center"):
        return np.array([0.0, 0.0, p["floor_z"]])
    if kind == "shelf" and point in ("top", "center"):
        return np.array([0.0, 0.0, p["top_z"]])
    if kind == "socket" and point == "interior":
        return np.array([0.0, 0.0, p["floor_z"]])
    if kind == "socket" and point in ("top", "center"):
        return np.array([0.0, 0.0, p["top_z"]])
    if kind == "marker" and point == "center":
        return np.zeros(3)
    if kind in ("door", "knob"):
        return assets.fixture_point(kind, p, point, spec.angle, spec.normal)
    raise ValueError(f"unknown point {point!r} of a {kind} fixture")


def resolve_target(world: World, spec: KeyframeSpec, anchor: str) -> Target:
    """The world target of a keyframe now (anchors are evaluated when the keyframe starts)."""
    if anchor == "world":
        base, yaw = np.zeros(3), 0.0
    elif anchor == "gripper":
        base, quat = world.ee_pose()
        offset = np.array(spec.offset)
        return Target(base + offset, quat, spec.gripper)
    else:
        base, yaw = _anchor_point(world, anchor, spec)
    c, s = math.cos(yaw), math.sin(yaw)
    ox, oy, oz = spec.offset
    pos = base + np.array([c * ox - s * oy, s * ox + c * oy, oz])
    roll, pitch, ryaw = spec.rpy
    quat = euler_to_quat((roll, pitch, ryaw + (yaw if spec.orient == "anchor" else 0.0)))
    if spec.point == "knob" and spec.angle != 0.0:
        # A hand holding the lid's handle turns with the lid about the hinge axis.
        axis = (-math.sin(yaw), math.cos(yaw), 0.0)
        turn = world.client.getQuaternionFromAxisAngle(axis, spec.angle)
        _, q = world.client.multiplyTransforms((0, 0, 0), turn, (0, 0, 0), quat.tolist())
        quat = np.array(q)
    return Target(pos, quat, spec.gripper)


class _Recorder:
    """Step hook that records, every step, the robot, every body's pose, what the hand holds and the contacts.

    Contacts are recorded as names: the bodies touching a finger, the bodies touching any other robot
    link, and the bodies (other than the robot) touching the held body, i.e. what supports it.

    It runs after every simulation step, so it keeps the client's query functions bound once (each
    attribute read of a ``BulletClient`` builds a new partial) and stores plain tuples, converted to
    arrays once at the end; the values are the ones :class:`World`'s accessors return.
    """

    def __init__(self, world: World, buttons: list[str]) -> None:
        self.world = world
        self.active_keyframe = -1
        self.rows_q: list[tuple[float, ...]] = []
        self.rows_ee: list[tuple[float, ...]] = []
        self.rows_grip: list[float] = []
        self.rows_kf: list[int] = []
        self.rows_step: list[int] = []
        self.rows_held: list[str | None] = []
        self.rows_finger: list[str] = []
        self.rows_arm: list[str] = []
        self.rows_support: list[str] = []
        self.obj_names = list(world.bodies)
        self.obj_rows: list[tuple[int, int, tuple[float, ...], tuple[float, ...], float]] = []
        self.first_press_step: dict[str, int] = {}
        self.names_by_uid = {b.uid: n for n, b in world.bodies.items()}
        self.names_by_uid[world.table] = "table"
        c = world.client
        self._contact_points = c.getContactPoints
        self._base_pose = c.getBasePositionAndOrientation
        self._joint_state = c.getJointState
        self._joint_states = c.getJointStates
        self._link_state = c.getLinkState
        self._robot = world.robot
        self._robot_joints = (*ARM_JOINTS, *FINGER_JOINTS)
        self._finger_links = frozenset(FINGER_JOINTS)
        self._uids = [(i, world.bodies[n].uid, world.bodies[n].joint) for i, n in enumerate(self.obj_names)]
        self._fixed = {i: self._base_pose(uid) for i, uid, _ in self._uids if world.bodies[self.obj_names[i]].is_fixture}
        # Buttons not yet pressed: (name, uid, joint, press threshold).
        self._buttons = [(b, world.bodies[b].uid, world.bodies[b].joint, PRESS_FRACTION * world.bodies[b].points["travel"])
                         for b in buttons]

    def __call__(self, world: World) -> None:
        step = world.step_count
        self.rows_step.append(step)
        self.rows_q.append(tuple(s[0] for s in self._joint_states(self._robot, self._robot_joints)))
        ee = self._link_state(self._robot, EE_LINK, computeForwardKinematics=True)
        self.rows_ee.append((*ee[4], *ee[5]))
        self.rows_grip.append(world.finger_target_m)
        self.rows_kf.append(self.active_keyframe)
        self.record_contacts(world)
        if self._buttons:
            for entry in list(self._buttons):
                name, uid, joint, threshold = entry
                if float(self._joint_state(uid, joint)[0]) >= threshold:
                    self.first_press_step[name] = step
                    self._buttons.remove(entry)
        self.sample_objects(step)

    def record_contacts(self, world: World) -> None:
        names = self.names_by_uid
        held = world.attached[0] if world.attached else None
        finger: set[str] = set()
        arm: set[str] = set()
        finger_links = self._finger_links
        for p in self._contact_points(bodyA=self._robot):
            other = names.get(p[2])
            if other is None:
                continue
            (finger if p[3] in finger_links else arm).add(other)
        support: set[str] = set()
        if held is not None:
            for p in self._contact_points(bodyA=world.bodies[held].uid):
                other = names.get(p[2])
                if other is not None:
                    support.add(other)
        self.rows_held.append(held)
        self.rows_finger.append(",".join(sorted(finger)))
        self.rows_arm.append(",".join(sorted(arm)))
        self.rows_support.append(",".join(sorted(support)))

    def sample_objects(self, step: int) -> None:
        rows = self.obj_rows
        fixed = self._fixed
        base_pose, joint_state = self._base_pose, self._joint_state
        nan = float("nan")
        for i, uid, joint in self._uids:
            pos, quat = fixed[i] if i in fixed else base_pose(uid)
            rows.append((i, step, pos, quat, nan if joint is None else joint_state(uid, joint)[0]))


@dataclass
class ResumePoint:
    """The nominal run as keyframe ``k`` starts, handed to ``run_episode``'s ``on_keyframe`` callback.

    A failure changes nothing before its first perturbed keyframe (:func:`divergence_keyframe`), so its
    rollout up to there is the nominal one. pybullet's saved states do not hold everything the solver
    carries from step to step (the broadphase's pair cache and its incremental clean-up, hence the
    islands solved together), so a failure resumed in a world restored with ``restoreState`` after
    another rollout can differ in the last float bits. A copy of the whole process taken here
    (``os.fork``) holds all of it: :meth:`run` continues the episode with a failure in such a copy and
    gives the same rollout as re-simulating from the start.
    """

    world: World
    task: TaskSpec
    seed: int
    k: int
    t0: float
    scene: dict[str, Any]
    rec: _Recorder
    initial_positions: dict[str, np.ndarray]
    keyframes: list[dict[str, Any]]
    grasped: list[str | None]
    previous: Target
    frame_states: list[int]

    def run(self, injection: Injection) -> Rollout:
        """Continue this episode with ``injection`` from keyframe ``k``; call it in a forked copy only.

        It takes over the world, the recorder and the lists of the nominal run; the result's first
        ``k + 1`` frames are the nominal's (``shared_frames``) and have snapshots from it.
        """
        plan = injection.reorder(nominal_plan(self.task))
        return _execute(self.world, self.task, self.seed, injection, t0=time.perf_counter(), scene=self.scene,
                        rec=self.rec, initial_positions=self.initial_positions, plan=plan, first_k=self.k,
                        previous=self.previous, keyframes=self.keyframes, grasped=self.grasped,
                        frame_states=self.frame_states, on_keyframe=None, shared_frames=self.k + 1)


def nominal_plan(task: TaskSpec) -> list[PlannedKeyframe]:
    """The task file's keyframes as executed without a failure."""
    return [PlannedKeyframe(kf, i, kf.anchor) for i, kf in enumerate(task.keyframes)]


def divergence_keyframe(task: TaskSpec, injection: Injection, plan: list[PlannedKeyframe]) -> int:
    """The first keyframe at which a failure's rollout can differ from the nominal one.

    An injection acts at its keyframe, at its perturbed keyframes and wherever its reordered ``plan``
    differs from the task file's (the :class:`Injection` contract: nothing happens before).
    """
    nominal = nominal_plan(task)
    candidates = [injection.keyframe, *injection.perturbed_keyframes()]
    candidates += [i for i, (a, b) in enumerate(zip(plan, nominal, strict=True))
                   if (a.source_k, a.anchor) != (b.source_k, b.anchor)]
    return max(0, min(candidates))


def run_episode(
    world: World, task: TaskSpec, seed: int, injection: Injection | None = None, *,
    on_keyframe: Callable[[ResumePoint], None] | None = None,
) -> Rollout:
    """Execute (task, seed, injection) in ``world`` and return what it recorded.

    The world stays at the end state so that :meth:`Rollout.render` can restore frame snapshots.

    Args:
        world: the simulator (reset here).
        task: the task.
        seed: the scene seed.
        injection: a failure, or None for the nominal episode.
        on_keyframe: called as each keyframe starts, before anything of it is done, with the
            :class:`ResumePoint` there (the generator forks failures from it).
    """
    t0 = time.perf_counter()
    scene = build_scene(world, task, seed)
    buttons = [f.name for f in task.fixtures if f.kind == "button"]
    rec = _Recorder(world, buttons)
    world.step_hooks.append(rec)
    for _ in range(INITIAL_SETTLE_STEPS):
        world.step()
    initial_positions = {n: world.body_pose(n)[0] for n in world.bodies}
    plan = nominal_plan(task)
    if injection is not None:
        plan = injection.reorder(plan)
    start_pos, start_quat = world.ee_pose()
    return _execute(world, task, seed, injection, t0=t0, scene=scene, rec=rec, initial_positions=initial_positions,
                    plan=plan, first_k=0, previous=Target(start_pos, start_quat, "none"), keyframes=[], grasped=[],
                    frame_states=[world.client.saveState()], on_keyframe=on_keyframe)


def _execute(world: World, task: TaskSpec, seed: int, injection: Injection | None, *, t0: float,
             scene: dict[str, Any], rec: _Recorder, initial_positions: dict[str, np.ndarray],
             plan: list[PlannedKeyframe], first_k: int, previous: Target, keyframes: list[dict[str, Any]],
             grasped: list[str | None], frame_states: list[int],
             on_keyframe: Callable[[ResumePoint], None] | None, shared_frames: int = 0) -> Rollout:
    """Keyframes ``first_k``.. of an episode whose earlier keyframes are recorded in ``rec``."""
    ctrl = Controller(world)
    perturbed = injection.perturbed_keyframes() if injection is not None else set()
    for k in range(first_k, len(plan)):
        planned = plan[k]
        if on_keyframe is not None:
            t_callback = time.perf_counter()
            on_keyframe(ResumePoint(world, task, seed, k, t0, scene, rec, initial_positions, keyframes, grasped,
                                    previous, frame_states))
            t0 += time.perf_counter() - t_callback  # the callback's time is not this episode's simulation
        rec.active_keyframe = k
        start_step = world.step_count + 1
        nominal_anchor = task.keyframes[planned.source_k].anchor
        nominal_target = resolve_target(world, planned.spec, nominal_anchor)
        # What sub-task k of the task file asks for now (differs from ``nominal_target`` after a swap).
        expected = resolve_target(world, task.keyframes[k], task.keyframes[k].anchor)
        target = resolve_target(world, planned.spec, planned.anchor)
        if injection is not None:
            target = injection.modify_target(k, target, previous)
            hook_k = k

            def step_hook(w: World, _k: int = hook_k, _start: int = start_step) -> None:
                injection.on_step(w, _k, w.step_count - _start + 1)

            world.step_hooks.append(step_hook)
        ctrl.move_to(target.pos, target.quat, speed_mps=planned.spec.speed_mps)
        reached_pos, reached_quat = world.ee_pose()
        if target.gripper == "close":
            ctrl.close_gripper()
        elif target.gripper == "open":
            ctrl.open_gripper()
        else:
            ctrl.hold(5)
        if injection is not None:
            world.step_hooks.remove(step_hook)
        # A close attaches after its last step: the held body "after" that step includes it.
        rec.rows_held[-1] = world.attached[0] if world.attached else None
        grasped.append(world.attached[0] if world.attached else None)
        keyframes.append({
            "k": k, "source_k": planned.source_k, "anchor": planned.anchor,
            "nominal_pos": tuple(nominal_target.pos.tolist()), "nominal_quat": tuple(nominal_target.quat.tolist()),
            "target_pos": tuple(target.pos.tolist()), "target_quat": tuple(target.quat.tolist()),
            "reached_pos": tuple(reached_pos.tolist()), "reached_quat": tuple(reached_quat.tolist()),
            "expected_pos": tuple(expected.pos.tolist()), "expected_quat": tuple(expected.quat.tolist()),
            "gripper_action": target.gripper, "perturbed": k in perturbed,
            "step_index": start_step, "end_step": world.step_count,
        })
        frame_states.append(world.client.saveState())
        previous = target
    rec.active_keyframe = -1
    if injection is not None and hasattr(injection, "finish"):
        injection.finish()
    for _ in range(FINAL_SETTLE_STEPS):
        world.step()
    ctx = PredicateContext(world, initial_positions, dict(rec.first_press_step))
    success = evaluate(task.success, ctx)
    # The last frame shows the settled end state.
    world.client.removeState(frame_states[-1])
    frame_states[-1] = world.client.saveState()
    world.step_hooks.remove(rec)

    n = len(rec.rows_step)
    ee = np.array(rec.rows_ee, dtype=np.float32).reshape(n, 7)
    steps = {
        "step": np.array(rec.rows_step, dtype=np.int64),
        "t": (np.array(rec.rows_step, dtype=np.float64) * (1.0 / 240.0)).astype(np.float32),
        "q": np.array(rec.rows_q, dtype=np.float32).reshape(n, 9),
        "ee_pos": ee[:, :3].copy(),
        "ee_quat": ee[:, 3:].copy(),
        "gripper_command": np.array(rec.rows_grip, dtype=np.float32),
        "active_keyframe": np.array(rec.rows_kf, dtype=np.int16),
        "held": list(rec.rows_held),
        "finger_contacts": list(rec.rows_finger),
        "arm_contacts": list(rec.rows_arm),
        "held_contacts": list(rec.rows_support),
    }
    m = len(rec.obj_rows)
    objects = {
        "object": [rec.obj_names[r[0]] for r in rec.obj_rows],
        "step": np.array([r[1] for r in rec.obj_rows], dtype=np.int64),
        "pos": np.array([r[2] for r in rec.obj_rows], dtype=np.float32).reshape(m, 3),
        "quat": np.array([r[3] for r in rec.obj_rows], dtype=np.float32).reshape(m, 4),
        "joint": np.array([r[4] for r in rec.obj_rows], dtype=np.float32),
    }
    scene["press_steps"] = dict(rec.first_press_step)
    slip_step = getattr(injection, "slip_step", None) if injection is not None else None
    return Rollout(task, seed, bool(success), scene, keyframes, steps, objects, frame_states,
                   time.perf_counter() - t0, world, grasped, slip_step=slip_step,
                   discard_reason=getattr(injection, "discard_reason", None) if injection is not None else None,
                   shared_frames=shared_frames)


def scene_json(scene: dict[str, Any]) -> str:
    """Canonical JSON of a sampled scene."""
    return json.dumps(scene, sort_keys=True, separators=(",", ":"))


__all__ = ["Injection", "PlannedKeyframe", "ResumePoint", "Rollout", "Target", "build_scene",
           "divergence_keyframe", "run_episode"]
