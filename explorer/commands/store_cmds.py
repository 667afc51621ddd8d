"""CLI verbs over the store: ``ingest``, ``stats``, ``sql``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import duckdb

from explorer.commands.errors import fail, open_store


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``ingest``, ``stats`` and ``sql`` verbs."""
    p = subparsers.add_parser("ingest", help="index a dataset folder's new shards into its DuckDB store")
    _common(p)
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_ingest)

    p = subparsers.add_parser("stats", help="counts of episodes and QA pairs by failure type, task and split")
    _common(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_stats)

    p = subparsers.add_parser("sql", help="run one read-only SQL query against the store and print its rows")
    _common(p)
    p.add_argument("query", help='a single read-only statement, e.g. "SELECT task, count(*) FROM qa GROUP BY 1"')
    p.add_argument("--json", action="store_true", help="print rows as a JSON list of objects")
    p.set_defaults(func=cmd_sql)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("root", type=Path, help="dataset folder (holds dataset.json and shards/)")
    p.add_argument("--store", type=Path, default=None, help="store file (default: ROOT/store.duckdb)")


def _json_default(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.hex()
    return str(value)


def cmd_ingest(args: argparse.Namespace) -> int:
    """``failatlas ingest ROOT [--store PATH]``: 0 when every shard ingested or was already in, else 1."""
    with open_store(args.root, args.store, create=True) as st:
        report = st.ingest(progress=not args.no_progress and sys.stderr.isatty())
        totals = st.info()
    for failure in report.failed:
        print(f"failatlas: shard failed: {failure.error}", file=sys.stderr)
    if args.json:
        print(json.dumps({**report.to_dict(), "store": totals}, default=_json_default))
    else:
        print(f"{report.summary()}; store {totals['path']} holds {totals['episodes']} episodes, {totals['qa']} QA pairs")
    return 0 if report.ok else 1


def cmd_stats(args: argparse.Namespace) -> int:
    """``failatlas stats ROOT [--json]``."""
    with open_store(args.root, args.store) as st:
        stats = st.stats()
    if args.json:
        print(json.dumps(stats, default=_json_default))
        return 0
    print(f"{stats['episodes']} episodes, {stats['qa']} QA pairs, {stats['shards']} shards, revision {stats['revision']}")
    for key in ("by_failure_type", "by_task", "by_review_status"):
        print(f"{key.removeprefix('by_')} (QA pairs):")
        for name, n in stats[key].items():
            print(f"  {name}: {n}")
    for split, parts in stats["by_split"].items():
        print(f"split {split} (QA pairs): " + ", ".join(f"{p}={n}" for p, n in parts.items()))
    return 0


def cmd_sql(args: argparse.Namespace) -> int:
    """``failatlas sql ROOT "SELECT ..." [--json]``: prints rows (tab-separated with a header, or JSON)."""
    try:
        with open_store(args.root, args.store) as st:
            result = st.sql(args.query)
    except duckdb.Error as exc:  # the query itself failed (syntax, unknown table): the user's input
        return fail(f"query failed: {' '.join(str(exc).split())}")
    if args.json:
        print(json.dumps(result.dicts(), default=_json_default))
        return 0
    print("\t".join(result.columns))
    for row in result.rows:
        print("\t".join("NULL" if v is None else str(v) for v in row))
    return 0
