"""Episodes to draw: the replay model of the dataset folder, or a robot-only fallback from the store.

:func:`failgen_core.dataset.replay.read_episode` reads everything the scene needs from the dataset folder
(geometry, poses, cameras). Datasets written before scene records existed, and the synthetic
stores of the benchmarks, have no ``scene.json``: for those :func:`load_episode` builds the same
:class:`~failgen_core.dataset.replay.EpisodeReplay` from the store's rows and ``steps.parquet`` with the
robot, the end-effector path, the keyframes and the table, and says why in ``problems``.
"""

from __future__ import annotations

import functools
import json
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from failgen_core.dataset import replay as rp
from failgen_core.importers import is_imported

# The table of failgen_core/sim/world.py: a box of half extents (0.55, 0.75, 0.025) at (0.45, 0, -0.025).
_TABLE = {"pos": (0.45, 0.0, -0.025), "size": (1.1, 1.5, 0.05), "rgba": (0.82, 0.78, 0.7, 1.0)}
_EYE = tuple(tuple(float(v) for v in row) for row in np.eye(4))


@dataclass
class LoadedEpisode:
    """An episode ready to draw, with what could not be read."""

    replay: rp.EpisodeReplay
    complete: bool  # False: the robot-only fallback (no scene record)
    problems: list[str] = field(default_factory=list)
    imported: bool = False  # an imported pair: nothing was simulated, there is no replay to draw


def default_table(n: int) -> rp.BodyTrack:
    """The simulator's table as a body track of ``n`` steps."""
    visual = rp.Visual(shape="box", size=_TABLE["size"], radius=None, length=None, link_from_visual=_EYE,
                       rgba=_TABLE["rgba"])
    return rp.BodyTrack(
        name="table", kind="table", description="table", is_fixture=False, rgba=_TABLE["rgba"],
        links=(rp.Link(name="table", joint=None, visuals=(visual,)),),
        positions=np.tile(np.asarray(_TABLE["pos"], float), (n, 1)), quats=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
        joint=np.full(n, np.nan), recorded_steps=np.array([], dtype=np.int64))


def _vec(values: Any, width: int) -> np.ndarray:
    if hasattr(values, "combine_chunks"):
        values = values.combine_chunks()
    flat = values.flatten().to_numpy(zero_copy_only=False) if len(values) else np.zeros(0)
    return np.asarray(flat, dtype=float).reshape(-1, width)


def _episode_rows(store: Any, episode_id: str) -> tuple[dict[str, Any], list[dict[str, Any]], Any, dict[str, Path]] | None:
    """(episode row, keyframe rows, steps table, images) from the store and the shard's steps.parquet."""
    from failgen_core.dataset.records import StepRecord, arrow_schema
    from store.detail import read_episode_rows

    ep = store.episode(episode_id)
    if ep is None:
        return None
    keyframes = store.sql("SELECT * FROM keyframe WHERE episode_id = ? ORDER BY k", [episode_id]).dicts()
    shard = store.sql("SELECT path FROM shard WHERE shard_id = ?", [ep["shard_id"]]).rows
    steps = arrow_schema(StepRecord).empty_table()
    if shard:
        path = store.resolve_path(shard[0][0]) / "steps.parquet"
        if path.exists():
            steps = read_episode_rows(path, StepRecord, episode_id, ["step"])
    images: dict[str, Path] = {}
    folder = Path(store.root) / "images" / ep["task"] / episode_id
    if folder.is_dir():
        images = {png.stem: png for png in sorted(folder.glob("*.png"))}
    return ep, keyframes, steps, images


