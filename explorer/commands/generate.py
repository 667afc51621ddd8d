"""``failatlas generate`` and ``failatlas sweep``: the FailGen pipeline from the command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from explorer.commands.errors import fail
from failgen_core.sim.camera import MAX_IMAGE_SIZE, MIN_IMAGE_SIZE


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``generate`` and ``sweep`` verbs."""
    p = sub.add_parser("generate", help="generate a failure dataset folder (docs/ARCHITECTURE.md, the dataset folder)")
    p.add_argument("--out", required=True, type=_out_arg,
                   help="dataset folder to write (resumable), or an fsspec URL such as s3://bucket/ds")
    p.add_argument("--tasks", default="all", help="comma-separated task names (or YAML paths), or 'all'")
    p.add_argument("--types", default="all", help="comma-separated failure types, or 'all'")
    p.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 per task (default 3)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--image-size", type=int, default=256,
                   help=f"square image size in pixels, {MIN_IMAGE_SIZE}..{MAX_IMAGE_SIZE} (default 256)")
    p.add_argument("--cameras", default="front,overhead,wrist", help="grid rows, top to bottom")
    p.add_argument("--templates", default=None, help="answer template YAML (default: the packaged set)")
    p.add_argument("--failures", default=None, help="folder of failure configs <task>.yaml (default: packaged)")
    p.add_argument("--renderer", default="auto", choices=("auto", "tiny", "egl"),
                   help="auto (EGL when an NVIDIA GPU renders, else tiny), tiny (CPU TinyRenderer) or egl")
    p.add_argument("--robot-visual", default="light", choices=("light", "detailed"),
                   help="Panda meshes in images: light (arm drawn with collision meshes, ~2x faster) or detailed")
    p.add_argument("--grid-files", action="store_true",
                   help="also write every sub-task grid as a PNG file (by default a grid is composed from the "
                        "episode's frames when it is read: the same bytes, about a third of the dataset's size)")
    p.add_argument("--shard-index", type=int, default=0, help="this array job's index (0-based)")
    p.add_argument("--num-shards", type=int, default=1, help="number of array jobs sharing the plan")
    p.add_argument("--backend", default="local", choices=("local", "ray"),
                   help="local (process pool, default) or ray (one Ray task per shard; pip install 'failatlas[ray]')")
    p.add_argument("--address", default=None,
                   help="Ray cluster address for --backend ray (default: start a local Ray with --workers CPUs)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--rerun", type=Path, default=None, metavar="DIR",
                   help="also write a Rerun recording per kept episode to DIR/<task>/<episode_id>.rrd")
    p.set_defaults(func=cmd_generate)

    s = sub.add_parser("sweep", help="try every failure type at every keyframe and report break rates")
    s.add_argument("--task", required=True, help="task name or YAML path")
    s.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 (default 3)")
    s.add_argument("--out", required=True, type=Path, help="dataset folder; writes sweeps/<task>.json")
    s.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    s.add_argument("--min-break-rate", type=float, default=0.34,
                   help="--write-config keeps (type, keyframe) that broke at least this often (default 0.34)")
    s.add_argument("--write-config", nargs="?", const="", default=None, metavar="PATH",
                   help="also write a failure config of what breaks (default ROOT/sweeps/<task>.failures.yaml)")
    s.add_argument("--from-config", action="store_true",
                   help="try only the variants of the task's packaged failure config (e.g. proposed by tasks compose)")
    s.set_defaults(func=cmd_sweep)


def _out_arg(value: str) -> Path | str:
    return value if "://" in value else Path(value)  # a URL stays text (Path would fold its slashes)


def _split(value: str) -> list[str]:
    return [v.strip() for v in value.split(",") if v.strip()]


