"""Synthetic shards of the real record schemas, made fast; for tests and benchmarks of the store.

The rows follow the dataset-folder contract (:mod:`failgen_core.dataset.records`): one episode has K
keyframes, K QA pairs (sub-task k is "no" from the failed sub-task on), a few steps and object
poses. Values are random but reproducible from ``seed``; no simulation runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow as pa

from failgen_core.dataset.records import (
    GENERATOR_VERSION,
    EpisodeRecord,
    KeyframeRecord,
    ObjectPoseRecord,
    QARecord,
    StepRecord,
    columns_table,
)
from failgen_core.dataset.shards import write_shard
from failgen_core.dataset.vocabulary import FAILURE_MODES, FAILURE_SPECS

TASKS = ("pick_cube", "stack_blocks", "open_drawer", "put_in_tray", "push_button", "lift_lid", "slide_block", "sort_colors")
FAILURE_TYPES = ("none", *FAILURE_MODES)
_EXPLAIN = {name: spec.synthetic_phrase for name, spec in FAILURE_SPECS.items()}
_OBJECTS = ("red cube", "blue block", "drawer handle", "green cube", "tray", "lid", "button")
CAMERAS = ("front", "overhead", "wrist")


def _hex_ids(rng: np.random.Generator, n: int) -> list[str]:
    return [f"{x:016x}" for x in rng.integers(0, 2**63 - 1, size=n, dtype=np.int64).tolist()]


def _vec(rng: np.random.Generator, n: int, size: int) -> pa.FixedSizeListArray:
    values = pa.array(rng.random(n * size, dtype=np.float32), type=pa.float32())
    return pa.FixedSizeListArray.from_arrays(values, size)


def write_synthetic_shard(
    root: Path,
    shard_id: str,
    *,
    n_episodes: int,
    keyframes: int = 4,
    steps_per_episode: int = 3,
    seed: int = 0,
    tasks: tuple[str, ...] = TASKS,
) -> dict[str, int]:
    """Write ``root/shards/<shard_id>/`` with all five Parquet files and ``shard.json``.

    Args:
        root: the dataset root (created if missing).
        shard_id: the shard folder name; also the ``shard_id`` column.
        n_episodes: episodes in the shard; the shard holds ``n_episodes * keyframes`` QA pairs.
        keyframes: K, the keyframes (and sub-tasks) per episode.
        steps_per_episode: rows of steps.parquet per episode (objects.parquet has as many per object).
        seed: random seed; the same arguments give the same files.
        tasks: task names to draw from.

    Returns:
        Row counts per table: ``{"episodes": .., "keyframes": .., "qa": .., "steps": .., "objects": ..}``.
    """
    rng = np.random.default_rng(seed)
    folder = Path(root) / "shards" / shard_id
    folder.mkdir(parents=True, exist_ok=True)
    n, k = n_episodes, keyframes
    ep_ids = _hex_ids(rng, n)
    task_ix = rng.integers(0, len(tasks), size=n)
    ep_task = [tasks[i] for i in task_ix.tolist()]
    ep_seed = rng.integers(0, 10_000, size=n)
    ftype_ix = rng.integers(0, len(FAILURE_TYPES), size=n)
    ep_type = [FAILURE_TYPES[i] for i in ftype_ix.tolist()]
    ep_mode = [FAILURE_MODES.get(t, "none") for t in ep_type]
    fail_k = rng.integers(0, k, size=n).tolist()
    fkey = [None if t == "none" else fk for t, fk in zip(ep_type, fail_k, strict=True)]
    episodes = columns_table(
        EpisodeRecord,
        {
            "episode_id": ep_ids,
            "task": ep_task,
            "seed": ep_seed,
            "failure_type": ep_type,
            "failure_mode": ep_mode,
            "failure_keyframe": pa.array(fkey, type=pa.int64()),
            "failed_subtask": pa.array(fkey, type=pa.int64()),
            "failure_spec": [json.dumps({"type": t, "keyframe": f}) for t, f in zip(ep_type, fkey, strict=True)],
            "params": ["{}"] * n,
            "source_episode_id": pa.array([None] * n, type=pa.string()),
            "success": [t == "none" for t in ep_type],
            "num_keyframes": np.full(n, k),
            "num_steps": np.full(n, steps_per_episode),
            "scene": ["{}"] * n,
            "shard_id": [shard_id] * n,
            "generator_version": [GENERATOR_VERSION] * n,
            "sim_seconds": rng.random(n),
            "render_seconds": rng.random(n),
        },
    )
    m = n * k
    rep = np.repeat(np.arange(n), k)
    sub = np.tile(np.arange(k), n)
    keyframes_t = columns_table(
        KeyframeRecord,
        {
            "episode_id": [ep_ids[i] for i in rep.tolist()],
            "k": sub,
            "source_k": sub,
            "anchor": ["world"] * m,
            "nominal_pos": _vec(rng, m, 3),
            "nominal_quat": _vec(rng, m, 4),
            "target_pos": _vec(rng, m, 3),
            "target_quat": _vec(rng, m, 4),
            "reached_pos": _vec(rng, m, 3),
            "reached_quat": _vec(rng, m, 4),
            "gripper_action": ["none"] * m,
            "perturbed": [fkey[e] == s for e, s in zip(rep.tolist(), sub.tolist(), strict=True)],
            "step_index": sub * 10,
            "end_step": sub * 10 + 9,
        },
    )
    obj_ix = rng.integers(0, len(_OBJECTS), size=m).tolist()
    amount = rng.integers(1, 60, size=m).tolist()
    qa_type, qa_label, qa_expl = [], [], []
    for e, s, o, a in zip(rep.tolist(), sub.tolist(), obj_ix, amount, strict=True):
        t = ep_type[e]
        failed = fkey[e] is not None and s >= fkey[e]
        qa_type.append(t)
        qa_label.append("no" if failed else "yes")
        qa_expl.append("No, " + _EXPLAIN[t].format(o=_OBJECTS[o], n=a) + "." if failed else "Yes.")
    qa = columns_table(
        QARecord,
        {
            "qa_id": _hex_ids(rng, m),
            "episode_id": [ep_ids[i] for i in rep.tolist()],
            "task": [ep_task[i] for i in rep.tolist()],
            "seed": ep_seed[rep],
            "subtask": sub,
            "question": [f"<image>\nDid the robot succeed at sub-task {s} of {ep_task[e]}?" for e, s in zip(rep.tolist(), sub.tolist(), strict=True)],
            "label": qa_label,
            "explanation": qa_expl,
            "terse_explanation": [x.split(" the ")[0] for x in qa_expl],
            "failure_type": qa_type,
            "failure_mode": [FAILURE_MODES.get(t, "none") for t in qa_type],
            "grid_path": [f"grids/{ep_task[e]}/{ep_ids[e]}/{s}.png" for e, s in zip(rep.tolist(), sub.tolist(), strict=True)],
            "camera_order": [",".join(CAMERAS)] * m,
            "shard_id": [shard_id] * m,
        },
    )
    ns = n * steps_per_episode
    srep = np.repeat(np.arange(n), steps_per_episode)
    step_no = np.tile(np.arange(steps_per_episode), n)
    steps = columns_table(
        StepRecord,
        {
            "episode_id": [ep_ids[i] for i in srep.tolist()],
            "step": step_no,
            "t": (step_no / 240.0).astype(np.float32),
            "q": _vec(rng, ns, 9),
            "ee_pos": _vec(rng, ns, 3),
            "ee_quat": _vec(rng, ns, 4),
            "gripper_command": rng.random(ns, dtype=np.float32),
            "active_keyframe": (step_no % k).astype(np.int16),
        },
    )
    objects = columns_table(
        ObjectPoseRecord,
        {
            "episode_id": [ep_ids[i] for i in srep.tolist()],
            "object": ["cube"] * ns,
            "step": step_no,
            "pos": _vec(rng, ns, 3),
            "quat": _vec(rng, ns, 4),
            "joint": np.full(ns, np.nan, dtype=np.float32),
        },
    )
    manifest = {"shard_id": shard_id, "planned": n, "kept": n, "discarded": 0, "errored": 0,
                "generator_version": GENERATOR_VERSION}
    write_shard(folder, tables={"episodes.parquet": episodes, "keyframes.parquet": keyframes_t, "qa.parquet": qa,
                                "steps.parquet": steps, "objects.parquet": objects}, manifest=manifest)
    return {"episodes": n, "keyframes": m, "qa": m, "steps": ns, "objects": ns}


def write_synthetic_dataset_json(root: Path) -> None:
    """Write a minimal ``root/dataset.json`` like the generator's."""
    Path(root).mkdir(parents=True, exist_ok=True)
    info = {"generator_version": GENERATOR_VERSION, "cameras": list(CAMERAS), "image_size": [256, 256],
            "template_set": "synthetic"}
    (Path(root) / "dataset.json").write_text(json.dumps(info))
