"""Ingest of a dataset folder's shards into the store: idempotent, incremental, shard-atomic.

A shard folder ``ROOT/shards/<shard_id>/`` is ingestable when it holds ``shard.json`` and its
name starts with neither ``.`` nor contains ``.tmp`` (the generator writes shards under a temp
name and renames them when complete). Each new shard is read with ``INSERT ... SELECT FROM
read_parquet(...)`` in one transaction; a shard already in the ``shard`` table is skipped. A
corrupt, truncated or inconsistent shard is rolled back, reported by path, and the others go on.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
from tqdm import tqdm

from failgen_core.dataset.records import FILE_RECORDS, arrow_schema
from failgen_core.dataset.shards import MANIFEST_FILE, is_complete, is_shard_folder_name
from store.effective import restore_from_events_sql
from store.protocols import StoreLike
from store.schema import ADDED_RECORD_COLUMNS, TABLE_FILES, qa_key_sql, record_columns, record_table_ddl

# Re-cluster qa by qa_id when the rows appended since the last clustering exceed this share of
# the table (and RECLUSTER_MIN_ROWS): a page then reads only the row groups it needs.
RECLUSTER_FRACTION = 0.05
RECLUSTER_MIN_ROWS = 20_000


@dataclass(frozen=True)
class ShardResult:
    """A shard ingested by this run."""

    shard_id: str
    path: str  # relative to the dataset root
    qa: int
    episodes: int
    keyframes: int
    seconds: float


@dataclass(frozen=True)
class ShardFailure:
    """A shard that could not be ingested (nothing of it was written)."""

    path: str  # absolute path of the shard folder (or the file at fault)
    error: str


@dataclass
class IngestReport:
    """What one ingest run did."""

    ingested: list[ShardResult] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)  # shard ids already in the store
    failed: list[ShardFailure] = field(default_factory=list)
    incomplete: list[str] = field(default_factory=list)  # folders without shard.json or with a temp name
    seconds: float = 0.0
    reclustered: bool = False

    @property
    def rows(self) -> int:
        """QA rows ingested by this run."""
        return sum(s.qa for s in self.ingested)

    @property
    def rows_per_s(self) -> float:
        """QA rows ingested per second of this run (0 when nothing was ingested)."""
        return self.rows / self.seconds if self.seconds > 0 and self.rows else 0.0

    @property
    def ok(self) -> bool:
        """True when no shard failed."""
        return not self.failed

    def summary(self) -> str:
        """A one-line summary of the run."""
        text = (
            f"ingested {len(self.ingested)} shards ({self.rows} QA rows, "
            f"{sum(s.episodes for s in self.ingested)} episodes) in {self.seconds:.1f} s; "
            f"skipped {len(self.skipped)} already ingested; {len(self.failed)} failed"
        )
        if self.incomplete:
            text += f"; {len(self.incomplete)} incomplete folders ignored"
        return text

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready view of the report."""
        return {
            "ingested": [s.__dict__ for s in self.ingested],
            "skipped": self.skipped,
            "failed": [f.__dict__ for f in self.failed],
            "incomplete": self.incomplete,
            "rows": self.rows,
            "seconds": self.seconds,
            "rows_per_s": self.rows_per_s,
        }


def discover_shards(root: Path) -> tuple[list[Path], list[str]]:
    """Finished shard folders under ``root/shards`` (sorted by name) and the ignored incomplete ones."""
    base = root / "shards"
    if not base.is_dir():
        return [], []
    ready: list[Path] = []
    incomplete: list[str] = []
    for entry in sorted(base.iterdir()):
        if not entry.is_dir():
            continue
        if is_shard_folder_name(entry.name) and is_complete(entry):
            ready.append(entry)
        else:
            incomplete.append(str(entry))
    return ready, incomplete


def _check_files(folder: Path) -> None:
    """Open every Parquet footer of a shard and check its columns; raise ValueError naming the file."""
    for name, record in FILE_RECORDS.items():
        path = folder / name
        if not path.is_file():
            raise ValueError(f"{path}: missing")
        try:
            schema = pq.read_schema(path)
        except Exception as exc:  # pyarrow raises several types for damaged files
            raise ValueError(f"{path}: unreadable Parquet ({exc})") from None
        optional = {c for t, c in ADDED_RECORD_COLUMNS if TABLE_FILES.get(t) == name}
        missing = [n for n in arrow_schema(record).names if n not in schema.names and n not in optional]
        if missing:
            raise ValueError(f"{path}: missing columns {missing}")


