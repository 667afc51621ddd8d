"""CLI verbs for curation and export: ``check``, ``split``, ``export``, ``corrections``, ``review``.

Each verb is a thin function over :mod:`annotations`; every verb takes the dataset ``ROOT`` and
``--store PATH`` (default ``ROOT/store.duckdb``). User errors print ``failatlas: error: ...`` and
exit with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from annotations import checks, corrections, exports, jsonl, splits
from annotations.text import FAILURE_TYPES
from explorer.commands.errors import UserError, default_author, open_verb_store

_PRINT_LIMIT = 50  # findings printed without --json




def _run(body: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """The verb itself; errors are printed by the one wrapper in :func:`explorer.cli.main`."""
    return body


def _csv(text: str | None) -> list[str]:
    return [t.strip() for t in (text or "").split(",") if t.strip()]


# ------------------------------------------------------------------------------------------- check

def _check(args: argparse.Namespace) -> int:
    """Flag QA pairs whose label contradicts the generator's metadata; store the findings."""
    rules = _csv(args.rules) or None
    if rules:
        unknown = [r for r in rules if r not in checks.RULES]
        if unknown:
            raise UserError(f"unknown rule(s) {', '.join(unknown)}; known: {', '.join(checks.RULES)}")
    with open_verb_store(args) as store:
        report = checks.run_checks(store, rules=rules, images=args.images)
    counts = report.counts()
    if args.json:
        print(json.dumps(report.to_json(), sort_keys=True))
    else:
        for f in report.findings[:_PRINT_LIMIT]:
            print(f"{f.rule}\t{f.qa_id}\t{f.message}")
        if len(report.findings) > _PRINT_LIMIT:
            print(f"... and {len(report.findings) - _PRINT_LIMIT:,} more (use --json for all)")
        by_rule = ", ".join(f"{r} {n:,}" for r, n in counts.items() if n) or "none"
        print(f"check run {report.check_run}: {report.checked:,} QA pairs checked, "
              f"{len(report.findings):,} findings ({by_rule})", file=sys.stderr)
        for rule, why in report.not_computable.items():
            print(f"not computable: {rule}: {why}", file=sys.stderr)
    return 1 if args.strict and report.findings else 0


# ------------------------------------------------------------------------------------------- split

def _split(args: argparse.Namespace) -> int:
    """Assign episode groups to train/val/test and store a new version of the named split."""
    with open_verb_store(args) as store:
        heldout = _csv(args.heldout_tasks)
        default = heldout == ["default"]
        if default:  # the task library's default held-out set (tasks marked heldout)
            from failgen_core.tasks.library import default_heldout_tasks

            heldout = default_heldout_tasks()
        info = splits.create_split(store, args.name, heldout_tasks=heldout, val_percent=args.val_percent,
                                   seed=args.seed, ignore_unknown=default)
    if args.json:
        print(json.dumps(info.to_json(), sort_keys=True))
        return 0
    totals = info.totals()
    per_task: dict[tuple[str, str], int] = {}
    per_type: dict[tuple[str, str], int] = {}
    for c in info.counts:
        per_task[c.part, c.task] = per_task.get((c.part, c.task), 0) + c.qa_pairs
        per_type[c.part, c.failure_type] = per_type.get((c.part, c.failure_type), 0) + c.qa_pairs
    print(f"split {info.name} version {info.version}")
    for part in splits.PARTS:
        t = totals[part]
        print(f"  {part:5s} {t['episodes']:>8,} episodes {t['qa_pairs']:>9,} QA pairs")
    print("  QA pairs per task:")
    for (part, task), n in sorted(per_task.items()):
        print(f"    {part:5s} {task:24s} {n:>9,}")
    print("  QA pairs per failure type:")
    for (part, ftype), n in sorted(per_type.items()):
        print(f"    {part:5s} {ftype:24s} {n:>9,}")
    return 0


# ------------------------------------------------------------------------------------------ export

def _export(args: argparse.Namespace) -> int:
    """Export a split (or one part) of the curated labels as llava, vqa, parquet or hf."""
    options = exports.ExportOptions(format=args.format, split=args.split, images=args.images,
                                    with_image_bytes=args.with_image_bytes, require=args.require,
                                    exclude_suspects=args.exclude_suspects)
    with open_verb_store(args) as store:
        result = exports.export(store, options, Path(args.out), force=args.force,
                                progress=lambda msg: print(msg, file=sys.stderr))
    m = result.manifest
    parts = ", ".join(f"{p} {n:,}" for p, n in m["counts"]["per_split"].items())
    rejected = sum(m["left_out"]["rejected"].values())
    unsettled = sum(m["left_out"]["unadjudicated"].values())
    also = f", {unsettled:,} disagreements not adjudicated" if args.require else ""
    if args.exclude_suspects:
        also += f", {sum(m['left_out']['suspects'].values()):,} suspect labels"
    print(f"exported {result.rows:,} QA pairs ({parts}) as {args.format} to {result.out_dir}; left out "
          f"{rejected:,} rejected, {m['left_out']['missing_image']:,} with a missing or unreadable image{also}",
          file=sys.stderr)
    return 0


