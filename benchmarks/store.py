"""Benchmark of the DuckDB store at 200k and 1M QA rows; prints JSON lines.

Builds synthetic dataset folders (rows of the real record schemas, written fast with pyarrow by
:mod:`store.synthetic`), ingests them, adds curation data (current labels for 2% of the QA pairs, a
split over every episode, a prediction run over the test part, findings), then measures:

* ingest rows/s (QA rows; episodes and keyframes are ingested alongside, clustering included),
* filtered page p50/p95 (several filters, random keyset cursors),
* facets p50, substring-search page p50, point lookups and episode detail,
* the three calls a browsing user feels most, through the same public calls the UI makes:
  the first filtered page (``Store.page`` with task and failure type, no cursor, the summary
  fields the explorer's results list asks for), the first page of a text search
  (``Store.page(QAFilter(text="slipped"), fields="summary")``), and one durable edit of an
  explanation through ``annotations.corrections.edit`` (revision check, event, current label,
  one COMMIT), based on the revision the previous edit returned, as the UI holds it. The two
  first pages are also timed with every column (``fields="full"``, what ``Store.page`` returns by
  default), alternating with the summary calls.

Also compares one variant as a ratio: pages on the qa table before and after clustering by qa_id.
Each size prints the 1-minute load average: other work on the machine slows every figure.

``--baseline-rev REV`` runs this script on the store code of git revision REV (checked out in a
temporary worktree) and on this tree, alternating, each in a fresh interpreter, and prints per size
the ratios of the medians: the comparison holds on a machine whose speed drifts. A tree whose
``Store.page`` has no ``fields`` option is timed with the full rows its explorer asked for.

Usage::

    .venv/bin/python benchmarks/store.py                  # 200k and 1M rows
    .venv/bin/python benchmarks/store.py --sizes 50000 --reps 20
    .venv/bin/python benchmarks/store.py --baseline-rev 64b1456 --sizes 200000 --rounds 3
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

# Run as `python benchmarks/store.py`, this file's folder comes first on sys.path and this module
# would shadow the `store` package: drop that entry before importing it.
_HERE = Path(__file__).resolve().parent
from _worktree import revision_tree  # noqa: E402  (this folder's helper, imported before the folder is dropped)

sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

import store as store_pkg  # noqa: E402
from annotations import corrections  # noqa: E402
from store import QAFilter, Store  # noqa: E402
from store.effective import set_labels_sql  # noqa: E402
from store.ingest import recluster_qa  # noqa: E402
from store.synthetic import TASKS, write_synthetic_dataset_json, write_synthetic_shard  # noqa: E402

BUDGETS_1M = {"ingest_rows_per_s": 100_000, "page_p50_ms": 20.0, "facets_p50_ms": 100.0, "edit_p50_ms": 10.0}
# Issue 8's targets for the three browse calls (FiftyOne's figures on the same rows: 9-14 ms,
# 14-16 ms and 2.8-3.2 ms): first pages at 200k QA rows, the edit at 1M.
TARGETS = {"first_page_p50_ms": 8.0, "first_search_page_p50_ms": 8.0, "edit_p50_ms": 10.0}
KEYFRAMES = 4


# The explorer's results list asks for summary rows (Store.page(..., fields="summary")); a store
# from before that option (a --baseline-rev tree) is timed with the full rows its explorer asked for.
PAGE_HAS_FIELDS = "fields" in inspect.signature(Store.page).parameters


def browse_page(st: Store, flt: QAFilter, *, fields: str = "summary", **kwargs: Any) -> Any:
    """``Store.page`` as the explorer calls it (``fields`` ignored by stores without the option)."""
    return st.page(flt, fields=fields, **kwargs) if PAGE_HAS_FIELDS else st.page(flt, **kwargs)


def emit(**fields: Any) -> None:
    """Print one JSON line."""
    print(json.dumps(fields), flush=True)


def timed(fn: Callable[[], Any], reps: int) -> list[float]:
    """Milliseconds of ``reps`` calls of ``fn`` (after one warm-up call)."""
    fn()
    out = []
    for _ in range(reps):
        start = time.perf_counter()
        fn()
        out.append((time.perf_counter() - start) * 1000)
    return out


def timed_cpu(fn: Callable[[], Any], reps: int, *, warm_up: bool = True) -> tuple[list[float], list[float]]:
    """Wall and process-CPU milliseconds of ``reps`` calls (after one warm-up call unless ``warm_up`` is False).

    On a shared machine the wall time of a small query mostly measures waiting for a core; the
    process CPU time (all threads) is the work the call did, close to its wall time on an idle core.
    """
    if warm_up:
        fn()
    wall, cpu = [], []
    for _ in range(reps):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append((time.perf_counter() - start) * 1000)
        cpu.append((time.process_time() - start_cpu) * 1000)
    return wall, cpu


def reference_work() -> int:
    """A fixed pure-Python computation (about 1 ms on this machine when it runs at full speed).

    Timed in turn with the headline calls: its p50 shows how fast the machine ran while they were
    measured (the speed of a shared 2-core machine drifts by up to 2x within minutes).
    """
    return sum(i * i for i in range(10_000))


def alternating(calls: dict[Any, Callable[[], Any]], reps: int) -> dict[Any, tuple[list[float], list[float]]]:
    """Wall and CPU milliseconds of each call, ``reps`` rounds of all calls in turn (one warm-up each).

    Alternating puts every call under the same machine conditions, so their ratios hold on a busy machine.
    """
    out: dict[Any, tuple[list[float], list[float]]] = {key: ([], []) for key in calls}
    for fn in calls.values():
        fn()
    for _ in range(reps):
        for key, fn in calls.items():
            wall, cpu = timed_cpu(fn, 1, warm_up=False)
            out[key][0].extend(wall)
            out[key][1].extend(cpu)
    return out


def pct(values: list[float], q: float) -> float:
    """The q-quantile (0..1) of values."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def build_root(root: Path, rows: int, shard_qa: int) -> dict[str, Any]:
    """Write synthetic shards holding ``rows`` QA pairs; returns timing and shape."""
    if root.exists():
        shutil.rmtree(root)
    write_synthetic_dataset_json(root)
    start = time.perf_counter()
    episodes = rows // KEYFRAMES
    per_shard = max(1, shard_qa // KEYFRAMES)
    i = 0
    while episodes > 0:
        n = min(per_shard, episodes)
        write_synthetic_shard(root, f"shard-{i:05d}", n_episodes=n, keyframes=KEYFRAMES, seed=i)
        episodes -= n
        i += 1
    return {"shards": i, "generate_s": round(time.perf_counter() - start, 2)}


def add_curation(st: Store) -> None:
    """Current labels for 2% of the QA pairs (stored through store.effective), split 'main' (70/15/15), a prediction
    run on test, findings."""
    with st.transaction() as cur:
        cur.execute(
            """INSERT INTO annotation_event (event_id, qa_id, author, created_at, base_revision, action,
                   new_label, new_status)
               SELECT row_number() OVER (ORDER BY qa_id), qa_id, 'bench', now()::TIMESTAMP, 0, 'edit',
                   CASE WHEN label = 'yes' THEN 'no' ELSE 'yes' END, 'corrected'
               FROM qa WHERE ('0x' || left(md5(qa_id), 8))::UBIGINT % 100 < 2"""
        )
        cur.execute(set_labels_sql(
            """(SELECT e.qa_id, e.new_label AS label, q.failure_type, 'Corrected: ' || q.explanation AS explanation,
                   ['corrected', 'accepted', 'rejected'][1 + e.event_id % 3] AS status, e.event_id AS revision,
                   'bench' AS updated_by, e.created_at AS updated_at
               FROM annotation_event e JOIN qa q USING (qa_id))"""
        ))
        cur.execute("INSERT INTO split VALUES ('main', 1, now()::TIMESTAMP, '{}')")
        cur.execute(
            """INSERT INTO split_assignment
               SELECT 'main', 1, episode_id, CASE WHEN b < 70 THEN 'train' WHEN b < 85 THEN 'val' ELSE 'test' END
               FROM (SELECT episode_id, ('0x' || left(md5(task || ':' || seed), 8))::UBIGINT % 100 AS b FROM episode)"""
        )
        cur.execute("INSERT INTO prediction_run (run_id, name, model, created_at, settings) "
                    "VALUES ('bench', 'bench', 'synthetic', now()::TIMESTAMP, '{}')")
        cur.execute(
            """INSERT INTO prediction (run_id, qa_id, text, label, correct)
               SELECT 'bench', q.qa_id, 'Yes.', 'yes', q.label = 'yes'
               FROM qa q JOIN split_assignment sa ON sa.episode_id = q.episode_id AND sa.part = 'test'"""
        )
        cur.execute(
            """INSERT INTO finding SELECT 1, 'yes_after_failure', qa_id, 'synthetic', now()::TIMESTAMP
               FROM qa WHERE ('0x' || left(md5(qa_id), 8))::UBIGINT % 100 = 50"""
        )
    st.checkpoint()


def page_filters() -> dict[str, QAFilter]:
    """The filtered pages measured (typical browser queries)."""
    return {
        "task+type": QAFilter(task=TASKS[0], failure_type="slip"),
        "unreviewed+no": QAFilter(review_status="unreviewed", label="no"),
        "split_test+task": QAFilter(split="main", split_part="test", task=TASKS[1]),
        "run_incorrect": QAFilter(prediction_run="bench", correct=False),
        "keyframe+mode": QAFilter(keyframe=2, failure_mode="rotation"),
    }


def measure_pages(st: Store, cursors: list[str | None], reps: int) -> dict[str, list[float]]:
    """Per filter: page latencies over random keyset cursors."""
    out: dict[str, list[float]] = {}
    for name, flt in page_filters().items():
        it = iter(cursors * (reps // len(cursors) + 2))
        out[name] = timed(lambda flt=flt, it=it: st.page(flt, after_qa_id=next(it), limit=50), reps)
    return out


class Editor:
    """Durable explanation edits through ``annotations.corrections.edit``, as the UI makes them.

    Each pair's revision comes from the state the previous edit returned (the UI holds it), so
    every edit is one call: revision check, event, current label, one COMMIT.
    """

    def __init__(self, st: Store, qa_ids: list[str]) -> None:
        self.st = st
        self.ids = qa_ids
        self.i = 0
        self.revision = {q: corrections.get_label(st, q).revision for q in qa_ids}

    def __call__(self) -> None:
        qa_id = self.ids[self.i % len(self.ids)]
        self.i += 1
        state = corrections.edit(self.st, qa_id, author="bench", base_revision=self.revision[qa_id],
                                 explanation=f"No, edited {self.i}.")
        self.revision[qa_id] = state.revision


def compare_index_scans(st: Store, ids: list[str], reps: int) -> dict[str, float]:
    """The three browse calls with DuckDB's default index scans and with ours (off), interleaved.

    Returns p50 wall / CPU milliseconds per call and setting, and the ratio default / ours.
    """
    calls = {
        "first_page": lambda: browse_page(st, QAFilter(task=TASKS[0], failure_type="slip"), limit=50),
        "first_search_page": lambda: browse_page(st, QAFilter(text="slipped"), limit=50),
        "edit": Editor(st, ids[: reps + 1]),
    }
    settings = {"default": (2048, 0.001), "ours": (0, 0.0)}  # index_scan_max_count, index_scan_percentage
    wall: dict[tuple[str, str], list[float]] = {}
    cpu: dict[tuple[str, str], list[float]] = {}
    for _ in range(reps):
        for setting, (count, share) in settings.items():
            with st.cursor() as cur:
                cur.execute(f"SET GLOBAL index_scan_max_count = {count}")
                cur.execute(f"SET GLOBAL index_scan_percentage = {share}")
            for name, call in calls.items():
                w, c = timed_cpu(call, 1)
                wall.setdefault((name, setting), []).extend(w)
                cpu.setdefault((name, setting), []).extend(c)
    out: dict[str, float] = {}
    for name in calls:
        for setting in settings:
            out[f"{name}_{setting}_p50_ms"] = round(pct(wall[name, setting], 0.5), 2)
            out[f"{name}_{setting}_cpu_p50_ms"] = round(pct(cpu[name, setting], 0.5), 2)
        out[f"{name}_ratio"] = round(pct(wall[name, "default"], 0.5) / pct(wall[name, "ours"], 0.5), 2)
        out[f"{name}_cpu_ratio"] = round(pct(cpu[name, "default"], 0.5) / max(pct(cpu[name, "ours"], 0.5), 1e-3), 2)
    return out


def run_size(workdir: Path, rows: int, *, shard_qa: int, reps: int, keep: bool) -> dict[str, float]:
    """Build, ingest and measure one store size; prints JSON lines and returns the headline figures."""
    root = workdir / f"store-{rows}"
    shape = build_root(root, rows, shard_qa)
    emit(bench="store", rows=rows, step="generate", shard_qa=shard_qa, loadavg_1m=round(os.getloadavg()[0], 2),
         cpus=os.cpu_count(), **shape)
    rng = random.Random(rows)
    with Store.open(root / "store.duckdb") as st:
        start = time.perf_counter()
        report = st.ingest(progress=False, recluster_min_rows=10**12)  # cluster below, timed separately
        ingest_s = time.perf_counter() - start
        with st.cursor() as cur:
            all_ids = [r[0] for r in cur.execute("SELECT qa_id FROM qa USING SAMPLE 2000 ROWS").fetchall()]
        cursors: list[str | None] = [None, *rng.sample(all_ids, 40)]
        unclustered = timed(lambda: st.page(QAFilter(task=TASKS[0]), after_qa_id=rng.choice(cursors)), max(10, reps // 3))
        start = time.perf_counter()
        recluster_qa(st)
        cluster_s = time.perf_counter() - start
        rows_per_s = report.rows / (ingest_s + cluster_s)
        emit(bench="store", rows=rows, step="ingest", qa_rows=report.rows, shards=len(report.ingested),
             ingest_s=round(ingest_s, 2), cluster_s=round(cluster_s, 2), ingest_rows_per_s=round(rows_per_s),
             failed=len(report.failed))
        add_curation(st)
        clustered = timed(lambda: st.page(QAFilter(task=TASKS[0]), after_qa_id=rng.choice(cursors)), max(10, reps // 3))
        emit(bench="store", rows=rows, step="variant_clustering", page_p50_ms_unclustered=round(pct(unclustered, 0.5), 2),
             page_p50_ms_clustered=round(pct(clustered, 0.5), 2),
             ratio=round(pct(unclustered, 0.5) / pct(clustered, 0.5), 1))

        pages = measure_pages(st, cursors, reps)
        for name, values in pages.items():
            emit(bench="store", rows=rows, step="page", filter=name, p50_ms=round(pct(values, 0.5), 2),
                 p95_ms=round(pct(values, 0.95), 2))
        every_page = [v for values in pages.values() for v in values]
        facet_filters = [QAFilter(), QAFilter(task=TASKS[2]), QAFilter(failure_mode="slip", label="no"),
                         QAFilter(prediction_run="bench")]
        fit = iter(facet_filters * (reps + 2))
        facets = timed(lambda: st.facets(next(fit)), reps)
        texts = iter(["slipped out", "never closed", "knocked the lid", "offset by 17 mm"] * (reps + 2))
        search = timed(lambda: st.page(QAFilter(text=next(texts)), after_qa_id=rng.choice(cursors)), reps)
        point = timed(lambda: st.qa(rng.choice(all_ids)), reps)
        episode_ids = [r["episode_id"] for r in st.page(limit=200).rows]
        detail = timed(lambda: st.episode_detail(rng.choice(episode_ids)), max(10, reps // 3))
        unreviewed = timed(lambda: st.next_unreviewed(QAFilter(task=TASKS[3]), after=rng.choice(all_ids)), reps)
        first_calls = {
            (name, fields): (lambda flt=flt, fields=fields: browse_page(st, flt, limit=50, fields=fields))
            for name, flt in (("page", QAFilter(task=TASKS[0], failure_type="slip")), ("search", QAFilter(text="slipped")))
            for fields in ("summary", "full")
        }
        first = alternating({**first_calls, "reference": reference_work}, reps)
        first_page, first_page_cpu = first["page", "summary"]
        first_search, first_search_cpu = first["search", "summary"]
        # Edits cycle over pairs: the first round gives them a current label, later ones change it.
        editor = Editor(st, rng.sample(all_ids, min(len(all_ids), reps // 2 + 1)))
        edit_runs = alternating({"edit": editor, "reference": reference_work}, 2 * reps)
        edits, edits_cpu = edit_runs["edit"]
        index_variant = compare_index_scans(st, all_ids, max(10, reps // 2))
        emit(bench="store", rows=rows, step="variant_index_scans", **index_variant)
        stats_ms = timed(st.stats, 3)
        figures = {
            "ingest_rows_per_s": round(rows_per_s),
            "page_p50_ms": round(pct(every_page, 0.5), 2),
            "page_p95_ms": round(pct(every_page, 0.95), 2),
            "facets_p50_ms": round(pct(facets, 0.5), 2),
            "facets_p95_ms": round(pct(facets, 0.95), 2),
            "search_page_p50_ms": round(pct(search, 0.5), 2),
            "search_page_p95_ms": round(pct(search, 0.95), 2),
            "first_page_p50_ms": round(pct(first_page, 0.5), 2),
            "first_page_p95_ms": round(pct(first_page, 0.95), 2),
            "first_search_page_p50_ms": round(pct(first_search, 0.5), 2),
            "first_search_page_p95_ms": round(pct(first_search, 0.95), 2),
            "reference_first_pages_p50_ms": round(pct(first["reference"][0], 0.5), 2),
            "reference_edits_p50_ms": round(pct(edit_runs["reference"][0], 0.5), 2),
            "first_page_full_p50_ms": round(pct(first["page", "full"][0], 0.5), 2),
            "first_search_page_full_p50_ms": round(pct(first["search", "full"][0], 0.5), 2),
            "edit_p50_ms": round(pct(edits, 0.5), 2),
            "edit_p95_ms": round(pct(edits, 0.95), 2),
            "first_page_cpu_p50_ms": round(pct(first_page_cpu, 0.5), 2),
            "first_search_page_cpu_p50_ms": round(pct(first_search_cpu, 0.5), 2),
            "edit_cpu_p50_ms": round(pct(edits_cpu, 0.5), 2),
            "qa_lookup_p50_ms": round(pct(point, 0.5), 2),
            "next_unreviewed_p50_ms": round(pct(unreviewed, 0.5), 2),
            "episode_detail_p50_ms": round(pct(detail, 0.5), 2),
            "stats_p50_ms": round(pct(stats_ms, 0.5), 2),
        }
    size_mb = round((root / "store.duckdb").stat().st_size / 1e6, 1)
    summary: dict[str, Any] = {"bench": "store", "rows": rows, "step": "summary", "store_mb": size_mb,
                               "loadavg_1m": round(os.getloadavg()[0], 2), "package": str(Path(store_pkg.__file__).parent),
                               "summary_fields": PAGE_HAS_FIELDS, **figures}
    if rows >= 1_000_000:
        summary["within_budget"] = {
            "ingest": figures["ingest_rows_per_s"] >= BUDGETS_1M["ingest_rows_per_s"],
            "page": figures["page_p50_ms"] <= BUDGETS_1M["page_p50_ms"],
            "facets": figures["facets_p50_ms"] <= BUDGETS_1M["facets_p50_ms"],
            "edit": figures["edit_p50_ms"] <= BUDGETS_1M["edit_p50_ms"],
        }
    summary["targets"] = {name: figures[name] <= limit for name, limit in TARGETS.items()}
    emit(**summary)
    if not keep:
        shutil.rmtree(root)
    return figures


# The figures compared by --baseline-rev (p50 milliseconds, except ingest and size).
COMPARED = ("first_page_p50_ms", "first_search_page_p50_ms", "edit_p50_ms", "reference_first_pages_p50_ms",
            "reference_edits_p50_ms", "first_page_full_p50_ms",
            "first_search_page_full_p50_ms", "page_p50_ms", "facets_p50_ms", "search_page_p50_ms",
            "qa_lookup_p50_ms", "ingest_rows_per_s", "store_mb")


def _run_tree(tree: Path, size: int, *, shard_qa: int, reps: int) -> dict[str, Any]:
    """This script, for one size, in a fresh interpreter with ``tree``'s packages first on PYTHONPATH."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
    cmd = [sys.executable, str(Path(__file__).resolve()), "--sizes", str(size), "--shard-qa", str(shard_qa),
           "--reps", str(reps)]
    done = subprocess.run(cmd, env=env, cwd=tree, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"store benchmark on {tree} failed:\n{done.stderr[-3000:]}")
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    if Path(summary["package"]).resolve() != (tree / "store").resolve():
        raise SystemExit(f"the run for {tree} imported store from {summary['package']}")
    return summary


def compare_with(rev: str, sizes: list[int], *, shard_qa: int, reps: int, rounds: int) -> None:
    """The store at git revision ``rev`` against this tree, measured by this script, alternating per size.

    Prints each run's summary line and, per size, the ratios current / baseline of the medians over
    the rounds (< 1: the current tree takes less time; for ingest rows/s, > 1 is faster).
    """
    here = Path(__file__).resolve().parents[1]
    with revision_tree(rev) as tree:
        for size in sizes:
            runs: dict[str, list[dict[str, Any]]] = {"baseline": [], "current": []}
            for r in range(rounds):
                for name, root in (("baseline", tree), ("current", here)):
                    summary = _run_tree(root, size, shard_qa=min(shard_qa, size), reps=reps)
                    runs[name].append(summary)
                    emit(bench="store_vs_baseline", tree=name, rev=rev if name == "baseline" else "HEAD", round=r,
                         **{k: summary[k] for k in ("rows", "loadavg_1m", "summary_fields", *COMPARED)})
            med = {name: {k: pct([run[k] for run in got], 0.5) for k in COMPARED} for name, got in runs.items()}
            emit(bench="store_vs_baseline_ratio", rev=rev, rows=size, rounds=rounds,
                 baseline=med["baseline"], current=med["current"],
                 current_over_baseline={k: round(med["current"][k] / med["baseline"][k], 3) for k in COMPARED})


def main() -> None:
    """Parse arguments and run the benchmark for each size."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", default="200000,1000000", help="comma-separated QA row counts")
    parser.add_argument("--shard-qa", type=int, default=100_000, help="QA rows per synthetic shard")
    parser.add_argument("--reps", type=int, default=60, help="repetitions per measured query")
    parser.add_argument("--workdir", type=Path, default=None, help="where to build the stores (default: a temp dir)")
    parser.add_argument("--keep", action="store_true", help="keep the built dataset folders")
    parser.add_argument("--baseline-rev", default=None, help="compare with the store at this git revision")
    parser.add_argument("--rounds", type=int, default=2, help="--baseline-rev: baseline/current pairs per size")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    if args.baseline_rev:
        compare_with(args.baseline_rev, sizes, shard_qa=args.shard_qa, reps=args.reps, rounds=args.rounds)
        return
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="failatlas-bench-store-"))
    workdir.mkdir(parents=True, exist_ok=True)
    for size in sizes:
        run_size(workdir, size, shard_qa=min(args.shard_qa, size), reps=args.reps, keep=args.keep)
    if args.workdir is None and not args.keep:
        shutil.rmtree(workdir, ignore_errors=True)


if __name__ == "__main__":
    main()
