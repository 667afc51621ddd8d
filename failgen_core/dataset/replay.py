"""A replay model of one episode that needs no simulator: what the UI and the Rerun logger draw.

:func:`read_episode` reads one episode from a dataset folder alone (no store, no pybullet): the
episode, keyframe, step and object rows of its shard, and the scene record the generator wrote
next to its images (``images/<task>/<episode_id>/scene.json``, see :mod:`failgen_core.generation.scene_record`).
The result, :class:`EpisodeReplay`, holds per recorded step the robot's joint configuration and
end-effector pose, every body's pose and fixture joint (interpolated where objects were recorded at
a stride), the active keyframe; plus every body's visual geometry and colour, the keyframes with
their perturbation labels, the frame -> step map, the cameras' calibrations at every frame, and
the episode's images and QA rows.

Importing this module imports neither pybullet nor :mod:`failgen_core.sim` (a test checks it).

Conventions: poses are (position m, quaternion x, y, z, w) in the world frame (robot base at the
origin, table top at z = 0); 4x4 matrices are named ``world_from_<frame>``; cameras use OpenCV axes
(x right, y down, z forward).
"""

from __future__ import annotations

import importlib.util
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from failgen_core.dataset.kinematics import (  # re-exported: the replay model's public names
    EE_LINK_NAME,
    ROBOT_JOINT_NAMES,
    RobotModel,
    joint_motion,
    joint_motions,
    matrix_to_quat,
    origin_matrix,
    pose_matrix,
    quat_to_matrix,
    quats_to_matrices,
    rpy_to_matrix,
)
from failgen_core.errors import FailAtlasError
from failgen_core.failures.spec import REGISTRY

SCENE_FORMAT = "failatlas.scene/1"
SCENE_FILE = "scene.json"
ROBOT_URDF_REF = "pybullet_data:franka_panda/panda.urdf"



class ReplayError(FailAtlasError, ValueError):
    """A dataset folder cannot be replayed: a missing or unreadable file, an unknown episode."""


# ----------------------------------------------------------------------------- records
@dataclass(frozen=True)
class Visual:
    """One visual primitive of a link (dimensions in metres)."""

    shape: str  # "box", "cylinder" (axis along local z), "sphere" or "mesh" (a generated shape)
    size: tuple[float, float, float] | None  # full extents of a box; None otherwise
    radius: float | None  # cylinder / sphere radius
    length: float | None  # cylinder length
    link_from_visual: tuple[tuple[float, ...], ...]  # 4x4 pose of the primitive's centre in its link
    rgba: tuple[float, float, float, float]  # colour, 0..1
    # A mesh's (n, 3) vertices in the visual frame (m) and (m, 3) vertex indices; None otherwise.
    vertices: np.ndarray | None = field(default=None, compare=False)
    faces: np.ndarray | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Joint:
    """The joint that moves a fixture link relative to its parent (URDF semantics)."""

    name: str
    type: str  # "prismatic", "revolute" or "fixed"
    parent: str  # parent link name
    parent_from_joint: tuple[tuple[float, ...], ...]  # 4x4 of the joint origin in the parent link
    axis: tuple[float, float, float]
    lower: float
    upper: float


@dataclass(frozen=True)
class Link:
    """A link of a body: its joint (None for the root link) and its visuals."""

    name: str
    joint: Joint | None
    visuals: tuple[Visual, ...]