# ------------------------------------------------------------------------------------- corrections

def _corrections_import(args: argparse.Namespace) -> int:
    """Apply a corrections JSONL file (bad lines are reported with their numbers, the rest applied)."""
    path = Path(args.file)
    if not path.is_file():
        raise UserError(f"no such file {path}")
    with open_verb_store(args) as store:
        report = jsonl.import_corrections(store, path, author=args.author, strict=args.strict)
    for err in report.errors[:_PRINT_LIMIT]:
        print(f"{path}:{err.line}: {err.message}", file=sys.stderr)
    if len(report.errors) > _PRINT_LIMIT:
        print(f"... and {len(report.errors) - _PRINT_LIMIT:,} more rejected lines", file=sys.stderr)
    print(f"{path}: {report.summary()}", file=sys.stderr)
    return 1 if report.errors else 0


def _corrections_export(args: argparse.Namespace) -> int:
    """Write the annotation events as JSONL, one event per line."""
    with open_verb_store(args) as store:
        n = jsonl.export_corrections(store, Path(args.file), latest_only=args.latest_only)
    print(f"wrote {n:,} events to {args.file}", file=sys.stderr)
    return 0


# ------------------------------------------------------------------------------------------ review

def _state_json(state: corrections.LabelState) -> dict[str, Any]:
    out = dict(state.__dict__)
    out["updated_at"] = state.updated_at.isoformat() if state.updated_at else None
    return out


def _review_show(args: argparse.Namespace) -> int:
    """Print a QA pair's current label and its history as JSON."""
    with open_verb_store(args) as store:
        state = corrections.get_label(store, args.qa_id)
        events = corrections.history(store, args.qa_id)
    hist = [{**e.__dict__, "created_at": e.created_at.isoformat()} for e in events]
    print(json.dumps({"current": _state_json(state), "history": hist}, indent=2, ensure_ascii=False))
    return 0


def _review_one(args: argparse.Namespace) -> int:
    """Edit, accept, reject or undo one QA pair (based on --base-revision)."""
    with open_verb_store(args) as store:
        common = {"author": args.author, "base_revision": args.base_revision, "note": args.note}
        if args.review_action == "edit":
            state = corrections.edit(store, args.qa_id, label=args.label, failure_type=args.failure_type,
                                     explanation=args.explanation, **common)
        else:
            action = {"accept": corrections.accept, "reject": corrections.reject, "undo": corrections.undo}
            state = action[args.review_action](store, args.qa_id, **common)
    print(json.dumps(_state_json(state), ensure_ascii=False))
    return 0


