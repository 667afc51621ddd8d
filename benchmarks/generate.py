"""Generation throughput: kept episodes per second with 1 and 2 workers (3 cameras, 256x256).

Prints one JSON line per run and a final ratio line. The same plan runs twice into fresh
temporary folders (workers=1, then workers=2), so the ratio compares like with like on a noisy
machine. Budget (docs/PERFORMANCE.md): >= 1 kept episode/s per core, 2 workers >= 1.7x one.

    python benchmarks/generate.py --tasks pick_and_lift,push_button,open_drawer,stack_two_blocks --seeds 2

``--by-keyframes`` instead measures generation time per kept episode against the number of keyframes
across the library (one task per keyframe count, one worker), and fits seconds = a + b * keyframes,
per kept episode and per attempted episode (kept or discarded: the discard rate depends on the task's
failure config, not its length). Growth is at most linear when the per-keyframe cost of the longest
task is no more than that of the shortest.

    python benchmarks/generate.py --by-keyframes --seeds 1 --image-size 128

``--baseline-rev REV`` compares this tree's generator with the one at git revision REV (e.g. 2d93a9f, the
last landing before the outcome-grounded labels): REV is checked out into a temporary git worktree and
the same plan (tasks, seeds, types, cameras, size, ``--workers`` each) runs there and here in fresh
subprocesses, each with its tree first on PYTHONPATH, alternating baseline / current for ``--rounds``
rounds. It prints one line per run and a ratio line per worker count: kept episodes per second (and per
worker), seconds per attempted episode (kept or discarded), dataset bytes per QA pair, current over
baseline, and whether every run wrote the same qa.parquet files. The kept counts differ when the
generators discard differently, so seconds per attempted episode is the like-for-like cost of a rollout.

    python benchmarks/generate.py --baseline-rev 2d93a9f --seeds 1 --image-size 128 --rounds 2
    python benchmarks/generate.py --baseline-rev 42fd9e0 --seeds 1 --workers 1,2 --rounds 1
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _worktree import revision_tree

from failgen_core.failures.types import FAILURE_TYPES
from failgen_core.generation import GenerationOptions, run_generation

DEFAULT_TASKS = "pick_and_lift,push_button,open_drawer,stack_two_blocks,place_in_tray,close_lid"


def run(tasks: list[str], seeds: int, workers: int, size: int, cameras: tuple[str, ...]) -> dict:
    with tempfile.TemporaryDirectory(prefix="failatlas-bench-") as tmp:
        options = GenerationOptions(root=Path(tmp) / "ds", tasks=tuple(tasks), seeds=seeds, types=FAILURE_TYPES,
                                    cameras=cameras, image_size=size, workers=workers)
        t0 = time.perf_counter()
        summary = run_generation(options)
        wall = time.perf_counter() - t0
        shards = list((Path(tmp) / "ds" / "shards").glob("*/shard.json"))
        sim = sum(json.loads(p.read_text())["sim_seconds"] for p in shards)
        render = sum(json.loads(p.read_text())["render_seconds"] for p in shards)
    return {
        "bench": "generate", "workers": workers, "tasks": len(tasks), "seeds": seeds, "image_size": size,
        "cameras": len(cameras), "kept": summary.kept, "discarded": summary.discarded, "errors": summary.errored,
        "wall_s": round(wall, 2), "kept_per_s": round(summary.kept / wall, 3),
        "kept_per_s_per_worker": round(summary.kept / wall / workers, 3),
        "sim_s": round(sim, 2), "render_s": round(render, 2),
    }


# Runs one plan with whatever failgen_core is first on sys.path and prints one JSON line: the same code
# for the baseline and the current tree, so both pay the same start-up and measure the same way.
_RUNNER = r"""
import hashlib, json, os, sys, tempfile, time
import pyarrow.parquet as pq
from pathlib import Path
import failgen_core
from failgen_core.failures.types import FAILURE_TYPES
# Decide by the tree, not by trying: the editable install's finder would find a missing submodule
# in the working tree instead and mix the two revisions.
if (Path(failgen_core.__file__).parent / "generation").is_dir():
    from failgen_core.generation import GenerationOptions, run_generation
else:  # a revision from before the generation package
    from failgen_core.generate import GenerationOptions, run_generation
