"""``failatlas lake ROOT --out DIR``: the store's tables as hive-partitioned Parquet (``task=<name>/``)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from explorer.commands.errors import fail, open_store


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``lake`` verb."""
    p = sub.add_parser("lake", help="write the store's tables as a hive-partitioned Parquet lake (task=<name>/)")
    p.add_argument("root", type=Path, help="dataset folder (holds dataset.json and store.duckdb)")
    p.add_argument("--store", type=Path, default=None, help="store file (default: ROOT/store.duckdb)")
    p.add_argument("--out", required=True, type=Path, help="lake folder to write (outside ROOT)")
    p.add_argument("--force", action="store_true", help="replace an existing lake at --out")
    p.add_argument("--json", action="store_true", help="print the counts as JSON")
    p.set_defaults(func=cmd_lake)


def cmd_lake(args: argparse.Namespace) -> int:
    """Write the lake; 0 on success."""
    from store.lake import LakeExistsError, write_lake

    try:
        with open_store(args.root, args.store) as store:
            result = write_lake(store, args.out, force=args.force,
                                progress=None if args.json else lambda line: print(line, file=sys.stderr))
    except LakeExistsError as exc:
        return fail(f"{exc}; pass --force to replace it")
    except OSError as exc:
        return fail(f"cannot write the lake {args.out}: {exc}")
    if args.json:
        print(json.dumps({"out": str(result.out_dir), "counts": result.counts, "absent": list(result.absent)}))
    else:
        total = sum(result.counts.values())
        print(f"lake {result.out_dir}: {len(result.counts)} tables, {total:,} rows"
              + (f" (store has no {', '.join(result.absent)})" if result.absent else ""))
    return 0
