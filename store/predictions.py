"""The write side of predictions: runs, predictions, per-item scores and metric aggregates.

A *run* is one predictor applied to a set of QA pairs. Its ``run_id`` is a digest of its name, so
predicting again under the same name adds to (and replaces per QA pair in) the same run: adding a
prediction is idempotent per ``(run_id, qa_id)``. Predictions arrive in bulk, one transaction per
batch, through an Arrow table (``executemany`` manages ~1k rows/s, an Arrow insert ~300k rows/s).

Tables (see :mod:`store.schema`, migration 5): ``prediction_run`` (run_id, name, model, created_at,
settings JSON, predictor), ``prediction`` (run_id, qa_id, text, label, correct, failure_type),
``prediction_score`` (run_id, qa_id, metric, value) and ``metric`` (run_id, metric, scope_kind,
scope_value, value, settings JSON, n).

Every function takes a cursor factory (:meth:`store.Store.cursor` / :meth:`store.Store.transaction`
through the small :class:`CursorSource` protocol), so the Store facade stays thin.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass
from datetime import datetime
from typing import Any, Protocol

import duckdb
import pyarrow as pa

from store.effective import effective_sql
from store.errors import StoreError
from store.queries import fetch_dicts

__all__ = [
    "MetricRow",
    "PredictionError",
    "PredictionRecord",
    "RunInfo",
    "add_predictions",
    "create_run",
    "get_run",
    "metric_rows",
    "predictions_table",
    "run_id_for",
    "save_metrics",
    "save_scores",
    "scores_table",
]

DEFAULT_BATCH = 5000  # predictions per transaction
LABELS = ("yes", "no")


class PredictionError(StoreError, ValueError):
    """A prediction run or prediction that cannot be stored (unknown run, bad label, bad score)."""


class CursorSource(Protocol):
    """What these functions need from the Store: per-request cursors and transactions."""

    def cursor(self) -> AbstractContextManager[duckdb.DuckDBPyConnection]: ...

    def transaction(self) -> AbstractContextManager[duckdb.DuckDBPyConnection]: ...


@dataclass(frozen=True)
class PredictionRecord:
    """One predictor answer for one QA pair."""

    qa_id: str  # the QA pair answered
    text: str  # the answer text as the predictor gave it
    label: str | None  # parsed "yes" / "no"; None when the text has neither
    failure_type: str | None = None  # parsed failure type; None when the text names none


@dataclass(frozen=True)
class RunInfo:
    """A prediction run as stored."""

    run_id: str  # digest of the name (see :func:`run_id_for`)
    name: str  # the user's name for the run
    predictor: str | None  # predictor spec, e.g. "jsonl:answers.jsonl" or "baseline:model.pt"
    model: str | None  # model identity (checkpoint path and digest, endpoint model name, ...)
    created_at: datetime | None  # when the run was (last) created
    settings: dict[str, Any]  # predictor settings (JSON)


@dataclass(frozen=True)
class MetricRow:
    """One aggregate of one metric over a scope (``overall``, a failure type, a task, a split part)."""

    metric: str  # "binary", "rouge_l", "rouge_l_plain", "cosine", "failure_type_acc", "judge", ...
    scope_kind: str  # "overall", "failure_type", "task", "split_part", "failure_mode"
    scope_value: str  # "all" for overall, else the type / task / part name
    value: float | None  # the mean (None when no item has a score)
    n: int  # items with a score in the scope


def run_id_for(name: str) -> str:
    """The run id of a run name: the first 16 hex digits of its md5 (stable across machines)."""
    return hashlib.md5(name.encode("utf-8")).hexdigest()[:16]


def _run_from_row(row: Mapping[str, Any]) -> RunInfo:
    settings = row.get("settings")
    return RunInfo(
        run_id=row["run_id"],
        name=row["name"],
        predictor=row.get("predictor"),
        model=row.get("model"),
        created_at=row.get("created_at"),
        settings=json.loads(settings) if settings else {},
    )


def create_run(
    source: CursorSource,
    name: str,
    *,
    predictor: str,
    model: str | None = None,
    settings: Mapping[str, Any] | None = None,
    now: datetime | None = None,
) -> RunInfo:
    """Create the run ``name``, or update the predictor, model and settings of an existing one.

    Args:
        source: the store.
        name: the run's name (non-empty).
        predictor: the predictor spec.
        model: the model identity.
        settings: JSON-serialisable predictor settings.
        now: the creation time (default: now, UTC, naive).

    Returns:
        The stored run.

    Raises:
        PredictionError: an empty name, or settings that are not JSON-serialisable.
    """
    if not name or not name.strip():
        raise PredictionError("a prediction run needs a non-empty name")
    try:
        settings_json = json.dumps(dict(settings or {}), sort_keys=True, default=str)
    except (TypeError, ValueError) as exc:
        raise PredictionError(f"run {name!r}: settings are not JSON-serialisable: {exc}") from None
    run_id = run_id_for(name)
    created = now or datetime.now().replace(microsecond=0)
    with source.transaction() as cur:
        cur.execute("DELETE FROM prediction_run WHERE run_id = ?", [run_id])
        cur.execute(
            "INSERT INTO prediction_run (run_id, name, model, created_at, settings, predictor) VALUES (?, ?, ?, ?, ?, ?)",
            [run_id, name, model, created, settings_json, predictor],
        )
    run = get_run(source, name)
    assert run is not None
    return run


def get_run(source: CursorSource, name_or_id: str) -> RunInfo | None:
    """The run with this name (or run id), or None."""
    with source.cursor() as cur:
        rows = fetch_dicts(
            cur,
            "SELECT * FROM prediction_run WHERE name = ? OR run_id = ? ORDER BY (name = ?) DESC LIMIT 1",
            [name_or_id, name_or_id, name_or_id],
        )
    return _run_from_row(rows[0]) if rows else None


def _require_run(source: CursorSource, run_id: str) -> None:
    with source.cursor() as cur:
        row = cur.execute("SELECT count(*) FROM prediction_run WHERE run_id = ?", [run_id]).fetchone()
    if not row or not row[0]:
        raise PredictionError(f"no prediction run with id {run_id!r}; create it first (create_run)")


def _batches(items: Iterable[Any], size: int) -> Iterator[list[Any]]:
    batch: list[Any] = []
    for item in items:
        batch.append(item)
        if len(batch) >= size:
            yield batch
            batch = []
    if batch:
        yield batch


def add_predictions(
    source: CursorSource, run_id: str, predictions: Iterable[PredictionRecord], *, batch_size: int = DEFAULT_BATCH
) -> int:
    """Store predictions of a run, one transaction per batch; a (run, qa_id) already there is replaced.

    ``correct`` is set from the QA pair's effective label (NULL when the prediction has no label
    or the QA id is unknown to the store).

    Args:
        source: the store.
        run_id: an existing run's id.
        predictions: the predictions (a later duplicate qa_id within the input wins).
        batch_size: predictions per transaction.

    Returns:
        The number of predictions stored.

    Raises:
        PredictionError: the run does not exist, or a label is not "yes" / "no" / None.
    """
    _require_run(source, run_id)
    total = 0
    for batch in _batches(predictions, batch_size):
        latest: dict[str, PredictionRecord] = {}
        for p in batch:
            if p.label is not None and p.label not in LABELS:
                raise PredictionError(f"prediction for {p.qa_id}: label must be yes/no/None, got {p.label!r}")
            latest[str(p.qa_id)] = p
        table = pa.table(
            {
                "qa_id": pa.array(list(latest), pa.string()),
                "text": pa.array([p.text for p in latest.values()], pa.string()),
                "label": pa.array([p.label for p in latest.values()], pa.string()),
                "failure_type": pa.array([p.failure_type for p in latest.values()], pa.string()),
            }
        )
        with source.transaction() as cur:
            cur.register("incoming_predictions", table)
            try:
                cur.execute(
                    "DELETE FROM prediction WHERE run_id = ? AND qa_id IN (SELECT qa_id FROM incoming_predictions)",
                    [run_id],
                )
                cur.execute(
                    "INSERT INTO prediction (run_id, qa_id, text, label, correct, failure_type) "
                    f"SELECT ?, b.qa_id, b.text, b.label, CASE WHEN b.label IS NULL OR q.qa_id IS NULL THEN NULL "
                    f"ELSE b.label = {effective_sql('q').label} END, b.failure_type FROM incoming_predictions b "
                    "LEFT JOIN qa q ON q.qa_id = b.qa_id",
                    [run_id],
                )
            finally:
                cur.unregister("incoming_predictions")
        total += len(latest)
    return total


def save_scores(source: CursorSource, run_id: str, scores: Mapping[str, Mapping[str, float | None]]) -> int:
    """Store per-item scores of a run, replacing the run's earlier values of the same metrics.

    Also updates ``prediction.correct`` from the ``binary`` scores when they are given, so the
    browser's correct/incorrect facet follows the latest evaluation (labels may have been corrected).

    Args:
        source: the store.
        run_id: the run.
        scores: metric name -> {qa_id: value}; a None value (no score) is not stored.

    Returns:
        The number of (qa, metric) values stored.
    """
    _require_run(source, run_id)
    qa_ids: list[str] = []
    metrics: list[str] = []
    values: list[float] = []
    for metric, per_item in scores.items():
        for qa_id, value in per_item.items():
            if value is None:
                continue
            value = float(value)
            if math.isnan(value):
                continue
            qa_ids.append(qa_id)
            metrics.append(metric)
            values.append(value)
    table = pa.table({"qa_id": qa_ids, "metric": metrics, "value": pa.array(values, pa.float64())})
    names = list(scores)
    with source.transaction() as cur:
        if names:
            cur.execute(
                f"DELETE FROM prediction_score WHERE run_id = ? AND metric IN ({', '.join('?' for _ in names)})",
                [run_id, *names],
            )
        cur.register("incoming_scores", table)
        try:
            cur.execute(
                "INSERT INTO prediction_score SELECT ?, qa_id, metric, value FROM incoming_scores", [run_id]
            )
            if "binary" in scores:
                cur.execute(
                    "UPDATE prediction p SET correct = (s.value >= 0.5) FROM incoming_scores s "
                    "WHERE p.run_id = ? AND p.qa_id = s.qa_id AND s.metric = 'binary'",
                    [run_id],
                )
        finally:
            cur.unregister("incoming_scores")
    return len(values)


def save_metrics(
    source: CursorSource, run_id: str, rows: Sequence[MetricRow], *, settings: Mapping[str, Any] | None = None
) -> int:
    """Replace the metric aggregates of a run (one transaction).

    Args:
        source: the store.
        run_id: the run.
        rows: the aggregates.
        settings: the evaluation settings (parser, stemmer, embedder, judge), stored with every row.

    Returns:
        The number of rows stored.
    """
    _require_run(source, run_id)
    settings_json = json.dumps(dict(settings or {}), sort_keys=True, default=str)
    with source.transaction() as cur:
        cur.execute("DELETE FROM metric WHERE run_id = ?", [run_id])
        if rows:
            cur.executemany(
                "INSERT INTO metric (run_id, metric, scope_kind, scope_value, value, settings, n) VALUES (?, ?, ?, ?, ?, ?, ?)",
                [[run_id, r.metric, r.scope_kind, r.scope_value, r.value, settings_json, r.n] for r in rows],
            )
    return len(rows)


def metric_rows(source: CursorSource, run_id: str) -> list[MetricRow]:
    """The stored aggregates of a run, ordered by scope kind, scope value and metric."""
    with source.cursor() as cur:
        rows = cur.execute(
            "SELECT metric, scope_kind, scope_value, value, coalesce(n, 0) FROM metric WHERE run_id = ? "
            "ORDER BY scope_kind, scope_value, metric",
            [run_id],
        ).fetchall()
    return [MetricRow(m, k, v, None if x is None else float(x), int(n)) for m, k, v, x, n in rows]


def predictions_table(source: CursorSource, run_id: str) -> pa.Table:
    """The predictions of a run as an Arrow table (qa_id, text, label, failure_type, correct), by qa_id."""
    with source.cursor() as cur:
        return cur.sql(
            "SELECT qa_id, text, label, failure_type, correct FROM prediction WHERE run_id = ? ORDER BY qa_id",
            params=[run_id],
        ).to_arrow_table()


def scores_table(source: CursorSource, run_id: str, *, wide: bool = True) -> pa.Table:
    """The per-item scores of a run: one row per qa_id and a column per metric (or long: qa_id, metric, value)."""
    with source.cursor() as cur:
        if not wide:
            return cur.sql(
                "SELECT qa_id, metric, value FROM prediction_score WHERE run_id = ? ORDER BY qa_id, metric",
                params=[run_id],
            ).to_arrow_table()
        names = [r[0] for r in cur.execute(
            "SELECT DISTINCT metric FROM prediction_score WHERE run_id = ? ORDER BY metric", [run_id]
        ).fetchall()]
        if not names:
            return pa.table({"qa_id": pa.array([], pa.string())})
        cols = ", ".join(
            f"max(value) FILTER (WHERE metric = ?) AS \"{n.replace(chr(34), '')}\"" for n in names
        )
        return cur.sql(
            f"SELECT qa_id, {cols} FROM prediction_score WHERE run_id = ? GROUP BY qa_id ORDER BY qa_id",
            params=[*names, run_id],
        ).to_arrow_table()


def qa_scores(source: CursorSource, qa_id: str) -> list[dict[str, Any]]:
    """Every run's prediction and scores for one QA pair: dicts with run fields, text, label, scores."""
    with source.cursor() as cur:
        preds = fetch_dicts(
            cur,
            "SELECT p.run_id, r.name AS run_name, r.predictor, r.model, p.text, p.label, p.failure_type, p.correct "
            "FROM prediction p LEFT JOIN prediction_run r USING (run_id) WHERE p.qa_id = ? "
            "ORDER BY r.created_at, p.run_id",
            [qa_id],
        )
        scores = cur.execute(
            "SELECT run_id, metric, value FROM prediction_score WHERE qa_id = ?", [qa_id]
        ).fetchall()
    by_run: dict[str, dict[str, float]] = {}
    for run_id, metric, value in scores:
        by_run.setdefault(run_id, {})[metric] = value
    for p in preds:
        p["scores"] = by_run.get(p["run_id"], {})
    return preds