a = json.loads(sys.argv[1])
with tempfile.TemporaryDirectory(prefix="failatlas-bench-") as tmp:
    options = GenerationOptions(root=Path(tmp) / "ds", tasks=tuple(a["tasks"]), seeds=a["seeds"],
                                types=FAILURE_TYPES, cameras=tuple(a["cameras"]), image_size=a["size"],
                                workers=a.get("workers", 1))
    t0, c0 = time.perf_counter(), os.times()
    summary = run_generation(options)
    wall = time.perf_counter() - t0
    # CPU seconds of this process and every waited-for descendant (workers, forked failures): less
    # sensitive than wall time to what else the machine runs.
    cpu = sum(os.times()[:4]) - sum(c0[:4])
    ds = Path(tmp) / "ds"
    shards = [json.loads(p.read_text()) for p in (ds / "shards").glob("*/shard.json")]
    # The QA rows' content (every shard's qa.parquet, in shard order) and the dataset's bytes on disk.
    digest = hashlib.sha256()
    qa = 0
    for p in sorted((ds / "shards").glob("*/qa.parquet")):
        digest.update(p.parent.name.encode() + b"\0" + p.read_bytes())
        qa += pq.read_metadata(p).num_rows
    size = sum(p.stat().st_size for p in ds.rglob("*") if p.is_file())
print(json.dumps({"package": str(Path(failgen_core.__file__).parent), "kept": summary.kept,
                  "discarded": summary.discarded, "errors": summary.errored, "wall_s": wall,
                  "sim_s": sum(s["sim_seconds"] for s in shards), "render_s": sum(s["render_seconds"] for s in shards),
                  "qa": qa, "bytes": size, "qa_digest": digest.hexdigest(), "cpu_s": cpu}))