def _ingest_shard(store: StoreLike, folder: Path, rel: str) -> ShardResult:
    start = time.perf_counter()
    manifest_text = (folder / MANIFEST_FILE).read_text()
    try:
        json.loads(manifest_text)
    except ValueError as exc:
        raise ValueError(f"{folder / MANIFEST_FILE}: invalid JSON ({exc})") from None
    _check_files(folder)
    files = {table: str(folder / fname) for table, fname in TABLE_FILES.items()}
    counts: dict[str, int] = {}
    with store.transaction() as cur:
        dup = cur.execute(
            "SELECT count(*), any_value(e.shard_id) FROM episode e "
            "WHERE e.episode_id IN (SELECT episode_id FROM read_parquet(?))",
            [files["episode"]],
        ).fetchone()
        if dup and dup[0]:
            raise ValueError(f"{files['episode']}: {dup[0]} episode ids are already in the store (shard {dup[1]})")
        for table in ("episode", "keyframe"):
            names = [c.name for c in record_columns(table) if c.from_record]
            present = set(pq.read_schema(files[table]).names)  # shards of older generators lack added columns
            cols = ", ".join(names)
            exprs = ", ".join(n if n in present else f"NULL AS {n}" for n in names)
            row = cur.execute(
                f"INSERT INTO {table} ({cols}) SELECT {exprs} FROM read_parquet(?)", [files[table]]
            ).fetchone()
            counts[table] = int(row[0]) if row else 0
        qa_cols = [c.name for c in record_columns("qa") if c.from_record]
        present = set(pq.read_schema(files["qa"]).names)
        qa_exprs = ", ".join(f"q.{c}" if c in present else f"NULL AS {c}" for c in qa_cols)
        row = cur.execute(
            f"INSERT INTO qa ({', '.join(qa_cols)}, failure_keyframe, qa_key) "
            f"SELECT {qa_exprs}, e.failure_keyframe, {qa_key_sql('q.qa_id')} "
            "FROM read_parquet(?) q "
            "LEFT JOIN (SELECT episode_id, failure_keyframe FROM read_parquet(?)) e ON e.episode_id = q.episode_id",
            [files["qa"], files["episode"]],
        ).fetchone()
        counts["qa"] = int(row[0]) if row else 0
        if cur.execute("SELECT EXISTS (SELECT 1 FROM annotation_event)").fetchall()[0][0]:
            # Pairs coming back into the store (re-ingested) get the label their latest event left.
            cur.execute(restore_from_events_sql("qa_id IN (SELECT qa_id FROM read_parquet(?))"), [files["qa"]])
        cur.execute(
            "INSERT INTO shard VALUES (?, ?, now()::TIMESTAMP, ?, ?, ?, ?)",
            [folder.name, rel, counts["qa"], counts["episode"], counts["keyframe"], manifest_text],
        )
        cur.execute(
            "INSERT INTO store_state VALUES ('qa_unclustered_rows', ?) ON CONFLICT (key) "
            "DO UPDATE SET value = store_state.value + excluded.value",
            [counts["qa"]],
        )
    return ShardResult(
        shard_id=folder.name,
        path=rel,
        qa=counts["qa"],
        episodes=counts["episode"],
        keyframes=counts["keyframe"],
        seconds=time.perf_counter() - start,
    )


def recluster_qa(store: StoreLike) -> None:
    """Rewrite the qa table ordered by qa_id (one transaction), then CHECKPOINT."""
    with store.transaction() as cur:
        cur.execute(record_table_ddl("qa", name="qa__clustered"))
        cols = ", ".join(c.name for c in record_columns("qa"))
        cur.execute(f"INSERT INTO qa__clustered ({cols}) SELECT {cols} FROM qa ORDER BY qa_id")
        cur.execute("DROP TABLE qa")
        cur.execute("ALTER TABLE qa__clustered RENAME TO qa")
        cur.execute("INSERT OR REPLACE INTO store_state VALUES ('qa_unclustered_rows', 0)")
    store.checkpoint()


def needs_recluster(store: StoreLike, *, fraction: float = RECLUSTER_FRACTION, min_rows: int = RECLUSTER_MIN_ROWS) -> bool:
    """Whether the unclustered tail of qa is large enough to re-cluster."""
    with store.cursor() as cur:
        row = cur.execute(
            "SELECT (SELECT coalesce(max(value), 0) FROM store_state WHERE key = 'qa_unclustered_rows'), "
            "(SELECT count(*) FROM qa)"
        ).fetchone()
    unclustered, total = (int(row[0]), int(row[1])) if row else (0, 0)
    return unclustered > 0 and unclustered >= max(min_rows, fraction * total)


def ingest(
    store: StoreLike,
    *,
    progress: bool = True,
    recluster_min_rows: int = RECLUSTER_MIN_ROWS,
) -> IngestReport:
    """Ingest the new shards of the store's dataset root.

    Args:
        store: the open store; its :attr:`~store.Store.root` is the dataset folder.
        progress: show a progress bar on stderr.
        recluster_min_rows: re-cluster qa when at least this many rows (and 5% of the table) were
            appended since the last clustering; 0 re-clusters after every ingest that added rows.

    Returns:
        The report: shards ingested, skipped (already ingested), failed (path and error), ignored.
    """
    start = time.perf_counter()
    root = store.root
    report = IngestReport()
    folders, report.incomplete = discover_shards(root)
    with store.cursor() as cur:
        known = {r[0] for r in cur.execute("SELECT shard_id FROM shard").fetchall()}
    new = [folder for folder in folders if folder.name not in known]
    report.skipped = [folder.name for folder in folders if folder.name in known]
    bar = tqdm(new, unit="shard", desc="ingest", disable=not progress, leave=False)
    for folder in bar:
        rel = folder.relative_to(root).as_posix()
        try:
            result = _ingest_shard(store, folder, rel)
        except Exception as exc:  # a broken shard is data, not a crash: report it and go on
            message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            if str(folder) not in message:
                message = f"{folder}: {message}"
            report.failed.append(ShardFailure(path=str(folder), error=message))
            continue
        report.ingested.append(result)
        bar.set_postfix(rows=report.rows)
    bar.close()
    _record_dataset(store)
    if report.ingested and needs_recluster(store, min_rows=recluster_min_rows):
        recluster_qa(store)
        report.reclustered = True
    else:
        store.checkpoint()
    report.seconds = time.perf_counter() - start
    return report


def _record_dataset(store: StoreLike) -> None:
    path = store.root / "dataset.json"
    text = path.read_text() if path.is_file() else None
    with store.transaction() as cur:
        cur.execute("DELETE FROM dataset")
        cur.execute("INSERT INTO dataset VALUES (?, ?, now()::TIMESTAMP)", [str(store.root), text])