def _review_bulk(args: argparse.Namespace) -> int:
    """Accept or reject every QA pair matching a filter."""
    from annotations.queries import matching_ids
    from store.queries import QAFilter

    split_name = split_part = None
    if args.split:
        ref = splits.parse_split_ref(args.split)
        split_name, split_part = ref.name, ref.part
    fields = {
        "task": _csv(args.task) or None, "failure_type": _csv(args.failure_type) or None,
        "label": args.label, "review_status": _csv(args.status) or None, "split": split_name,
        "split_part": split_part, "finding_rule": args.finding_rule, "text": args.text,
    }
    if not args.all and all(v is None for v in fields.values()):
        raise UserError("give at least one filter (--task, --failure-type, --label, --status, --split, "
                        "--finding-rule, --text) or --all")
    try:
        flt = QAFilter(**{k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()})
    except ValueError as exc:
        raise UserError(str(exc)) from None
    with open_verb_store(args) as store:
        ids = matching_ids(store, flt)
        events = corrections.bulk_review(store, ids, action=args.bulk_action, author=args.author, note=args.note)
    print(f"{args.bulk_action}: {len(ids):,} QA pairs matched, {len(events):,} changed", file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------------------- register

def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("root", metavar="ROOT", help="dataset root folder")
    p.add_argument("--store", metavar="PATH", help="store file (default ROOT/store.duckdb)")


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``check``, ``split``, ``export``, ``corrections`` and ``review`` verbs."""
    p = subparsers.add_parser("check", help="flag labels that contradict the generator's metadata",
                              description=_check.__doc__)
    _common(p)
    p.add_argument("--json", action="store_true", help="print the run as one JSON object")
    p.add_argument("--rules", metavar="R1,R2", help=f"rules to run (default all: {', '.join(checks.RULES)})")
    p.add_argument("--images", choices=checks.IMAGE_MODES, default="quick",
                   help="grid image check: quick (PNG header and end marker), full (decode), skip")
    p.add_argument("--strict", action="store_true", help="exit with status 1 when there are findings")
    p.set_defaults(func=_run(_check))

    p = subparsers.add_parser("split", help="make a named, versioned train/val/test split",
                              description=_split.__doc__ + " Groups are (task, seed): a nominal episode and "
                              "its perturbations share a part; held-out tasks go to test; the rest goes to "
                              "val when md5(task:seed) % 100 < P. --seed S salts the key (md5(S:task:seed)).")
    _common(p)
    p.add_argument("--name", required=True, help="split name (a new version is added if it exists)")
    p.add_argument("--heldout-tasks", metavar="A,B", help="tasks whose episodes all go to test; 'default': the library's held-out set")
    p.add_argument("--val-percent", type=int, default=10, metavar="P", help="percent of groups in val (default 10)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="salt of the group hash")
    p.add_argument("--json", action="store_true", help="print the split and its counts as JSON")
    p.set_defaults(func=_run(_split))

    p = subparsers.add_parser("export", help="export curated labels as llava, vqa, parquet or hf",
                              description=_export.__doc__)
    _common(p)
    p.add_argument("--format", required=True, choices=exports.FORMATS)
    p.add_argument("--split", required=True, metavar="NAME[:PART]", help="split (NAME@VERSION for an older one)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (new or empty)")
    p.add_argument("--images", choices=exports.IMAGE_MODES, default="link",
                   help="grids under DIR: link (hard link, copy when impossible), copy, none (default link)")
    p.add_argument("--with-image-bytes", action="store_true", help="parquet: add an image_bytes column")
    p.add_argument("--force", action="store_true", help="replace a previous export in DIR")
    p.add_argument("--require", choices=exports.REQUIREMENTS, default=None,
                   help="adjudicated: leave out pairs an assignment batch's annotators disagree on and no "
                        "reviewer has settled (failatlas adjudicate)")
    p.add_argument("--exclude-suspects", type=int, default=None, metavar="TOP_N",
                   help="leave out the TOP_N most suspect pairs of the latest suspects run (failatlas suspects)")
    p.set_defaults(func=_run(_export))

    p = subparsers.add_parser("corrections", help="import or export label corrections as JSONL")
    sub = p.add_subparsers(dest="corrections_action", metavar="<import|export>")
    sub.required = True
    q = sub.add_parser("import", help="apply a corrections JSONL file", description=_corrections_import.__doc__)
    _common(q)
    q.add_argument("file", metavar="FILE")
    q.add_argument("--author", default=default_author(), help="author of lines that name none")
    q.add_argument("--strict", action="store_true", help="refuse lines whose base_revision is stale")
    q.set_defaults(func=_run(_corrections_import))
    q = sub.add_parser("export", help="write annotation events as JSONL", description=_corrections_export.__doc__)
    _common(q)
    q.add_argument("file", metavar="FILE")
    q.add_argument("--latest-only", action="store_true", help="only the last event of each QA pair")
    q.set_defaults(func=_run(_corrections_export))

    p = subparsers.add_parser("review", help="show, edit, accept, reject or undo labels; bulk review")
    sub = p.add_subparsers(dest="review_action", metavar="<show|edit|accept|reject|undo|bulk-accept|bulk-reject>")
    sub.required = True
    q = sub.add_parser("show", help="current label and history of a QA pair")
    _common(q)
    q.add_argument("qa_id", metavar="QA_ID")
    q.set_defaults(func=_run(_review_show))
    for action in ("edit", "accept", "reject", "undo"):
        q = sub.add_parser(action, help=f"{action} one QA pair")
        _common(q)
        q.add_argument("qa_id", metavar="QA_ID")
        q.add_argument("--base-revision", type=int, required=True, help="revision your change is based on")
        q.add_argument("--author", default=default_author())
        q.add_argument("--note")
        if action == "edit":
            q.add_argument("--label", choices=("yes", "no"))
            q.add_argument("--failure-type", choices=FAILURE_TYPES)
            q.add_argument("--explanation")
        q.set_defaults(func=_run(_review_one))
    for action in ("accept", "reject"):
        q = sub.add_parser(f"bulk-{action}", help=f"{action} every QA pair matching a filter")
        _common(q)
        q.add_argument("--task", metavar="A,B")
        q.add_argument("--failure-type", metavar="T1,T2")
        q.add_argument("--label", choices=("yes", "no"))
        q.add_argument("--status", metavar="S1,S2", help="review status(es)")
        q.add_argument("--split", metavar="NAME[:PART]")
        q.add_argument("--finding-rule", metavar="RULE", help="pairs flagged by this rule in the latest check")
        q.add_argument("--text", help="substring of the explanation")
        q.add_argument("--all", action="store_true", help="every QA pair (when no filter is given)")
        q.add_argument("--author", default=default_author())
        q.add_argument("--note")
        q.set_defaults(func=_run(_review_bulk), bulk_action=action)
