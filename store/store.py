"""The :class:`Store`: one long-lived, locked DuckDB connection over a dataset folder.

Open it with :meth:`Store.open` (a context manager); every request takes its own cursor under a
re-entrant lock, so threads of the UI may share one Store. Only one process may open a store at a
time: a second opener fails at once with the owner's pid and command.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

import duckdb
import pyarrow as pa

from store import items as _items
from store import predictions as pred_store
from store import queries
from store.connection import STORE_FILENAME, SqlResult, connect, default_store_path, request_cursor
from store.console import check_query
from store.detail import EpisodeDetail, build_detail
from store.errors import StoreError, StoreNotFoundError
from store.ingest import RECLUSTER_MIN_ROWS, IngestReport, ingest
from store.lock import OwnerLock
from store.paths import grid_or_composed, resolve_inside
from store.queries import Page, QAFilter
from store.schema import SCHEMA_VERSION, current_version, migrate, point_condition

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["STORE_FILENAME", "SqlResult", "Store", "default_store_path"]


# The longest a read waits for queued transactions before it queues for the lock with them.
WRITER_FIRST_MAX_WAIT_S = 1.0


class Store:
    """The DuckDB index of one dataset folder. Create with :meth:`Store.open`."""

    def __init__(self, conn: duckdb.DuckDBPyConnection, lock: OwnerLock, path: Path, root: Path, migrated_from: int):
        self._conn: duckdb.DuckDBPyConnection | None = conn
        self._owner_lock = lock
        self._lock = threading.RLock()
        # Writers go first: a request that is not a transaction waits while one is waiting for the
        # lock, so a burst of saves from many tabs is not queued behind their tabs' reads.
        self._writers_waiting = 0
        self._turn = threading.Condition(threading.Lock())
        self.path = path
        self._root = root
        self.migrated_from = migrated_from  # schema version found on open (0 for a new store)
        self._qa_rows: int | None = None  # cached count of qa rows (sizes page windows); reset by ingest
        self._idle: list[duckdb.DuckDBPyConnection] = []  # cursors handed back by finished requests

    # ----------------------------------------------------------------- lifecycle

    @classmethod
    def open(cls, path: str | Path, *, root: str | Path | None = None, create: bool = True) -> Store:
        """Open (and lock) a store, creating or migrating it as needed.

        Args:
            path: the store file, e.g. ``ROOT/store.duckdb``.
            root: the dataset root. Defaults to the root recorded at the last ingest when that
                folder exists, else the store file's folder.
            create: create the store when the file does not exist; with False a missing file raises.

        Returns:
            The open store; close it (or use it as a context manager) to release the lock.

        Raises:
            StoreNotFoundError: the file is missing and ``create`` is False.
            StoreLockedError: another process owns the store.
            StoreVersionError: the store was written by a newer FailAtlas.
            StoreError: the file is not a readable DuckDB database.
        """
        path = Path(path).expanduser().absolute()
        if not path.exists() and not create:
            raise StoreNotFoundError(f"no store at {path}")
        if not path.parent.is_dir():
            raise StoreNotFoundError(f"folder {path.parent} does not exist (store {path})")
        lock = OwnerLock(path)
        lock.acquire()
        conn: duckdb.DuckDBPyConnection | None = None
        try:
            try:
                conn = connect(path)
            except duckdb.Error as exc:
                raise StoreError(f"cannot open store {path}: {exc}") from None
            migrated_from = migrate(conn, path=str(path))
            resolved_root = Path(root).expanduser().resolve() if root is not None else cls._recorded_root(conn, path)
            return cls(conn, lock, path, resolved_root, migrated_from)
        except BaseException:
            if conn is not None:
                conn.close()
            lock.release()
            raise

    @staticmethod
    def _recorded_root(conn: duckdb.DuckDBPyConnection, path: Path) -> Path:
        with request_cursor(conn) as cur:
            row = cur.execute("SELECT root FROM dataset LIMIT 1").fetchone()
        if row and row[0] and Path(row[0]).is_dir():
            return Path(row[0])
        return path.parent.resolve()

    def close(self) -> None:
        """Close the connection (DuckDB checkpoints on close) and release the owner lock. Idempotent."""
        with self._lock:
            conn, self._conn = self._conn, None
            idle, self._idle = self._idle, []
            try:
                for cur in idle:
                    cur.close()
                if conn is not None:
                    conn.close()
            finally:
                self._owner_lock.release()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._conn is None

    def __enter__(self) -> Store:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Store({str(self.path)!r}, root={str(self._root)!r}{', closed' if self.closed else ''})"

    # ----------------------------------------------------------------- primitives

    @property
    def root(self) -> Path:
        """The dataset root folder (absolute)."""
        return self._root

    @contextmanager
    def cursor(self) -> Iterator[duckdb.DuckDBPyConnection]:
        """A fresh DuckDB cursor for one request, held under the store's lock; closed on exit.

        Fetch results fully inside the ``with`` block (a second ``execute`` on one cursor ends the
        previous result).
        """
        self._after_writers()
        with self._lock:
            if self._conn is None:
                raise StoreError(f"store {self.path} is closed")
            cur = request_cursor(self._conn)
            try:
                yield cur
            finally:
                cur.close()

    def _after_writers(self) -> None:
        """Let waiting transactions take the lock first (a thread that holds it goes on)."""
        if self._writers_waiting and not self._lock._is_owned():  # type: ignore[attr-defined]
            with self._turn:  # bounded: a reader is held back, never starved
                self._turn.wait_for(lambda: not self._writers_waiting, timeout=WRITER_FIRST_MAX_WAIT_S)

    @contextmanager
    def _request(self, *, write: bool = False) -> Iterator[duckdb.DuckDBPyConnection]:
        """Like :meth:`cursor`, for the store's own statements: a cursor that ends its request
        cleanly (results fetched, no open transaction) is kept for the next one, since creating one
        costs about as much as a small query. Nested requests get cursors of their own."""
        if not write:
            self._after_writers()
        with self._lock:
            if self._conn is None:
                raise StoreError(f"store {self.path} is closed")
            cur = self._idle.pop() if self._idle else request_cursor(self._conn)
            clean = False
            try:
                yield cur
                clean = True
            finally:
                if clean and self._conn is not None and len(self._idle) < 4:
                    self._idle.append(cur)
                else:
                    cur.close()

    @contextmanager
    def transaction(self) -> Iterator[duckdb.DuckDBPyConnection]:
        """A cursor inside ``BEGIN``; ``COMMIT`` on normal exit (durable), ``ROLLBACK`` on an exception.

        Do not nest transactions: a nested one runs on its own cursor and may conflict.
        """
        with self._turn:
            self._writers_waiting += 1
        try:
            self._lock.acquire()
        finally:
            with self._turn:
                self._writers_waiting -= 1
                self._turn.notify_all()
        try:
            with self._request(write=True) as cur:
                cur.execute("BEGIN TRANSACTION")
                try:
                    yield cur
                except BaseException:
                    cur.execute("ROLLBACK")
                    raise
                cur.execute("COMMIT")
        finally:
            self._lock.release()

    def checkpoint(self, *, attempts: int = 20, wait_s: float = 0.05) -> bool:
        """Write the WAL into the database file (``CHECKPOINT``); returns whether it ran.

        DuckDB refuses a checkpoint while another cursor of this process has a write transaction
        open (seen once after a large ingest). Committed data is already durable in the WAL, so after
        a few short retries the checkpoint is left to the next one (or to close) instead of failing
        the caller.
        """
        for attempt in range(attempts):
            try:
                with self.cursor() as cur:
                    cur.execute("CHECKPOINT")
                return True
            except duckdb.TransactionException:
                if attempt + 1 < attempts:
                    time.sleep(wait_s)
        return False

    def revision(self) -> int:
        """The store's annotation revision: the largest ``annotation_event.event_id``, 0 when none."""
        with self._request() as cur:
            row = cur.execute("SELECT coalesce(max(event_id), 0) FROM annotation_event").fetchone()
        return int(row[0]) if row else 0

    def info(self) -> dict[str, Any]:
        """Path, root, schema version, revision and row counts of the store."""
        with self.cursor() as cur:
            version = current_version(cur)
            row = cur.execute(
                "SELECT (SELECT count(*) FROM shard), (SELECT count(*) FROM episode), (SELECT count(*) FROM qa)"
            ).fetchone()
        assert row is not None
        return {
            "path": str(self.path),
            "root": str(self.root),
            "schema_version": version,
            "supported_schema_version": SCHEMA_VERSION,
            "revision": self.revision(),
            "shards": int(row[0]),
            "episodes": int(row[1]),
            "qa": int(row[2]),
        }

    def resolve_path(self, rel: str) -> Path:
        """Resolve a dataset-relative path inside :attr:`root`.

        Raises:
            PathEscapeError: the path is absolute or resolves outside the root (the message names it).

        A grid of a dataset written without grid files resolves to the grid composed from its frames
        (:func:`store.paths.grid_or_composed`).
        """
        return grid_or_composed(self.root, str(rel), resolve_inside(self.root, rel))

    # ----------------------------------------------------------------- ingest

    def ingest(self, *, progress: bool = False, recluster_min_rows: int = RECLUSTER_MIN_ROWS) -> IngestReport:
        """Ingest the new shards under ``root/shards`` (see :func:`store.ingest.ingest`)."""
        self._qa_rows = None
        try:
            return ingest(self, progress=progress, recluster_min_rows=recluster_min_rows)
        finally:
            self._qa_rows = None

    # ----------------------------------------------------------------- queries

    def page(self, filter: QAFilter | None = None, after_qa_id: str | None = None, limit: int = 50, *,
             fields: str = "full") -> Page:
        """One keyset page of QA rows matching ``filter``, ordered by qa_id.

        Args:
            filter: the filter (None matches everything).
            after_qa_id: the previous page's ``next_after`` (None for the first page).
            limit: rows per page.
            fields: ``"full"``: every column of a QA row (as :meth:`qa` returns it);
                ``"summary"``: the columns a results list shows (id, episode, task, seed, sub-task,
                effective label / failure type / mode, keyframe, grid path, review status and
                revision), about a third cheaper to fetch.

        Returns:
            The rows (dicts with effective label / failure_type / explanation, the generator's
            ``original_*`` values, review_status, label_revision; split_* and prediction_* columns
            when the filter names a split or a prediction run) and the next cursor.

        Raises:
            FilterError: a bad limit, filter value or ``fields``.
        """
        with self._request() as cur:
            return queries.page(cur, filter or QAFilter(), after_qa_id=after_qa_id, limit=limit,
                                total_rows=self._qa_count(cur), fields=fields)

    def _qa_count(self, cur: duckdb.DuckDBPyConnection) -> int:
        """Rows of qa, cached between ingests (only sizes page windows: a stale value costs speed only)."""
        if self._qa_rows is None:
            self._qa_rows = int(cur.execute("SELECT count(*) FROM qa").fetchall()[0][0])
        return self._qa_rows

    def facets(self, filter: QAFilter | None = None) -> dict[str, Any]:
        """Counts per task, failure type, mode, keyframe, label, review status, split part, correctness.

        See :func:`store.queries.facets` for the shape.
        """
        with self._request() as cur:
            return queries.facets(cur, filter or QAFilter())

    def qa(self, qa_id: str) -> dict[str, Any] | None:
        """One QA row (same columns as a page row), or None when unknown."""
        where, params = point_condition(qa_id)
        with self._request() as cur:
            rows = queries.fetch_dicts(cur, f"SELECT {queries.ROW_COLUMNS} FROM qa q WHERE {where}", params)
        return rows[0] if rows else None

    def predictions(self, qa_id: str) -> list[dict[str, Any]]:
        """The predictions of every run for one QA pair, with the run's name and model."""
        with self.cursor() as cur:
            return queries.fetch_dicts(
                cur,
                "SELECT p.*, r.name AS run_name, r.model, r.created_at AS run_created_at FROM prediction p "
                "LEFT JOIN prediction_run r USING (run_id) WHERE p.qa_id = ? ORDER BY r.created_at, p.run_id",
                [qa_id],
            )

    def next_unreviewed(self, filter: QAFilter | None = None, after: str | None = None) -> dict[str, Any] | None:
        """The first unreviewed QA matching ``filter`` with qa_id after ``after``, wrapping around.

        Returns:
            The QA row, or None when no unreviewed QA matches.
        """
        flt = (filter or QAFilter()).replace(review_status="unreviewed")
        with self._request() as cur:
            total = self._qa_count(cur)
            found = queries.page(cur, flt, after_qa_id=after, limit=1, total_rows=total)
            if not found.rows and after is not None:
                found = queries.page(cur, flt, after_qa_id=None, limit=1, total_rows=total)
        return found.rows[0] if found.rows else None

    def episode(self, episode_id: str) -> dict[str, Any] | None:
        """One episode row, or None when unknown."""
        with self._request() as cur:
            rows = queries.fetch_dicts(cur, "SELECT * FROM episode WHERE episode_id = ?", [episode_id])
        return rows[0] if rows else None

    def episode_detail(self, episode_id: str) -> EpisodeDetail | None:
        """Episode row, keyframes, QA pairs, trajectory and object poses, image paths; None if unknown.

        Trajectory and object poses are read from the shard's Parquet by episode id; every path is
        resolved inside :attr:`root` and a path escaping it is refused (see ``problems``).
        """
        with self._request() as cur:
            episodes = queries.fetch_dicts(cur, "SELECT * FROM episode WHERE episode_id = ?", [episode_id])
            if not episodes:
                return None
            keyframes = queries.fetch_dicts(cur, "SELECT * FROM keyframe WHERE episode_id = ? ORDER BY k", [episode_id])
            qa_rows = queries.fetch_dicts(
                cur,
                f"SELECT {queries.ROW_COLUMNS} FROM qa q WHERE q.episode_id = ? ORDER BY q.subtask",
                [episode_id],
            )
            shard = cur.execute("SELECT path FROM shard WHERE shard_id = ?", [episodes[0]["shard_id"]]).fetchone()
        # Parquet and image files are read outside the lock: they need no connection.
        return build_detail(
            episode=episodes[0],
            keyframes=keyframes,
            qa=qa_rows,
            shard_rel=shard[0] if shard else None,
            resolve=self.resolve_path,
        )

    def items(self, filter: QAFilter | None = None, *, split: str | None = None,
              part: str | tuple[str, ...] | None = None, include_rejected: bool = False,
              batch_size: int = 10_000) -> Iterator[_items.QAItem]:
        """The curated QA pairs matching ``filter`` as :class:`store.items.QAItem` records, in qa_id order.

        Args:
            filter: a browse filter (None: every pair).
            split: a split name (its latest version unless the filter names ``split_version``);
                the items then carry ``split`` and ``part``.
            part: ``"train"``, ``"val"`` or ``"test"`` (or several); needs ``split``.
            include_rejected: keep rejected pairs (left out by default, as in exports).
            batch_size: rows fetched per keyset batch (each under the store's lock).

        Returns:
            An iterator of items with effective values and an absolute ``image_path`` resolved
            inside the dataset root (None when the stored path escapes it).

        Raises:
            StoreError: ``part`` without ``split``.
        """
        return _items.iter_items(self, filter, split=split, part=part, include_rejected=include_rejected,
                                 batch_size=batch_size)

    def items_to_arrow(self, filter: QAFilter | None = None, *, split: str | None = None,
                       part: str | tuple[str, ...] | None = None, include_rejected: bool = False) -> pa.Table:
        """The items of :meth:`items` as one Arrow table (:data:`store.items.ITEM_SCHEMA`, no image_path)."""
        with self.cursor() as cur:
            return _items.items_table(cur, filter, split=split, part=part, include_rejected=include_rejected)

    def items_to_pandas(self, filter: QAFilter | None = None, *, split: str | None = None,
                        part: str | tuple[str, ...] | None = None, include_rejected: bool = False) -> pd.DataFrame:
        """The items of :meth:`items` as a pandas DataFrame (the QAItem fields as columns; needs pandas)."""
        return _items.items_to_pandas(self, filter, split=split, part=part, include_rejected=include_rejected)

    def stats(self) -> dict[str, Any]:
        """Dataset statistics; what ``failatlas stats --json`` prints (see :func:`store.queries.stats`)."""
        with self._request() as cur:
            return queries.stats(cur)

    def prediction_runs(self) -> list[dict[str, Any]]:
        """All prediction runs, newest first, with their prediction counts."""
        with self.cursor() as cur:
            return queries.fetch_dicts(
                cur,
                "SELECT r.*, (SELECT count(*) FROM prediction p WHERE p.run_id = r.run_id) AS predictions "
                "FROM prediction_run r ORDER BY r.created_at DESC NULLS LAST, r.run_id",
            )

    def splits(self) -> list[dict[str, Any]]:
        """All split versions, newest first."""
        with self.cursor() as cur:
            return queries.fetch_dicts(cur, "SELECT * FROM split ORDER BY name, version DESC")

    def sql(self, query: str, params: Sequence[Any] | None = None) -> SqlResult:
        """Run one read-only statement (SELECT / WITH / FROM / DESCRIBE / SHOW / SUMMARIZE / EXPLAIN SELECT).

        The query is checked first (:func:`store.console.check_query`): it may read the store's
        tables and views, and files inside :attr:`root` only; it cannot write anything, attach,
        load, set or run other SQL text. It then runs inside a READ ONLY transaction that is
        rolled back, so nothing it does can persist.

        Raises:
            ReadOnlyQueryError: more than one statement, or one that could write or read outside the root.
            duckdb.Error: the query itself failed.
        """
        with self.cursor() as cur:
            check_query(cur, query, root=self.root)
            cur.execute("BEGIN TRANSACTION READ ONLY")
            try:
                cur.execute(query, list(params or []))
                columns = [d[0] for d in cur.description or []]
                rows = cur.fetchall()
            finally:
                cur.execute("ROLLBACK")
        return SqlResult(columns=columns, rows=rows)

    # ----------------------------------------------------------------- predictions (store/pred_store.py)

    def create_prediction_run(
        self, name: str, *, predictor: str, model: str | None = None, settings: dict[str, Any] | None = None
    ) -> pred_store.RunInfo:
        """Create (or update) the prediction run ``name``; see :func:`store.pred_store.create_run`."""
        return pred_store.create_run(self, name, predictor=predictor, model=model, settings=settings)

    def prediction_run(self, name_or_id: str) -> pred_store.RunInfo | None:
        """The prediction run with this name or id, or None."""
        return pred_store.get_run(self, name_or_id)

    def add_predictions(
        self, run_id: str, records: Iterable[pred_store.PredictionRecord], *, batch_size: int = pred_store.DEFAULT_BATCH
    ) -> int:
        """Store predictions in bulk, one transaction per batch, idempotent per (run, qa_id)."""
        return pred_store.add_predictions(self, run_id, records, batch_size=batch_size)

    def save_prediction_scores(self, run_id: str, scores: dict[str, dict[str, float | None]]) -> int:
        """Store per-item scores ``{metric: {qa_id: value}}`` of a run; see :func:`store.pred_store.save_scores`."""
        return pred_store.save_scores(self, run_id, scores)

    def save_metrics(
        self, run_id: str, rows: Sequence[pred_store.MetricRow], *, settings: dict[str, Any] | None = None
    ) -> int:
        """Replace the metric aggregates of a run."""
        return pred_store.save_metrics(self, run_id, rows, settings=settings)

    def metrics(self, run_id: str) -> list[pred_store.MetricRow]:
        """The stored metric aggregates of a run."""
        return pred_store.metric_rows(self, run_id)

    def prediction_frame(self, run_id: str) -> Any:
        """The predictions of a run as a pandas DataFrame (qa_id, text, label, failure_type, correct)."""
        return pred_store.predictions_table(self, run_id).to_pandas()

    def score_frame(self, run_id: str) -> Any:
        """The per-item scores of a run as a pandas DataFrame: qa_id and one column per metric."""
        return pred_store.scores_table(self, run_id).to_pandas()

    def qa_predictions(self, qa_id: str) -> list[dict[str, Any]]:
        """Every run's prediction for one QA pair, each with a ``scores`` dict {metric: value}."""
        return pred_store.qa_scores(self, qa_id)