@dataclass(frozen=True, eq=False)
class BodyTrack:
    """A body (free object, fixture or the static table) with its geometry and its pose per step.

    Arrays are indexed like :attr:`EpisodeReplay.steps` (one row per recorded step).
    """

    name: str
    kind: str  # box, cylinder, sphere, mug, ring, lshape, drawer, lidbox, button, tray, plate, marker, table
    description: str  # words used in questions, e.g. "red block"
    is_fixture: bool
    rgba: tuple[float, float, float, float]  # the body's colour (fixtures: their main colour)
    links: tuple[Link, ...]  # links[0] is the base
    positions: np.ndarray  # (n, 3) base position per step
    quats: np.ndarray  # (n, 4) base quaternion (x, y, z, w) per step
    joint: np.ndarray  # (n,) fixture joint position per step (m or rad); NaN for free objects
    recorded_steps: np.ndarray  # the steps objects.parquet holds for this body (before interpolation)

    def world_from_base(self, i: int) -> np.ndarray:
        """4x4 base pose at step row ``i``."""
        return pose_matrix(self.positions[i], self.quats[i])

    def link_poses(self, i: int) -> dict[str, np.ndarray]:
        """4x4 ``world_from_link`` of every link at step row ``i`` (fixture joints applied)."""
        poses = {self.links[0].name: self.world_from_base(i)}
        for link in self.links[1:]:
            j = link.joint
            if j is None:
                poses[link.name] = poses[self.links[0].name]
                continue
            value = float(self.joint[i]) if j.type != "fixed" else float("nan")
            poses[link.name] = poses[j.parent] @ np.array(j.parent_from_joint) @ joint_motion(j.type, j.axis, value)
        return poses

    def link_poses_all(self) -> dict[str, np.ndarray]:
        """(n, 4, 4) ``world_from_link`` of every link at every step (vectorised :meth:`link_poses`)."""
        base = np.tile(np.eye(4), (len(self.positions), 1, 1))
        base[:, :3, :3] = quats_to_matrices(self.quats)
        base[:, :3, 3] = self.positions
        poses = {self.links[0].name: base}
        for link in self.links[1:]:
            j = link.joint
            if j is None:
                poses[link.name] = base
                continue
            values = self.joint if j.type != "fixed" else np.full(len(base), np.nan)
            poses[link.name] = poses[j.parent] @ np.array(j.parent_from_joint) @ joint_motions(j.type, j.axis, values)
        return poses


