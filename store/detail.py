"""The detail of one episode: rows from the store, trajectories from the shard's Parquet, image files.

Trajectories (``steps.parquet``) and object poses (``objects.parquet``) stay in the shards and are
read on demand, filtered by episode id. Every path comes from the dataset and is resolved inside
the dataset root; a path that escapes it is refused and noted in :attr:`EpisodeDetail.problems`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from failgen_core.dataset.records import ObjectPoseRecord, StepRecord, arrow_schema
from store.errors import PathEscapeError


@dataclass
class EpisodeDetail:
    """Everything the UI shows about one episode."""

    episode: dict[str, Any]  # the episode row (EpisodeRecord columns)
    keyframes: list[dict[str, Any]]  # KeyframeRecord rows, by k
    qa: list[dict[str, Any]]  # QA rows (effective values, review status) by subtask, plus "grid_file"
    steps: pa.Table  # StepRecord rows of this episode, by step (empty when unreadable)
    objects: pa.Table  # ObjectPoseRecord rows of this episode, by object and step
    images: dict[str, Path]  # "<camera>_<frame>" -> absolute image path, for the files that exist
    shard_path: Path | None  # the shard folder the episode came from
    problems: list[str] = field(default_factory=list)  # refused paths, unreadable files

    @property
    def has_trajectory(self) -> bool:
        """Whether a 3D replay was recorded: False for imported episodes (grids and QA only)."""
        return self.steps.num_rows > 0


def read_episode_rows(path: Path, record_type: type, episode_id: str, sort_keys: list[str]) -> pa.Table:
    """Rows of one episode from a shard Parquet file, sorted by ``sort_keys``."""
    schema = arrow_schema(record_type)
    table = pq.read_table(path, filters=[("episode_id", "=", episode_id)], schema=schema)
    if table.num_rows:
        indices = pc.sort_indices(table, sort_keys=[(k, "ascending") for k in sort_keys])
        table = table.take(indices)
    return table


def build_detail(
    *,
    episode: dict[str, Any],
    keyframes: list[dict[str, Any]],
    qa: list[dict[str, Any]],
    shard_rel: str | None,
    resolve: Callable[[str], Path],
) -> EpisodeDetail:
    """Assemble an :class:`EpisodeDetail` from store rows, reading Parquet and listing images.

    Args:
        episode: the episode row.
        keyframes: its keyframe rows.
        qa: its QA rows.
        shard_rel: the shard folder relative to the root (from the ``shard`` table), if known.
        resolve: resolves a dataset-relative path inside the root (raises PathEscapeError).
    """
    problems: list[str] = []
    episode_id = episode["episode_id"]
    for row in qa:
        try:
            row["grid_file"] = resolve(row["grid_path"])
        except PathEscapeError as exc:
            row["grid_file"] = None
            problems.append(f"grid of {row['qa_id']}: {exc}")
    shard_path: Path | None = None
    steps = arrow_schema(StepRecord).empty_table()
    objects = arrow_schema(ObjectPoseRecord).empty_table()
    if shard_rel is not None:
        try:
            shard_path = resolve(shard_rel)
        except PathEscapeError as exc:
            problems.append(f"shard: {exc}")
    if shard_path is not None:
        try:
            steps = read_episode_rows(shard_path / "steps.parquet", StepRecord, episode_id, ["step"])
        except Exception as exc:  # an unreadable file is reported, the rest still shows
            problems.append(f"{shard_path / 'steps.parquet'}: {exc}")
        try:
            objects = read_episode_rows(
                shard_path / "objects.parquet", ObjectPoseRecord, episode_id, ["object", "step"]
            )
        except Exception as exc:
            problems.append(f"{shard_path / 'objects.parquet'}: {exc}")
    images: dict[str, Path] = {}
    try:
        rel_folder = f"images/{episode['task']}/{episode_id}"
        folder = resolve(rel_folder)
        if folder.is_dir():
            for png in sorted(folder.glob("*.png")):
                try:
                    images[png.stem] = resolve(f"{rel_folder}/{png.name}")  # refuses links out of the root
                except PathEscapeError as exc:
                    problems.append(f"image: {exc}")
    except PathEscapeError as exc:
        problems.append(f"images: {exc}")
    return EpisodeDetail(
        episode=episode,
        keyframes=keyframes,
        qa=qa,
        steps=steps,
        objects=objects,
        images=images,
        shard_path=shard_path,
        problems=problems,
    )
