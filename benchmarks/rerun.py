"""Rerun recordings per typical episode (3 cameras, 256x256): size and time, and the replay model's cost.

Generates a small dataset (or uses ``--root``), then for every episode reads the replay model and
writes a recording with the default options, and with variants (no robot meshes, visual meshes),
printing one JSON line per variant with medians and ratios to the default. Also prints the cost of
the scene record the generator writes per kept episode, next to the episode's own generation cost.
Budget (issue 12): <= 5 MB and <= 1 s per typical episode.

    python benchmarks/rerun.py --tasks open_drawer,pick_and_lift,stack_two_blocks --seeds 1
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

# Run as a script, this file's folder comes first on sys.path and "import rerun" would find this file.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import pyarrow.parquet as pq  # noqa: E402

from explorer.rerun import RerunOptions, import_rerun, read_with_nominal, save_episode  # noqa: E402


def episode_ids(root: Path) -> list[str]:
    ids: list[str] = []
    for shard in sorted((root / "shards").iterdir()):
        if (shard / "episodes.parquet").exists():
            ids += pq.read_table(shard / "episodes.parquet", columns=["episode_id"]).column("episode_id").to_pylist()
    return ids


def measure(root: Path, ids: list[str], options: RerunOptions, out: Path) -> dict:
    read_s, log_s, sizes = [], [], []
    for eid in ids:
        t0 = time.perf_counter()
        episode, nominal = read_with_nominal(root, eid)
        t1 = time.perf_counter()
        path = save_episode(out / f"{eid}.rrd", episode, nominal=nominal, options=options)
        t2 = time.perf_counter()
        read_s.append(t1 - t0)
        log_s.append(t2 - t1)
        sizes.append(os.path.getsize(path))
        path.unlink()
    total = [r + w for r, w in zip(read_s, log_s, strict=True)]
    return {
        "episodes": len(ids), "read_s_p50": round(statistics.median(read_s), 4),
        "log_s_p50": round(statistics.median(log_s), 4), "total_s_p50": round(statistics.median(total), 4),
        "total_s_max": round(max(total), 4), "mb_p50": round(statistics.median(sizes) / 1e6, 3),
        "mb_max": round(max(sizes) / 1e6, 3),
    }


def scene_record_cost(root: Path) -> dict:
    """Per kept episode: the scene record's build + write time against the shard's seconds per episode."""
    from failgen_core.episode import run_episode
    from failgen_core.generation.scene_record import build_scene_record, write_scene_record
    from failgen_core.sim.world import World
    from failgen_core.tasks.library import get_task

    world = World()
    rollout = run_episode(world, get_task("put_in_box_and_close"), 0)
    last = int(rollout.steps["step"][-1])
    reps = 200
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(reps):
            write_scene_record(Path(tmp) / "scene.json", build_scene_record(world, rollout.scene, rollout.keyframes, last, {}))
    per_ms = (time.perf_counter() - t0) / reps * 1000
    rollout.release()
    world.close()
    seconds, kept = 0.0, 0
    for manifest in (root / "shards").glob("*/shard.json"):
        data = json.loads(manifest.read_text())
        seconds += data["seconds"]
        kept += data["kept"]
    per_episode_ms = seconds / kept * 1000 if kept else float("nan")
    return {"bench": "scene_record", "ms_per_episode": round(per_ms, 3),
            "generation_ms_per_kept_episode": round(per_episode_ms, 1),
            "share_of_generation": round(per_ms / per_episode_ms, 5) if kept else None}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=Path, default=None, help="an existing dataset folder (default: generate one)")
    parser.add_argument("--tasks", default="open_drawer,pick_and_lift,stack_two_blocks")
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--image-size", type=int, default=256)
    parser.add_argument("--max-episodes", type=int, default=20)
    args = parser.parse_args()
    import_rerun()
    with tempfile.TemporaryDirectory(prefix="failatlas-bench-rerun-") as tmp:
        root = args.root
        if root is None:
            from failgen_core.generation import GenerationOptions, run_generation

            root = Path(tmp) / "ds"
            run_generation(GenerationOptions(root=root, tasks=tuple(t for t in args.tasks.split(",") if t),
                                             seeds=args.seeds, image_size=args.image_size))
        ids = episode_ids(root)[: args.max_episodes]
        out = Path(tmp) / "rrd"
        save_episode(out / "warmup.rrd", read_with_nominal(root, ids[0])[0])  # first use loads the SDK
        base = measure(root, ids, RerunOptions(), out)
        print(json.dumps({"bench": "rerun", "variant": "default (collision meshes, jpeg 80)", **base,
                          "budget_mb": 5.0, "budget_s": 1.0}), flush=True)
        for name, options in (("no robot meshes", RerunOptions(robot_meshes="none")),
                              ("visual meshes", RerunOptions(robot_meshes="visual"))):
            row = measure(root, ids, options, out)
            print(json.dumps({"bench": "rerun", "variant": name, **row,
                              "size_ratio_to_default": round(row["mb_p50"] / base["mb_p50"], 3),
                              "time_ratio_to_default": round(row["total_s_p50"] / base["total_s_p50"], 3)}), flush=True)
        print(json.dumps(scene_record_cost(root)), flush=True)


if __name__ == "__main__":
    main()
