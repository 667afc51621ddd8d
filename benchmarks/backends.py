"""Throughput of the generation backends (local process pool vs Ray) with 1 and 2 workers.

Usage: ``python benchmarks/backends.py [--seeds 4] [--tasks pick_and_lift] [--types all]``. Every run
writes a fresh dataset folder of the same plan; Ray's start-up (``ray.init`` of a local Ray) is timed
apart from the run. Prints one JSON line per run and the machine load (``uptime``) before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

from failgen_core.executors import LocalExecutor, RayExecutor
from failgen_core.failures.types import FAILURE_TYPES
from failgen_core.generation import GenerationOptions, run_generation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", default="pick_and_lift")
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--types", default="grasp,slip,translation_x,rotation_z")
    ap.add_argument("--image-size", type=int, default=128)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--backends", default="local,ray")
    args = ap.parse_args()
    types = FAILURE_TYPES if args.types == "all" else tuple(args.types.split(","))
    print(json.dumps({"uptime_before": subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip(),
                      "cpus": os.cpu_count()}))
    with tempfile.TemporaryDirectory() as tmp:
        for backend in args.backends.split(","):
            for workers in (int(w) for w in args.workers.split(",")):
                root = Path(tmp) / f"{backend}-{workers}"
                options = GenerationOptions(root=root, tasks=tuple(args.tasks.split(",")), seeds=args.seeds,
                                            types=types, image_size=args.image_size, renderer="tiny",
                                            workers=workers)
                startup = 0.0
                if backend == "ray":
                    import ray

                    t0 = time.perf_counter()
                    ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, logging_level="ERROR",
                             _node_ip_address="127.0.0.1")
                    startup = time.perf_counter() - t0
                    executor = RayExecutor(workers=workers)
                else:
                    executor = LocalExecutor(workers=workers)
                load = os.getloadavg()[0]
                run = run_generation(options, executor=executor)
                if backend == "ray":
                    ray.shutdown()
                print(json.dumps({"backend": backend, "workers": workers, "shards": run.shards_done,
                                  "kept": run.kept, "seconds": round(run.seconds, 1),
                                  "ray_startup_s": round(startup, 1),
                                  "kept_per_s": round(run.kept / run.seconds, 3),
                                  "core_s_per_episode": round(run.seconds * workers / max(run.kept, 1), 2),
                                  "load_1min_at_start": round(load, 1), "failed": run.shards_failed}), flush=True)
    print(json.dumps({"uptime_after": subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()}))


if __name__ == "__main__":
    main()
