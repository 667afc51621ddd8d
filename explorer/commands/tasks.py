"""``failatlas tasks list|check``: the task library and its nominal demos."""

from __future__ import annotations

import argparse
import json
import sys

from explorer.commands.errors import fail


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``tasks`` verb."""
    parser = sub.add_parser("tasks", help="list the task library or check its nominal demos")
    tsub = parser.add_subparsers(dest="tasks_verb", metavar="<list|check|compose>")
    tsub.required = True
    p_list = tsub.add_parser("list", help="list the tasks")
    p_list.add_argument("--json", action="store_true", help="print a JSON list")
    p_list.set_defaults(func=cmd_list)
    p_check = tsub.add_parser("check", help="run every task's nominal demo over seeds 0..N-1")
    p_check.add_argument("--seeds", type=int, default=5, help="number of seeds (default 5)")
    p_check.add_argument("--tasks", default="all", help="comma-separated task names or 'all'")
    p_check.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p_check.add_argument("--json", action="store_true", help="print JSON {task: {success_rate, seconds_per_episode}}")
    p_check.set_defaults(func=cmd_check)
    p_comp = tsub.add_parser("compose", help="compose task files from primitive recipes (a compose spec)")
    p_comp.add_argument("spec", help="compose spec YAML (a 'tasks' list of bodies and recipe steps)")
    p_comp.add_argument("--out", required=True, help="folder for the task files (<name>.yaml)")
    p_comp.add_argument("--failures-out", default=None,
                        help="also write the recipes' proposed failure configs into this folder")
    p_comp.set_defaults(func=cmd_compose)


def _tasks(spec: str):  # noqa: ANN202
    from failgen_core.tasks.library import select_tasks

    return select_tasks(spec)


def cmd_list(args: argparse.Namespace) -> int:
    """Print the task library."""
    from failgen_core.tasks.schema import TaskFileError

    try:
        tasks = _tasks("all")
    except TaskFileError as exc:
        return fail(str(exc))
    rows = [
        {
            "name": t.name,
            "family": t.family,
            "heldout": t.heldout,
            "description": t.description,
            "num_keyframes": len(t.keyframes),
            "objects": [o.name for o in t.objects] + [f.name for f in t.fixtures],
            "distractors": [o.name for o in t.objects if o.distractor],
            "order_matters": t.order_matters,
            "subtasks": [list(k.subtask) for k in t.keyframes],
        }
        for t in tasks
    ]
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        for r in rows:
            print(f"{r['name']:<30} {r['num_keyframes']:>2} keyframes  {r['description']}")
        print(f"{len(rows)} tasks")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    """Run nominal demos and report success rate and seconds per episode per task."""
    from tqdm import tqdm

    from failgen_core.tasks.check import check_tasks
    from failgen_core.tasks.schema import TaskFileError

    if args.seeds < 1:
        return fail("--seeds must be at least 1")
    if args.workers < 1:
        return fail("--workers must be at least 1")
    try:
        names = [t.name for t in _tasks(args.tasks)]
    except TaskFileError as exc:
        return fail(str(exc))
    bar = tqdm(total=len(names) * args.seeds, desc="nominal demos", unit="ep", file=sys.stderr,
               disable=None if not args.json else True)
    try:
        report = check_tasks(names, seeds=args.seeds, workers=args.workers, progress=lambda _r: bar.update(1))
    finally:
        bar.close()
    if args.json:
        print(json.dumps({n: {"success_rate": r["success_rate"], "seconds_per_episode": round(r["seconds_per_episode"], 4),
                              "episodes": r["episodes"], "errors": r["errors"]} for n, r in report.items()}, indent=2))
    else:
        for name, r in report.items():
            print(f"{name:<30} success {r['success_rate']:6.1%}  {r['seconds_per_episode']:.3f} s/episode")
    mean = sum(r["success_rate"] for r in report.values()) / max(1, len(report))
    print(f"checked {len(names)} tasks x {args.seeds} seeds: mean success {mean:.1%}", file=sys.stderr)
    return 0


def cmd_compose(args: argparse.Namespace) -> int:
    """Compose the spec's tasks and write them as ordinary task files."""
    from pathlib import Path

    from failgen_core.tasks.compose import load_spec, write_tasks
    from failgen_core.tasks.schema import TaskFileError

    try:
        tasks = load_spec(args.spec)
    except TaskFileError as exc:
        return fail(str(exc))
    paths = write_tasks(tasks, Path(args.out), failures_out=Path(args.failures_out) if args.failures_out else None)
    for task, path in zip(tasks, paths, strict=True):
        print(f"{path}  {len(task.data['keyframes'])} keyframes  family {task.data['family']}")
    print(f"composed {len(paths)} tasks into {args.out}", file=sys.stderr)
    return 0