@dataclass(frozen=True, eq=False)
class CameraModel:
    """A camera's pinhole intrinsics (pixels) and its extrinsics at every frame."""

    name: str
    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    world_from_camera: np.ndarray  # (frames, 4, 4), OpenCV axes; fixed cameras repeat one pose

    @property
    def intrinsics(self) -> np.ndarray:
        """The 3x3 pinhole matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def at_frame(self, frame: int) -> np.ndarray:
        """4x4 ``world_from_camera`` at ``frame``."""
        return self.world_from_camera[frame]


@dataclass(frozen=True)
class KeyframeMarker:
    """A keyframe: the nominal target, the commanded (maybe perturbed) target, what was reached."""

    k: int  # executed index
    source_k: int  # index in the task file (differs after swapped keyframes)
    anchor: str
    nominal_pos: tuple[float, float, float]
    nominal_quat: tuple[float, float, float, float]
    target_pos: tuple[float, float, float]
    target_quat: tuple[float, float, float, float]
    reached_pos: tuple[float, float, float]
    reached_quat: tuple[float, float, float, float]
    gripper_action: str  # "open", "close" or "none"
    perturbed: bool
    step_index: int  # first step of this keyframe's motion
    end_step: int  # last step (inclusive)
    failure_type: str  # the episode's failure type where this keyframe is perturbed, else "none"
    failure_params: dict[str, Any] = field(default_factory=dict)  # the episode's sampled parameters, if perturbed
    label: str = ""  # "k2", or for a perturbed keyframe "k2 <type> +4.1 cm" (see failure_label)


@dataclass(frozen=True)
class QAItem:
    """A generated QA pair of the episode (as qa.parquet holds it; the store may hold a correction)."""

    qa_id: str
    subtask: int
    question: str
    label: str
    explanation: str
    grid_file: Path  # absolute path of the grid image


def pybullet_data_dir() -> Path:
    """The folder of the ``pybullet_data`` package, found without importing pybullet."""
    spec = importlib.util.find_spec("pybullet_data")
    if spec is None or not spec.submodule_search_locations:
        raise ReplayError("the pybullet_data package is not installed (it comes with pybullet==3.2.7)")
    return Path(next(iter(spec.submodule_search_locations)))


def robot_urdf_path(ref: str = ROBOT_URDF_REF) -> Path:
    """Resolve a robot URDF reference of a scene record (``pybullet_data:<relative path>``)."""
    if ref.startswith("pybullet_data:"):
        path = pybullet_data_dir() / ref.split(":", 1)[1]
    else:
        path = Path(ref)
    if not path.exists():
        raise ReplayError(f"robot URDF {path} does not exist (scene record reference {ref!r})")
    return path


# ----------------------------------------------------------------------------- the episode
@dataclass(frozen=True, eq=False)
class EpisodeReplay:
    """One episode, ready to draw. Per-step arrays share one row index ``i`` (0..num_steps-1)."""

    root: Path  # the dataset folder
    episode_id: str
    task: str
    seed: int
    failure_type: str  # "none" for a nominal episode
    failure_mode: str
    failure_keyframe: int | None
    failed_subtask: int | None
    params: dict[str, Any]  # the failure's sampled parameters
    source_episode_id: str | None  # the nominal episode of the same (task, seed); None when nominal
    success: bool
    shard_id: str
    steps: np.ndarray  # (n,) simulation step numbers
    t: np.ndarray  # (n,) seconds since the episode start
    q: np.ndarray  # (n, 9) joint positions in :data:`ROBOT_JOINT_NAMES` order (rad, m)
    ee_pos: np.ndarray  # (n, 3) end-effector position (between the fingertips)
    ee_quat: np.ndarray  # (n, 4)
    gripper_command: np.ndarray  # (n,) commanded opening per finger (m)
    active_keyframe: np.ndarray  # (n,) keyframe being executed; -1 while settling
    bodies: tuple[BodyTrack, ...]  # objects and fixtures, in scene order
    table: BodyTrack  # the static table
    robot: RobotModel
    keyframes: tuple[KeyframeMarker, ...]
    frame_steps: tuple[int, ...]  # step number of each frame 0..K (frame 0 = initial scene)
    cameras: dict[str, CameraModel]  # in grid row order
    images: dict[tuple[str, int], Path]  # (camera, frame) -> image file (files that exist)
    qa: tuple[QAItem, ...]  # by subtask
    extra_steps: dict[str, np.ndarray] = field(default_factory=dict)  # further steps.parquet columns, if any

    @property
    def num_steps(self) -> int:
        """Number of recorded steps."""
        return int(len(self.steps))

    @property
    def num_frames(self) -> int:
        """Number of frames (K + 1)."""
        return len(self.frame_steps)

    @property
    def frame_rows(self) -> tuple[int, ...]:
        """Row index of each frame's step (frame -> row)."""
        return tuple(self.row_of_step(s) for s in self.frame_steps)

    def row_of_step(self, step: int) -> int:
        """Row index of a step number (the last row at or before it)."""
        i = int(np.searchsorted(self.steps, step, side="right")) - 1
        return min(max(i, 0), self.num_steps - 1)

    def frame_of_row(self, i: int) -> int:
        """The last frame whose step is at or before row ``i``."""
        step = int(self.steps[i])
        return max(0, int(np.searchsorted(np.asarray(self.frame_steps), step, side="right")) - 1)

    def body(self, name: str) -> BodyTrack:
        """A body by name (KeyError naming the known ones)."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(f"no body {name!r} in episode {self.episode_id}; bodies: {', '.join(b.name for b in self.bodies)}")

    def subtask_of_row(self, i: int) -> int:
        """The sub-task (keyframe) a row belongs to: the active one, or the last started one while settling."""
        k = int(self.active_keyframe[i])
        if k >= 0:
            return k
        started = [kf.k for kf in self.keyframes if kf.step_index <= int(self.steps[i])]
        return started[-1] if started else 0


# ----------------------------------------------------------------------------- reading
_SHARD_INDEX: dict[Path, tuple[frozenset[str], dict[str, str]]] = {}


def _read_parquet(path: Path, episode_id: str | None, sort: list[str] | None = None,
                  columns: list[str] | None = None) -> pa.Table:
    if not path.exists():
        raise ReplayError(f"{path}: file is missing")
    try:
        filters = [("episode_id", "=", episode_id)] if episode_id is not None else None
        table = pq.read_table(path, filters=filters, columns=columns)
    except Exception as exc:  # noqa: BLE001 - any reader failure is a corrupt file here
        raise ReplayError(f"{path}: cannot read Parquet ({type(exc).__name__}: {exc})") from exc
    if sort and table.num_rows:
        table = table.take(pc.sort_indices(table, sort_keys=[(k, "ascending") for k in sort]))
    return table


def find_shard(root: Path, episode_id: str) -> str:
    """The shard folder name holding ``episode_id`` (scans ``shards/*/episodes.parquet`` once per root)."""
    shards_dir = Path(root) / "shards"
    if not shards_dir.is_dir():
        raise ReplayError(f"{shards_dir}: no shards folder (is {root} a dataset folder?)")
    names = frozenset(p.name for p in shards_dir.iterdir() if p.is_dir() and not p.name.startswith("."))
    cached = _SHARD_INDEX.get(shards_dir)
    if cached is None or cached[0] != names or episode_id not in cached[1]:
        index: dict[str, str] = {}
        for name in sorted(names):
            path = shards_dir / name / "episodes.parquet"
            if not path.exists():
                continue
            for eid in _read_parquet(path, None, columns=["episode_id"]).column("episode_id").to_pylist():
                index[eid] = name
        _SHARD_INDEX[shards_dir] = (names, index)
        cached = _SHARD_INDEX[shards_dir]
    if episode_id not in cached[1]:
        raise ReplayError(f"episode {episode_id!r} is in none of the {len(names)} shards under {shards_dir}")
    return cached[1][episode_id]


def _inside(root: Path, rel: str) -> Path:
    path = (root / rel).resolve()
    if not path.is_relative_to(root.resolve()):
        raise ReplayError(f"path {rel!r} escapes the dataset folder {root}")
    return path


def _grid_file(root: Path, rel: str) -> Path:
    """The grid's file inside the dataset, or the one composed from its frames when it is not written."""
    path = _inside(root, rel)
    if not path.exists():
        from failgen_core.grid import composed_grid_file

        return composed_grid_file(root, rel) or path
    return path


def failure_label(k: int, failure_type: str, params: dict[str, Any]) -> str:
    """A keyframe's label: "k2" or, for a perturbed one, "k2", the type and its spec's detail ("+4.1 cm")."""
    if failure_type in ("none", ""):
        return f"k{k}"
    spec = REGISTRY.get(failure_type)
    detail = spec.label(k, params) if spec is not None else ""
    return f"k{k} {failure_type} {detail}".rstrip()


def _f32(table: pa.Table, name: str, width: int | None = None) -> np.ndarray:
    col = table.column(name).combine_chunks()
    if width is None:
        return col.to_numpy(zero_copy_only=False).astype(np.float64)
    flat = col.flatten() if isinstance(col, pa.FixedSizeListArray) else pc.list_flatten(col)
    return flat.to_numpy(zero_copy_only=False).astype(np.float64).reshape(-1, width)


def _interpolate(steps: np.ndarray, at: np.ndarray, pos: np.ndarray, quat: np.ndarray,
                 joint: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses at steps ``at`` from samples at ``steps`` (exact at samples; nlerp between; held outside)."""
    if len(steps) == 0:
        n = len(at)
        return np.zeros((n, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), np.full(n, np.nan)
    hi = np.clip(np.searchsorted(steps, at, side="left"), 0, len(steps) - 1)
    lo = np.clip(hi - 1, 0, len(steps) - 1)
    exact = steps[hi] == at
    lo = np.where(exact, hi, lo)
    span = (steps[hi] - steps[lo]).astype(np.float64)
    w = np.where(span > 0, (at - steps[lo]) / np.where(span > 0, span, 1.0), 0.0)
    w = np.clip(w, 0.0, 1.0)[:, None]
    out_pos = pos[lo] * (1 - w) + pos[hi] * w
    q0, q1 = quat[lo], quat[hi].copy()
    flip = np.sum(q0 * q1, axis=1) < 0
    q1[flip] *= -1
    out_quat = q0 * (1 - w) + q1 * w
    mixed = w[:, 0] > 0
    out_quat[mixed] /= np.linalg.norm(out_quat[mixed], axis=1, keepdims=True)
    out_pos[~mixed] = pos[lo][~mixed]
    out_quat[~mixed] = quat[lo][~mixed]
    out_joint = joint[lo] * (1 - w[:, 0]) + joint[hi] * w[:, 0]
    out_joint[~mixed] = joint[lo][~mixed]
    return out_pos, out_quat, out_joint


def _links(items: list[dict[str, Any]]) -> tuple[Link, ...]:
    out = []
    for item in items:
        j = item.get("joint")
        joint = None if j is None else Joint(
            name=j["name"], type=j["type"], parent=j["parent"],
            parent_from_joint=tuple(map(tuple, origin_matrix(j["xyz"], j["rpy"]).tolist())),
            axis=tuple(j["axis"]), lower=float(j["lower"]), upper=float(j["upper"]))
        visuals = tuple(Visual(
            shape=v["shape"], size=tuple(v["size"]) if v["shape"] == "box" else None,
            radius=v.get("radius"), length=v.get("length"),
            link_from_visual=tuple(map(tuple, origin_matrix(v["xyz"], v["rpy"]).tolist())),
            rgba=tuple(v["rgba"]),
            vertices=np.asarray(v["vertices"], dtype=float).reshape(-1, 3) if v["shape"] == "mesh" else None,
            faces=np.asarray(v["faces"], dtype=np.int64).reshape(-1, 3) if v["shape"] == "mesh" else None,
        ) for v in item["visuals"])
        out.append(Link(item["name"], joint, visuals))
    return tuple(out)


def read_scene_record(path: Path) -> dict[str, Any]:
    """Read and check a scene record (``scene.json``)."""
    if not path.exists():
        raise ReplayError(f"{path}: scene record is missing (datasets generated before scene records "
                          "cannot be replayed; generate them again)")
    try:
        record = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ReplayError(f"{path}: cannot read the scene record ({exc})") from exc
    if not isinstance(record, dict) or record.get("format") != SCENE_FORMAT:
        raise ReplayError(f"{path}: not a scene record of format {SCENE_FORMAT!r}")
    for key in ("bodies", "table", "frame_steps", "cameras", "robot"):
        if key not in record:
            raise ReplayError(f"{path}: scene record lacks the field {key!r}")
    return record


def body_tracks(scene: dict[str, Any], objects: pa.Table, steps: np.ndarray, *,
                source: Path | str = "objects.parquet") -> tuple[tuple[BodyTrack, ...], BodyTrack]:
    """Every body of a scene record with its poses at ``steps`` (from one episode's object rows), and the table.

    Raises:
        ReplayError: a body of the scene record has no rows (the message names ``source``).
    """
    obj_names = np.asarray(objects.column("object").to_pylist(), dtype=object)
    obj_steps = objects.column("step").to_numpy().astype(np.int64)
    obj_pos, obj_quat, obj_joint = _f32(objects, "pos", 3), _f32(objects, "quat", 4), _f32(objects, "joint")
    bodies = []
    for item in scene["bodies"]:
        mask = obj_names == item["name"]
        if not mask.any():
            raise ReplayError(f"{source}: no poses of body {item['name']!r}")
        order = np.argsort(obj_steps[mask], kind="stable")
        at = obj_steps[mask][order]
        pos, quat, joint = _interpolate(at, steps, obj_pos[mask][order], obj_quat[mask][order], obj_joint[mask][order])
        bodies.append(BodyTrack(
            name=item["name"], kind=item["kind"], description=item.get("description", item["name"]),
            is_fixture=bool(item["is_fixture"]), rgba=tuple(item["rgba"]), links=_links(item["links"]),
            positions=pos, quats=quat, joint=joint, recorded_steps=at))
    tb = scene["table"]
    n = len(steps)
    table = BodyTrack(
        name="table", kind="table", description="table", is_fixture=False,
        rgba=tuple(tb["links"][0]["visuals"][0]["rgba"]), links=_links(tb["links"]),
        positions=np.tile(np.asarray(tb["pos"], dtype=float), (n, 1)),
        quats=np.tile(np.asarray(tb["quat"], dtype=float), (n, 1)), joint=np.full(n, np.nan),
        recorded_steps=np.array([], dtype=np.int64))
    return tuple(bodies), table


def read_episode(root: Path | str, episode_id: str, *, shard_id: str | None = None) -> EpisodeReplay:
    """Read one episode of a dataset folder into an :class:`EpisodeReplay` (no store, no simulator).

    Args:
        root: the dataset folder.
        episode_id: the episode to read.
        shard_id: the shard folder holding it when known (e.g. from the store); else found by scanning.

    Raises:
        ReplayError: the episode is unknown, or a file it needs is missing or unreadable (the message
            names the file).
    """
    root = Path(root)
    shard = shard_id or find_shard(root, episode_id)
    shard_dir = _inside(root, f"shards/{shard}")
    ep_rows = _read_parquet(shard_dir / "episodes.parquet", episode_id).to_pylist()
    if not ep_rows:
        raise ReplayError(f"{shard_dir / 'episodes.parquet'}: no episode {episode_id!r}")
    ep = ep_rows[0]
    try:
        params = json.loads(ep["params"] or "{}")
    except json.JSONDecodeError as exc:
        raise ReplayError(f"{shard_dir / 'episodes.parquet'}: episode {episode_id}: params is not JSON ({exc})") from exc
    steps_t = _read_parquet(shard_dir / "steps.parquet", episode_id, ["step"])
    if steps_t.num_rows == 0:
        raise ReplayError(f"{shard_dir / 'steps.parquet'}: no steps of episode {episode_id!r}")
    kf_t = _read_parquet(shard_dir / "keyframes.parquet", episode_id, ["k"])
    obj_t = _read_parquet(shard_dir / "objects.parquet", episode_id, ["object", "step"])
    qa_t = _read_parquet(shard_dir / "qa.parquet", episode_id, ["subtask"])
    image_dir = _inside(root, f"images/{ep['task']}/{episode_id}")
    scene = read_scene_record(image_dir / SCENE_FILE)

    steps = steps_t.column("step").to_numpy().astype(np.int64)
    try:
        core = {"t", "q", "ee_pos", "ee_quat", "gripper_command", "active_keyframe", "step", "episode_id"}
        extra = {name: steps_t.column(name).to_numpy(zero_copy_only=False)
                 for name in steps_t.column_names if name not in core
                 and not pa.types.is_nested(steps_t.schema.field(name).type)}
        t = _f32(steps_t, "t")
        q = _f32(steps_t, "q", 9)
        ee_pos, ee_quat = _f32(steps_t, "ee_pos", 3), _f32(steps_t, "ee_quat", 4)
        grip = _f32(steps_t, "gripper_command")
        active = steps_t.column("active_keyframe").to_numpy().astype(np.int64)
    except (KeyError, ValueError, pa.ArrowInvalid) as exc:
        raise ReplayError(f"{shard_dir / 'steps.parquet'}: unexpected columns ({exc})") from exc

    bodies, table = body_tracks(scene, obj_t, steps, source=shard_dir / "objects.parquet")

    failure_type = ep["failure_type"]
    keyframes = []
    for row in kf_t.to_pylist():
        perturbed = bool(row["perturbed"])
        ftype = failure_type if perturbed else "none"
        keyframes.append(KeyframeMarker(
            k=row["k"], source_k=row["source_k"], anchor=row["anchor"],
            nominal_pos=tuple(row["nominal_pos"]), nominal_quat=tuple(row["nominal_quat"]),
            target_pos=tuple(row["target_pos"]), target_quat=tuple(row["target_quat"]),
            reached_pos=tuple(row["reached_pos"]), reached_quat=tuple(row["reached_quat"]),
            gripper_action=row["gripper_action"], perturbed=perturbed, step_index=row["step_index"],
            end_step=row["end_step"], failure_type=ftype, failure_params=dict(params) if perturbed else {},
            label=failure_label(row["k"], ftype, params)))

    cameras = {}
    for name, cam in scene["cameras"].items():
        cameras[name] = CameraModel(
            name=name, fx=float(cam["fx"]), fy=float(cam["fy"]), cx=float(cam["cx"]), cy=float(cam["cy"]),
            width=int(cam["width"]), height=int(cam["height"]),
            world_from_camera=np.asarray(cam["world_from_camera"], dtype=float).reshape(-1, 4, 4))
    order = _camera_order(root, list(cameras))
    cameras = {c: cameras[c] for c in order}
    frame_steps = tuple(int(s) for s in scene["frame_steps"])
    images = {}
    for cam in cameras:
        for f in range(len(frame_steps)):
            path = image_dir / f"{cam}_{f}.png"
            if path.exists():
                images[(cam, f)] = path
    qa = tuple(QAItem(qa_id=r["qa_id"], subtask=r["subtask"], question=r["question"], label=r["label"],
                      explanation=r["explanation"], grid_file=_grid_file(root, r["grid_path"]))
               for r in qa_t.to_pylist())
    return EpisodeReplay(
        root=root, episode_id=episode_id, task=ep["task"], seed=int(ep["seed"]), failure_type=failure_type,
        failure_mode=ep["failure_mode"], failure_keyframe=ep["failure_keyframe"],
        failed_subtask=ep["failed_subtask"], params=params, source_episode_id=ep["source_episode_id"],
        success=bool(ep["success"]), shard_id=shard, steps=steps, t=t, q=q, ee_pos=ee_pos, ee_quat=ee_quat,
        gripper_command=grip, active_keyframe=active, bodies=bodies, table=table,
        robot=RobotModel(robot_urdf_path(scene["robot"].get("urdf", ROBOT_URDF_REF))),
        keyframes=tuple(keyframes), frame_steps=frame_steps, cameras=cameras, images=images, qa=qa,
        extra_steps=extra)


def _camera_order(root: Path, names: list[str]) -> list[str]:
    """Cameras in the dataset's grid row order (dataset.json), others after."""
    try:
        listed = json.loads((root / "dataset.json").read_text()).get("cameras", [])
    except (OSError, json.JSONDecodeError):
        listed = []
    return [c for c in listed if c in names] + [c for c in names if c not in listed]


def divergence_step(episode: EpisodeReplay, nominal: EpisodeReplay, *, threshold_m: float = 0.005) -> int | None:
    """The first step where the end-effector paths of two episodes are more than ``threshold_m`` apart.

    Steps are compared by step number over the range both recorded; a path that ends earlier than the
    other diverges at its end when they were apart there. Returns None when they never diverge.
    """
    common, ia, ib = np.intersect1d(episode.steps, nominal.steps, return_indices=True)
    if len(common) == 0:
        return None
    dist = np.linalg.norm(episode.ee_pos[ia] - nominal.ee_pos[ib], axis=1)
    apart = np.nonzero(dist > threshold_m)[0]
    return int(common[apart[0]]) if len(apart) else None


__all__ = [
    "BodyTrack", "CameraModel", "EE_LINK_NAME", "EpisodeReplay", "Joint", "KeyframeMarker",
    "Link", "QAItem", "ROBOT_JOINT_NAMES", "ROBOT_URDF_REF", "ReplayError", "RobotModel", "SCENE_FILE", "SCENE_FORMAT",
    "Visual", "body_tracks", "divergence_step", "failure_label", "find_shard", "joint_motion", "joint_motions",
    "matrix_to_quat", "origin_matrix", "pose_matrix", "pybullet_data_dir", "quat_to_matrix", "quats_to_matrices",
    "read_episode", "read_scene_record", "robot_urdf_path", "rpy_to_matrix",
]