"""


def _run_in(tree: Path, tasks: list[str], seeds: int, size: int, cameras: tuple[str, ...], workers: int = 1) -> dict:
    """One generate run in a fresh interpreter with ``tree`` first on PYTHONPATH."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
    args = json.dumps({"tasks": tasks, "seeds": seeds, "size": size, "cameras": list(cameras), "workers": workers})
    done = subprocess.run([sys.executable, "-c", _RUNNER, args], env=env, cwd=tree, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"generate run in {tree} failed:\n{done.stderr[-3000:]}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if Path(out["package"]).resolve() != (tree / "failgen_core").resolve():
        raise SystemExit(f"the run in {tree} imported failgen_core from {out['package']}")
    attempted = out["kept"] + out["discarded"] + out["errors"]
    return {**out, "attempted": attempted, "kept_per_s": out["kept"] / out["wall_s"],
            "s_per_attempted": out["wall_s"] / max(1, attempted), "sim_s_per_attempted": out["sim_s"] / max(1, attempted),
            "render_s_per_kept": out["render_s"] / max(1, out["kept"])}


def compare_with(rev: str, tasks: list[str], seeds: int, size: int, cameras: tuple[str, ...], rounds: int,
                 workers: tuple[int, ...] = (1,)) -> None:
    """Baseline (git revision ``rev``) against this tree, interleaved, for each worker count."""
    here = Path(__file__).resolve().parents[1]
    with revision_tree(rev) as tree:
        for n in workers:
            totals: dict[str, dict[str, float]] = {"baseline": {}, "current": {}}
            digests: dict[str, set[str]] = {"baseline": set(), "current": set()}
            for r in range(rounds):
                for name, root in (("baseline", tree), ("current", here)):
                    row = _run_in(root, tasks, seeds, size, cameras, n)
                    for key in ("kept", "discarded", "errors", "attempted", "wall_s", "sim_s", "render_s", "qa", "bytes",
                                "cpu_s"):
                        totals[name][key] = totals[name].get(key, 0.0) + row.get(key, 0)
                    digests[name].add(row.get("qa_digest", ""))
                    print(json.dumps({"bench": "generate_vs_baseline", "tree": name,
                                      "rev": rev if name == "baseline" else "HEAD", "round": r, "workers": n,
                                      "tasks": len(tasks), "seeds": seeds, "image_size": size, "cameras": len(cameras),
                                      **{k: (round(v, 4) if isinstance(v, float) else v)
                                         for k, v in row.items() if k != "package"}}), flush=True)
            b, c = totals["baseline"], totals["current"]
            print(json.dumps({
                "bench": "generate_vs_baseline_ratio", "rev": rev, "rounds": rounds, "workers": n,
                "kept": {"baseline": int(b["kept"]), "current": int(c["kept"])},
                "attempted": {"baseline": int(b["attempted"]), "current": int(c["attempted"])},
                # > 1: the current tree is faster per kept episode (per worker: the same workers both sides).
                "kept_per_s_current_over_baseline": round((c["kept"] / c["wall_s"]) / (b["kept"] / b["wall_s"]), 3),
                # CPU seconds per kept episode, baseline over current: > 1 is less work per kept episode.
                "cpu_s_per_kept_baseline_over_current": round((b["cpu_s"] / b["kept"]) / (c["cpu_s"] / c["kept"]), 3)
                if b.get("cpu_s") and c.get("cpu_s") else None,
                "kept_per_s_per_worker": {"baseline": round(b["kept"] / b["wall_s"] / n, 3),
                                          "current": round(c["kept"] / c["wall_s"] / n, 3)},
                # > 1: the current tree costs more per attempted (kept or discarded) episode.
                "s_per_attempted_current_over_baseline": round((c["wall_s"] / c["attempted"]) / (b["wall_s"] / b["attempted"]), 3),
                "sim_s_per_attempted_current_over_baseline": round((c["sim_s"] / c["attempted"]) / (b["sim_s"] / b["attempted"]), 3),
                "render_s_per_kept_current_over_baseline": round((c["render_s"] / c["kept"]) / (b["render_s"] / b["kept"]), 3),
                "bytes_per_qa": {"baseline": round(b["bytes"] / max(1, b["qa"])), "current": round(c["bytes"] / max(1, c["qa"]))},
                "bytes_per_qa_current_over_baseline": round((c["bytes"] / max(1, c["qa"])) / (b["bytes"] / max(1, b["qa"])), 3)
                if b.get("bytes") else None,
                # Every run of both trees wrote the same qa.parquet files (one digest over all shards).
                "qa_parquet_identical": len(digests["baseline"] | digests["current"]) == 1,
            }), flush=True)


def by_keyframes(seeds: int, size: int, cameras: tuple[str, ...], types: tuple[str, ...]) -> None:
    """One task per keyframe count of the library: seconds per kept episode vs keyframes."""
    import numpy as np

    from failgen_core.tasks.library import all_tasks

    chosen: dict[int, str] = {}
    for task in all_tasks():
        chosen.setdefault(len(task.keyframes), task.name)
    rows = []
    for k in sorted(chosen):
        with tempfile.TemporaryDirectory(prefix="failatlas-bench-") as tmp:
            options = GenerationOptions(root=Path(tmp) / "ds", tasks=(chosen[k],), seeds=seeds, types=types,
                                        cameras=cameras, image_size=size, workers=1)
            t0 = time.perf_counter()
            summary = run_generation(options)
            wall = time.perf_counter() - t0
        row = {"bench": "generate_by_keyframes", "task": chosen[k], "keyframes": k, "kept": summary.kept,
               "discarded": summary.discarded, "wall_s": round(wall, 2),
               "s_per_kept": round(wall / max(1, summary.kept), 3),
               "s_per_episode": round(wall / max(1, summary.kept + summary.discarded), 3),  # kept or discarded
               "s_per_kept_per_keyframe": round(wall / max(1, summary.kept) / k, 4)}
        rows.append(row)
        print(json.dumps(row), flush=True)
    ks = np.array([r["keyframes"] for r in rows], dtype=float)
    fit: dict[str, object] = {"bench": "generate_by_keyframes_fit"}
    for metric in ("s_per_kept", "s_per_episode"):
        ts = np.array([r[metric] for r in rows], dtype=float)
        slope, intercept = np.polyfit(ks, ts, 1)
        per_kf = ts / ks
        fit[f"{metric} = a + b*keyframes"] = {"a": round(float(intercept), 4), "b": round(float(slope), 4)}
        # > 1 would mean the longest tasks cost more per keyframe than the shortest (super-linear).
        fit[f"{metric}: per-keyframe cost, longest / shortest task"] = round(
            float(per_kf[ks == ks.max()].mean() / per_kf[ks == ks.min()].mean()), 3)
    print(json.dumps(fit))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=DEFAULT_TASKS)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--image-size", type=int, default=256)
    parser.add_argument("--cameras", default="front,overhead,wrist")
    parser.add_argument("--by-keyframes", action="store_true", help="time per kept episode vs keyframes")
    parser.add_argument("--types", default="translation_z,wrong_sequence", help="--by-keyframes: failure types")
    parser.add_argument("--baseline-rev", default=None, help="compare with the generator at this git revision")
    parser.add_argument("--rounds", type=int, default=2, help="--baseline-rev: baseline/current pairs to run")
    parser.add_argument("--workers", default="1", help="--baseline-rev: worker counts to compare, e.g. 1,2")
    args = parser.parse_args()
    if args.baseline_rev:
        compare_with(args.baseline_rev, [t for t in args.tasks.split(",") if t], args.seeds, args.image_size,
                     tuple(args.cameras.split(",")), args.rounds, tuple(int(w) for w in args.workers.split(",")))
        return
    if args.by_keyframes:
        by_keyframes(args.seeds, args.image_size, tuple(args.cameras.split(",")), tuple(args.types.split(",")))
        return
    tasks = [t for t in args.tasks.split(",") if t]
    cameras = tuple(args.cameras.split(","))
    one = run(tasks, args.seeds, 1, args.image_size, cameras)
    print(json.dumps(one), flush=True)
    two = run(tasks, args.seeds, 2, args.image_size, cameras)
    print(json.dumps(two), flush=True)
    print(json.dumps({"bench": "generate_scaling", "speedup_2_vs_1": round(two["kept_per_s"] / one["kept_per_s"], 3),
                      "budget_speedup": 1.7, "budget_kept_per_s_per_core": 1.0}))


if __name__ == "__main__":
    main()