def cmd_generate(args: argparse.Namespace) -> int:
    """Generate (or resume) a dataset folder."""
    from tqdm import tqdm

    from failgen_core.failures.types import FAILURE_TYPES
    from failgen_core.generation import GenerationOptions, check_options, run_generation
    from failgen_core.sim.camera import CAMERAS
    from failgen_core.tasks.library import select_tasks

    tasks = select_tasks(args.tasks)  # a missing or bad task file: one FailAtlasError naming it
    types = list(FAILURE_TYPES) if args.types.strip() == "all" else _split(args.types)
    unknown = [t for t in types if t not in FAILURE_TYPES]
    if unknown:
        return fail(f"--types: unknown failure type(s) {', '.join(unknown)}; known: {', '.join(FAILURE_TYPES)}")
    cameras = _split(args.cameras)
    bad = [c for c in cameras if c not in CAMERAS]
    if bad or not cameras or len(set(cameras)) != len(cameras):
        return fail(f"--cameras: expected distinct names from {', '.join(CAMERAS)}, got {args.cameras!r}")
    if args.seeds < 1 or args.workers < 1 or not MIN_IMAGE_SIZE <= args.image_size <= MAX_IMAGE_SIZE:
        return fail(f"--seeds and --workers must be >= 1 and --image-size within {MIN_IMAGE_SIZE}..{MAX_IMAGE_SIZE}")
    if args.failures is not None and not Path(args.failures).is_dir():
        what = "does not exist" if not Path(args.failures).exists() else "is not a folder"
        return fail(f"--failures {args.failures} {what} (omit --failures to use the packaged configs)")
    if args.num_shards < 1 or not 0 <= args.shard_index < args.num_shards:
        return fail(f"--shard-index must be within 0..{args.num_shards - 1}")
    from failgen_core.sim.camera import resolve_renderer

    renderer = resolve_renderer(args.renderer)
    names = ([str(Path(a).resolve()) if a.endswith((".yaml", ".yml")) else a for a in _split(args.tasks)]
             if args.tasks.strip() != "all" else [t.name for t in tasks])
    url = args.out if isinstance(args.out, str) else None
    if url is not None and args.rerun is not None:
        return fail("--rerun needs a local --out folder")
    options = GenerationOptions(
        root=Path(".").resolve() if url else args.out.resolve(),  # a URL: root unused (remote.py)
        tasks=tuple(names), seeds=args.seeds, types=tuple(types), cameras=tuple(cameras),
        image_size=args.image_size, templates=args.templates, failures_dir=args.failures, renderer=renderer,
        robot_visual=args.robot_visual, store_grids=args.grid_files,
        workers=args.workers, shard_index=args.shard_index, num_shards=args.num_shards,
    )
    if args.address is not None and args.backend != "ray":
        return fail("--address needs --backend ray")
    from failgen_core.executors import ExecutorError, make_executor

    try:
        executor = make_executor(args.backend, workers=args.workers, address=args.address)
    except ExecutorError as exc:  # e.g. Ray not installed
        return fail(str(exc))
    bar = tqdm(desc="generate", unit="shard", file=sys.stderr, disable=True if args.json else None)

    recorder = None
    if args.rerun is not None:
        from explorer.rerun import ShardRecorder

        recorder = ShardRecorder(options.root, args.rerun.resolve())

    def progress(result, run) -> None:  # noqa: ANN001
        if recorder is not None and result is not None and not result.skipped:
            recorder.record_shard(result.shard_id)  # never raises: problems are printed
        if bar.total is None:
            bar.total = run.shards_planned - run.shards_skipped
        bar.update(1)
        rate = run.kept / run.seconds if run.seconds else 0.0
        bar.set_postfix(kept=run.kept, discarded=run.discarded, errors=run.errored, eps=f"{rate:.2f}/s")

    if url is None and args.out.exists() and not args.out.is_dir():
        return fail(f"--out {args.out} exists and is not a folder")
    for note in check_options(options):  # refused inputs raise here, before ROOT is touched
        print(f"failatlas: note: {note}", file=sys.stderr)
    try:
        if url is not None:
            from failgen_core.remote import run_generation_to_url

            run = run_generation_to_url(options, url, executor=executor, progress=progress)
        else:
            run = run_generation(options, progress=progress, executor=executor)
    except OSError as exc:  # e.g. permission denied or a full disk while preparing ROOT
        return fail(f"cannot write the dataset folder: {exc}")
    finally:
        bar.close()
    if args.json:
        print(json.dumps({"kept": run.kept, "discarded": run.discarded, "errors": run.errored,
                          "shards_done": run.shards_done, "shards_skipped": run.shards_skipped,
                          "shards_failed": run.shards_failed, "kept_by_type": dict(run.kept_by_type),
                          "seconds": round(run.seconds, 2), "failed_shards": run.failed_shards}, indent=2))
    for line in run.failed_shards:
        print(f"failed shard {line}", file=sys.stderr)
    if recorder is not None:
        print(f"rerun: {recorder.written} recordings in {args.rerun} ({recorder.failed} failed)", file=sys.stderr)
    print(run.line(), file=sys.stderr if args.json else sys.stdout)
    return 1 if run.shards_failed else 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """Try every failure type at every keyframe and write break rates."""
    from failgen_core.sweep import run_sweep

    if args.seeds < 1 or args.workers < 1:
        return fail("--seeds and --workers must be >= 1")
    if args.out.exists() and not args.out.is_dir():
        return fail(f"--out {args.out} exists and is not a folder")
    result = run_sweep(args.task, seeds=args.seeds, root=args.out.resolve(), workers=args.workers,
                       write_config=args.write_config, min_break_rate=args.min_break_rate,
                       from_config=args.from_config)
    print(result.line())
    return 0
