"""A tiny dataset folder of the real schema: nominal episodes, their perturbations, grids and QA."""

from __future__ import annotations

import io
import json
from dataclasses import dataclass
from pathlib import Path

import pyarrow.parquet as pq
from PIL import Image

from failgen_core.dataset import ids
from failgen_core.dataset.records import (
    GENERATOR_VERSION,
    EpisodeRecord,
    KeyframeRecord,
    ObjectPoseRecord,
    QARecord,
    StepRecord,
    image_checksum,
    parquet_write_options,
    to_table,
)

ANSWERS = {
    "grasp": "No, the gripper never closed on the red block.",
    "slip": "No, the red block slipped out of the gripper.",
    "translation_x": "No, the gripper's target was shifted 5 cm along the x axis.",
    "rotation_z": "No, the gripper's yaw was off by 30 degrees.",
    "wrong_object": "No, the robot handled the wrong object.",
}
MODES = {"grasp": "no_grasp", "slip": "slip", "translation_x": "translation", "rotation_z": "rotation",
         "wrong_object": "wrong_object", "none": "none"}


@dataclass(frozen=True)
class Dataset:
    """What the factory wrote."""

    root: Path
    episodes: list[EpisodeRecord]
    qa: list[QARecord]


def png_bytes(seed: int) -> bytes:
    """A small PNG whose pixels depend on ``seed``."""
    img = Image.new("RGB", (6, 4), ((seed * 37) % 256, (seed * 91) % 256, (seed * 13) % 256))
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def make_dataset(root: Path, *, tasks: tuple[str, ...] = ("pick_cube", "stack_blocks", "open_drawer"),
                 seeds: range = range(4), failures: tuple[str, ...] = ("grasp", "slip"), keyframes: int = 3,
                 shard_id: str = "s0000", checksums: bool = False) -> Dataset:
    """Write ``root`` with one shard: per (task, seed) a nominal episode and one episode per failure.

    With ``checksums`` each QA row records its grid's checksum, as the generator writes it;
    without, the shard is one written before checksums were recorded.

    The failure of type i is injected at keyframe ``(seed + i) % keyframes``; labels follow the
    project's convention (sub-task k is "no" when k >= failed sub-task).
    """
    episodes: list[EpisodeRecord] = []
    qa: list[QARecord] = []
    counter = 0
    for task in tasks:
        for seed in seeds:
            nominal_id = ids.episode_id(task, seed, None, GENERATOR_VERSION)
            specs: list[tuple[str, int | None]] = [("none", None)]
            specs += [(ft, (seed + i) % keyframes) for i, ft in enumerate(failures)]
            for ftype, fk in specs:
                spec = None if ftype == "none" else {"type": ftype, "keyframe": fk}
                eid = nominal_id if spec is None else ids.episode_id(task, seed, spec, GENERATOR_VERSION)
                episodes.append(EpisodeRecord(
                    episode_id=eid, task=task, seed=seed, failure_type=ftype, failure_mode=MODES[ftype],
                    failure_keyframe=fk, failed_subtask=fk, failure_spec=json.dumps(spec), params="{}",
                    source_episode_id=None if spec is None else nominal_id, success=spec is None,
                    num_keyframes=keyframes, num_steps=10, scene="{}", shard_id=shard_id,
                    generator_version=GENERATOR_VERSION, sim_seconds=0.1, render_seconds=0.2,
                ))
                for k in range(keyframes):
                    failed = fk is not None and k >= fk
                    grid = f"grids/{task}/{eid}/{k}.png"
                    path = root / grid
                    path.parent.mkdir(parents=True, exist_ok=True)
                    data = png_bytes(counter)
                    path.write_bytes(data)
                    counter += 1
                    qa.append(QARecord(
                        qa_id=ids.qa_id(eid, k), episode_id=eid, task=task, seed=seed, subtask=k,
                        question=f"<image>\nDid the robot complete sub-task {k} of {task}?",
                        label="no" if failed else "yes",
                        explanation=(ANSWERS[ftype] if fk == k else "No, an earlier sub-task had already failed.")
                        if failed else "Yes, it succeeded.",
                        terse_explanation="No." if failed else "Yes.",
                        failure_type=ftype, failure_mode=MODES[ftype], grid_path=grid,
                        camera_order="front,overhead,wrist", shard_id=shard_id,
                        grid_sha256=image_checksum(data) if checksums else None,
                    ))
    folder = root / "shards" / shard_id
    folder.mkdir(parents=True, exist_ok=True)
    tables = {
        "episodes.parquet": (EpisodeRecord, to_table(EpisodeRecord, episodes)),
        "keyframes.parquet": (KeyframeRecord, to_table(KeyframeRecord, [])),
        "steps.parquet": (StepRecord, to_table(StepRecord, [])),
        "objects.parquet": (ObjectPoseRecord, to_table(ObjectPoseRecord, [])),
        "qa.parquet": (QARecord, to_table(QARecord, qa)),
    }
    for name, (record, table) in tables.items():
        pq.write_table(table, folder / name, **parquet_write_options(record))
    (folder / "shard.json").write_text(json.dumps({"shard_id": shard_id, "kept": len(episodes)}))
    (root / "dataset.json").write_text(json.dumps({"generator_version": GENERATOR_VERSION}))
    return Dataset(root=root, episodes=episodes, qa=qa)
