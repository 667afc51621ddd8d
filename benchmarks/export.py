"""Export 1M QA rows to LLaVA JSON and Parquet (budget <= 30 s each, docs/PERFORMANCE.md).

Builds a synthetic store of the real schema (``store.synthetic`` shards, ingested with the real
``Store.ingest``), makes a split, rejects 1% and corrects 0.1% of the pairs, then times each
export. Grid images are not materialised (``images="none"``: a million PNG files would measure the
file system, not the export); the hard-link path is timed separately on ``--link-rows`` rows
whose grids are a few shared files. Prints one JSON object per line.

Usage::

    .venv/bin/python benchmarks/export.py [--rows 1000000] [--workdir DIR] [--keep]
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

# Run as `python benchmarks/export.py`, this folder comes first on sys.path, and its store.py
# would shadow the `store` package: drop that entry before importing.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from annotations import corrections  # noqa: E402
from annotations.checks import run_checks  # noqa: E402
from annotations.exports import ExportOptions, export  # noqa: E402
from annotations.splits import create_split  # noqa: E402
from store import Store  # noqa: E402
from store.synthetic import write_synthetic_dataset_json, write_synthetic_shard  # noqa: E402

BUDGET_S = 30.0
KEYFRAMES = 4


def _emit(**fields: object) -> None:
    print(json.dumps(fields, sort_keys=True), flush=True)


def _build(root: Path, rows: int, shards: int) -> Store:
    write_synthetic_dataset_json(root)
    episodes = rows // KEYFRAMES
    per_shard = -(-episodes // shards)
    start = time.perf_counter()
    made = 0
    for i in range(shards):
        n = min(per_shard, episodes - made)
        if n <= 0:
            break
        write_synthetic_shard(root, f"s{i:04d}", n_episodes=n, keyframes=KEYFRAMES, steps_per_episode=1, seed=i)
        made += n
    _emit(stage="write_shards", qa_rows=made * KEYFRAMES, seconds=round(time.perf_counter() - start, 2))
    store = Store.open(root / "store.duckdb", root=root)
    start = time.perf_counter()
    report = store.ingest()
    _emit(stage="ingest", qa_rows=report.rows, seconds=round(time.perf_counter() - start, 2))
    return store


def _curate(store: Store) -> None:
    start = time.perf_counter()
    info = create_split(store, "bench", heldout_tasks=["sort_colors"], val_percent=10)
    _emit(stage="split", seconds=round(time.perf_counter() - start, 2), totals=info.totals())
    with store.cursor() as cur:
        ids = [r[0] for r in cur.execute("SELECT qa_id FROM qa USING SAMPLE 1.1 PERCENT (reservoir, 42) "
                                         "ORDER BY qa_id").fetchall()]
    reject, edit = ids[: len(ids) * 10 // 11], ids[len(ids) * 10 // 11:]
    start = time.perf_counter()
    corrections.bulk_review(store, reject, action="reject", author="bench")
    _emit(stage="bulk_reject", pairs=len(reject), seconds=round(time.perf_counter() - start, 2))
    start = time.perf_counter()
    changes = [corrections.Change(qa_id=q, action="import", explanation="No, corrected by the benchmark.")
               for q in edit]
    corrections.apply_changes(store, changes, author="bench")
    _emit(stage="bulk_correct", pairs=len(edit), seconds=round(time.perf_counter() - start, 2))
    state = corrections.get_label(store, edit[0])
    samples = []
    for i in range(50):
        start = time.perf_counter()
        state = corrections.edit(store, edit[0], author="bench", base_revision=state.revision,
                                 explanation=f"No, edit {i}.")
        samples.append(time.perf_counter() - start)
    samples.sort()
    _emit(stage="single_save", p50_ms=round(samples[25] * 1000, 2), p95_ms=round(samples[47] * 1000, 2))
    start = time.perf_counter()
    report = run_checks(store, images="skip")
    _emit(stage="check_no_images", checked=report.checked, findings=len(report.findings),
          seconds=round(time.perf_counter() - start, 2))


def _time_export(store: Store, fmt: str, out: Path, **options: object) -> None:
    if out.exists():
        shutil.rmtree(out)
    start = time.perf_counter()
    result = export(store, ExportOptions(format=fmt, split="bench", **options), out)  # type: ignore[arg-type]
    seconds = time.perf_counter() - start
    size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    _emit(stage=f"export_{fmt}", rows=result.rows, seconds=round(seconds, 2), budget_s=BUDGET_S,
          within_budget=seconds <= BUDGET_S, bytes=size, options=options)


def _time_links(workdir: Path, rows: int) -> None:
    """Hard-link export on a small store whose grids are 16 shared files (the link path's cost)."""
    root = workdir / "linked"
    write_synthetic_dataset_json(root)
    write_synthetic_shard(root, "s0000", n_episodes=rows // KEYFRAMES, keyframes=KEYFRAMES, steps_per_episode=1)
    with Store.open(root / "store.duckdb", root=root) as store:
        store.ingest()
        create_split(store, "bench", val_percent=10)
        with store.cursor() as cur:
            paths = [r[0] for r in cur.execute("SELECT grid_path FROM qa").fetchall()]
        shared = root / "shared.png"
        shared.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 64 + b"IEND\xaeB`\x82")
        for rel in paths:
            target = root / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            target.hardlink_to(shared)
        _time_export(store, "llava", workdir / "out_linked", images="link")


def main() -> None:
    """Build the store, then time the exports."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000, help="QA rows in the synthetic store")
    parser.add_argument("--shards", type=int, default=8)
    parser.add_argument("--link-rows", type=int, default=20_000, help="rows of the hard-link export (0: skip)")
    parser.add_argument("--workdir", type=Path, default=None, help="folder for the data (default: a temp folder)")
    parser.add_argument("--keep", action="store_true", help="keep the work folder")
    args = parser.parse_args()
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="failatlas-bench-export-"))
    workdir.mkdir(parents=True, exist_ok=True)
    try:
        store = _build(workdir / "data", args.rows, args.shards)
        try:
            _curate(store)
            _time_export(store, "llava", workdir / "out_llava", images="none")
            _time_export(store, "parquet", workdir / "out_parquet", images="none")
            _time_export(store, "vqa", workdir / "out_vqa", images="none")
        finally:
            store.close()
        if args.link_rows:
            _time_links(workdir, args.link_rows)
    finally:
        if not args.keep:
            shutil.rmtree(workdir, ignore_errors=True)


if __name__ == "__main__":
    main()