def fallback_episode(store: Any, episode_id: str) -> rp.EpisodeReplay | None:
    """A robot-only replay from the store's rows (no bodies but the table, no cameras); None if unknown."""
    found = _episode_rows(store, episode_id)
    if found is None:
        return None
    ep, keyframe_rows, steps, image_files = found
    n = steps.num_rows
    params = json.loads(ep.get("params") or "{}") if isinstance(ep.get("params"), str) else {}
    failure_type = ep.get("failure_type") or "none"
    keyframes = []
    for kf in keyframe_rows:
        perturbed = bool(kf["perturbed"])
        keyframes.append(rp.KeyframeMarker(
            k=int(kf["k"]), source_k=int(kf["source_k"]), anchor=kf["anchor"],
            nominal_pos=tuple(kf["nominal_pos"]), nominal_quat=tuple(kf["nominal_quat"]),
            target_pos=tuple(kf["target_pos"]), target_quat=tuple(kf["target_quat"]),
            reached_pos=tuple(kf["reached_pos"]), reached_quat=tuple(kf["reached_quat"]),
            gripper_action=kf["gripper_action"], perturbed=perturbed, step_index=int(kf["step_index"]),
            end_step=int(kf["end_step"]), failure_type=failure_type if perturbed else "none",
            failure_params=params if perturbed else {},
            label=rp.failure_label(int(kf["k"]), failure_type if perturbed else "none", params)))
    step_numbers = steps.column("step").to_numpy().astype(np.int64) if n else np.zeros(0, np.int64)
    frame_steps = (int(step_numbers[0]) if n else 0, *[kf.end_step for kf in keyframes])
    images: dict[tuple[str, int], Path] = {}
    for stem, path in image_files.items():
        cam, _, frame = stem.rpartition("_")
        if frame.isdigit():
            images[(cam, int(frame))] = path
    return rp.EpisodeReplay(
        root=store.root, episode_id=episode_id, task=ep["task"], seed=int(ep["seed"]), failure_type=failure_type,
        failure_mode=ep.get("failure_mode") or "none", failure_keyframe=ep.get("failure_keyframe"),
        failed_subtask=ep.get("failed_subtask"), params=params, source_episode_id=ep.get("source_episode_id"),
        success=bool(ep.get("success")), shard_id=ep.get("shard_id") or "",
        steps=step_numbers, t=steps.column("t").to_numpy().astype(float) if n else np.zeros(0),
        q=_vec(steps.column("q"), 9) if n else np.zeros((0, 9)),
        ee_pos=_vec(steps.column("ee_pos"), 3) if n else np.zeros((0, 3)),
        ee_quat=_vec(steps.column("ee_quat"), 4) if n else np.zeros((0, 4)),
        gripper_command=steps.column("gripper_command").to_numpy().astype(float) if n else np.zeros(0),
        active_keyframe=steps.column("active_keyframe").to_numpy().astype(int) if n else np.zeros(0, int),
        bodies=(), table=default_table(n), robot=rp.RobotModel(urdf_path=rp.robot_urdf_path()),
        keyframes=tuple(keyframes), frame_steps=frame_steps, cameras={}, images=images, qa=())


class EpisodeCache:
    """A small shared LRU of loaded episodes (every tab reads the same files)."""

    def __init__(self, store: Any, size: int = 16) -> None:
        self.store = store
        self._lock = threading.Lock()
        self._load = functools.lru_cache(maxsize=size)(self._load_uncached)

    def loaded(self) -> int:
        """How many episodes the cache holds (benchmarks tell first loads from cached ones by it)."""
        return int(self._load.cache_info().currsize)

    def get(self, episode_id: str) -> LoadedEpisode | None:
        """The episode (cached), or None when the store does not know it."""
        with self._lock:
            return self._load(episode_id)

    def _load_uncached(self, episode_id: str) -> LoadedEpisode | None:
        row = self.store.episode(episode_id)
        if row is None:
            return None
        if is_imported(row):
            fallback = fallback_episode(self.store, episode_id)
            if fallback is None:
                return None
            return LoadedEpisode(fallback, False, [
                "No 3D replay was recorded for imported data: this pair was imported, so only its grid and QA "
                "are shown."], imported=True)
        scene_file = Path(self.store.root) / "images" / row["task"] / episode_id / rp.SCENE_FILE
        try:
            if not scene_file.exists():  # checked first: reading the shard twice costs the most
                raise rp.ReplayError(f"{scene_file}: no scene record (dataset generated before scene records)")
            return LoadedEpisode(rp.read_episode(self.store.root, episode_id, shard_id=row.get("shard_id")), True)
        except (rp.ReplayError, OSError, KeyError, ValueError) as exc:
            fallback = fallback_episode(self.store, episode_id)
            if fallback is None:
                return None
            return LoadedEpisode(fallback, False, [f"robot and path only: {exc}"])
