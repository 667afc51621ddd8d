"""``failatlas import llava|hf``: make a dataset folder from failure data FailAtlas did not generate.

(The module is not named ``import``: that is a Python keyword.) Each verb is a thin function over
:mod:`failgen_core.importers`. Every item left out or remarked is printed with its location on
stderr, then a one-line summary; the list is also in ``ROOT/shards/<id>/errors.jsonl``.
Exit status: 0 when something was imported (1 with ``--strict`` when an item was left out),
2 when nothing could be imported.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from explorer.commands.errors import fail

_PRINT_LIMIT = 200  # located issues printed without --json


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``import`` verb with its ``llava`` and ``hf`` formats."""
    p = subparsers.add_parser("import", help="make a dataset folder from a LLaVA JSON file or a Hugging Face folder")
    formats = p.add_subparsers(dest="format", metavar="<format>")
    formats.required = True

    q = formats.add_parser("llava", help="a LLaVA conversation JSON (or JSON Lines) file and its images")
    q.add_argument("json_file", type=Path, metavar="JSON", help="the LLaVA conversation file")
    q.add_argument("--images", type=Path, default=None,
                   help="folder the items' image names are relative to (default: the JSON file's folder)")
    q.add_argument("--episode-pattern", default=None, metavar="REGEX",
                   help="regular expression over the image name with named groups 'episode' (and 'subtask'), "
                        r"e.g. '(?P<episode>ep\d+)_(?P<subtask>\d+)\.jpg'; default: one episode per item")
    _common(q)
    q.set_defaults(func=cmd_import_llava)

    h = formats.add_parser("hf", help="a Hugging Face datasets folder with an image column (e.g. `failatlas export --format hf`)")
    h.add_argument("dir", type=Path, metavar="DIR", help="the datasets folder")
    _common(h)
    h.set_defaults(func=cmd_import_hf)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, type=Path, metavar="ROOT", help="dataset folder to create (new or empty)")
    p.add_argument("--name", default=None, help="dataset name, the task of its episodes (default: the source's name)")
    p.add_argument("--copy-images", action="store_true", help="copy images instead of hard-linking them")
    p.add_argument("--workers", type=int, default=2, help="threads decoding images for thumbnails (default 2)")
    p.add_argument("--strict", action="store_true", help="exit with status 1 when any item was left out")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _finish(args: argparse.Namespace, report: object) -> int:
    from failgen_core.importers import ImportReport

    assert isinstance(report, ImportReport)
    if args.json:
        print(json.dumps(report.to_dict()))
    else:
        for issue in report.issues[:_PRINT_LIMIT]:
            print(f"failatlas: {issue.located()}", file=sys.stderr)
        if len(report.issues) > _PRINT_LIMIT:
            print(f"failatlas: ... and {len(report.issues) - _PRINT_LIMIT} more", file=sys.stderr)
        print(report.summary())
        print(f"next: failatlas ingest {report.root}")
    return 1 if args.strict and report.errors else 0


def cmd_import_llava(args: argparse.Namespace) -> int:
    """``failatlas import llava JSON [--images DIR] --out ROOT [--name NAME] [--episode-pattern REGEX]``."""
    from failgen_core.importers import DatasetImportError, import_llava

    try:
        report = import_llava(
            args.json_file, out=args.out, images=args.images, name=args.name, episode_pattern=args.episode_pattern,
            link_images=not args.copy_images, workers=args.workers,
            progress=not args.no_progress and sys.stderr.isatty(),
        )
    except DatasetImportError as exc:
        return fail(str(exc))
    return _finish(args, report)


def cmd_import_hf(args: argparse.Namespace) -> int:
    """``failatlas import hf DIR --out ROOT [--name NAME]``."""
    from failgen_core.importers import DatasetImportError, import_hf

    try:
        report = import_hf(args.dir, out=args.out, name=args.name, link_images=not args.copy_images,
                           workers=args.workers, progress=not args.no_progress and sys.stderr.isatty())
    except DatasetImportError as exc:
        return fail(str(exc))
    report_text = _finish(args, report)
    manifest = json.loads((report.root / "dataset.json").read_text(encoding="utf-8"))["provenance"]
    split = (manifest.get("export_manifest") or {}).get("split")
    if split and not args.json:
        params = split.get("params") or {}
        heldout = ",".join(params.get("heldout_tasks") or [])
        cmd = f"failatlas split {report.root} --name {split.get('name')} --val-percent {params.get('val_percent', 10)}"
        cmd += f" --heldout-tasks {heldout}" if heldout else ""
        cmd += f" --seed {params['seed']}" if params.get("seed") is not None else ""
        print(f"the export's split, after ingest: {cmd}")
    return report_text
