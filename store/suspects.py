"""Suspect labels and embeddings as stored: runs, per-pair scores and reasons, and the similarity search.

A *suspects run* ranks every included QA pair by how likely its current label is wrong
(:mod:`evaluation.suspects` computes the scores). Its ``run_id`` is a digest of its name, and the
default name is ``suspects-f{folds}-s{seed}``, so running again with the same folds and seed
replaces the run instead of adding one: a run is idempotent per ``(seed, folds)``.

Tables (migration 11, :mod:`store.schema`): ``suspect_run`` (run_id, name, folds, seed,
created_at, pairs, seconds, settings JSON), ``suspect_score`` (run_id, qa_id, rank, score, signals
JSON, reasons JSON), ``grid_embedding`` (qa_id, text_key, question_key, vec FLOAT[64]) and
``text_embedding`` (text_key, vec FLOAT[384]): one text row per distinct explanation, since
template answers repeat, which keeps the text search to the distinct texts.

Similarity is searched in DuckDB with ``array_cosine_similarity`` over the fixed-size arrays.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass
from datetime import datetime
from typing import Any, Protocol

import duckdb
import numpy as np
import pyarrow as pa

from store.effective import effective_sql
from store.errors import StoreError
from store.schema import GRID_EMBEDDING_DIM, TEXT_EMBEDDING_DIM

__all__ = [
    "GRID_EMBEDDING_DIM",
    "TEXT_EMBEDDING_DIM",
    "Neighbour",
    "SuspectError",
    "SuspectRow",
    "SuspectRunInfo",
    "default_run_name",
    "get_suspect_run",
    "latest_suspect_run",
    "neighbours",
    "save_embeddings",
    "save_suspect_run",
    "suspect_ids",
    "suspect_rows",
    "suspect_run_id",
    "text_key",
]

SIMILAR_BY = ("grid", "text")


class SuspectError(StoreError, ValueError):
    """A suspects run or similarity search that cannot be done (unknown run or pair, no embeddings)."""


class CursorSource(Protocol):
    """What these functions need from the Store: per-request cursors and transactions."""

    def cursor(self) -> AbstractContextManager[duckdb.DuckDBPyConnection]: ...

    def transaction(self) -> AbstractContextManager[duckdb.DuckDBPyConnection]: ...


@dataclass(frozen=True)
class SuspectRow:
    """One scored QA pair of a suspects run."""

    qa_id: str
    rank: int  # 1 = most suspect
    score: float  # combined score in [0, 1]
    signals: dict[str, float]  # signal -> its score for this pair
    reasons: tuple[str, ...]  # "signal: why", strongest first


@dataclass(frozen=True)
class SuspectRunInfo:
    """A suspects run as stored."""

    run_id: str
    name: str
    folds: int
    seed: int
    created_at: datetime | None
    pairs: int
    seconds: float | None
    settings: dict[str, Any]


@dataclass(frozen=True)
class Neighbour:
    """One pair found by a similarity search."""

    qa_id: str
    similarity: float  # cosine similarity in [-1, 1]
    label: str
    failure_type: str
    question: str
    explanation: str
    task: str
    subtask: int


def default_run_name(folds: int, seed: int) -> str:
    """The name a suspects run gets when given none: one run per (folds, seed)."""
    return f"suspects-f{folds}-s{seed}"


def suspect_run_id(name: str) -> str:
    """The run id of a suspects run name: the first 16 hex digits of its md5."""
    return hashlib.md5(("suspects:" + name).encode("utf-8")).hexdigest()[:16]


def text_key(text: str) -> str:
    """The key of a text in ``text_embedding`` (md5 hex)."""
    return hashlib.md5(text.encode("utf-8")).hexdigest()


def _run_from_row(row: Sequence[Any]) -> SuspectRunInfo:
    run_id, name, folds, seed, created_at, pairs, seconds, settings = row
    return SuspectRunInfo(run_id=run_id, name=name, folds=int(folds), seed=int(seed), created_at=created_at,
                          pairs=int(pairs), seconds=seconds, settings=json.loads(settings) if settings else {})


_RUN_COLUMNS = "run_id, name, folds, seed, created_at, pairs, seconds, settings"


def save_suspect_run(source: CursorSource, name: str, *, folds: int, seed: int, rows: Sequence[SuspectRow],
                     settings: Mapping[str, Any] | None = None, seconds: float | None = None,
                     now: datetime | None = None) -> SuspectRunInfo:
    """Store a suspects run, replacing the run of the same name and all its scores (one transaction).

    Raises:
        SuspectError: an empty name, or settings that are not JSON-serialisable.
    """
    if not name or not name.strip():
        raise SuspectError("a suspects run needs a non-empty name (--name)")
    try:
        settings_json = json.dumps(dict(settings or {}), sort_keys=True, default=str)
    except (TypeError, ValueError) as exc:
        raise SuspectError(f"suspects run {name!r}: settings are not JSON-serialisable: {exc}") from None
    run_id = suspect_run_id(name)
    created = now or datetime.now().replace(microsecond=0)
    table = pa.table({
        "run_id": pa.array([run_id] * len(rows), pa.string()),
        "qa_id": pa.array([r.qa_id for r in rows], pa.string()),
        "rank": pa.array([r.rank for r in rows], pa.int32()),
        "score": pa.array([float(r.score) for r in rows], pa.float64()),
        "signals": pa.array([json.dumps(r.signals, sort_keys=True) for r in rows], pa.string()),
        "reasons": pa.array([json.dumps(list(r.reasons)) for r in rows], pa.string()),
    })
    with source.transaction() as cur:
        cur.execute("DELETE FROM suspect_score WHERE run_id = ?", [run_id])
        cur.execute("DELETE FROM suspect_run WHERE run_id = ?", [run_id])
        cur.execute(f"INSERT INTO suspect_run ({_RUN_COLUMNS}) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                    [run_id, name, folds, seed, created, len(rows), seconds, settings_json])
        cur.register("_new_suspects", table)
        try:
            cur.execute("INSERT INTO suspect_score SELECT run_id, qa_id, rank, score, signals, reasons FROM _new_suspects")
        finally:
            cur.unregister("_new_suspects")
    info = get_suspect_run(source, name)
    assert info is not None
    return info


def get_suspect_run(source: CursorSource, name_or_id: str) -> SuspectRunInfo | None:
    """The suspects run with this name or run id, or None."""
    with source.cursor() as cur:
        row = cur.execute(f"SELECT {_RUN_COLUMNS} FROM suspect_run WHERE name = ? OR run_id = ? "
                          "ORDER BY (name = ?) DESC LIMIT 1", [name_or_id, name_or_id, name_or_id]).fetchone()
    return _run_from_row(row) if row else None


def latest_suspect_run(source: CursorSource) -> SuspectRunInfo | None:
    """The most recently created suspects run, or None when there is none."""
    with source.cursor() as cur:
        row = cur.execute(f"SELECT {_RUN_COLUMNS} FROM suspect_run ORDER BY created_at DESC, name LIMIT 1").fetchone()
    return _run_from_row(row) if row else None


def _resolve_run(source: CursorSource, run: str | None) -> SuspectRunInfo:
    info = latest_suspect_run(source) if run is None else get_suspect_run(source, run)
    if info is None:
        raise SuspectError("no suspects run in this store; run `failatlas suspects ROOT` first" if run is None
                           else f"no suspects run named {run!r}; run `failatlas suspects ROOT --name {run}` first")
    return info


def suspect_rows(source: CursorSource, *, run: str | None = None, limit: int | None = None, offset: int = 0,
                 qa_ids: Sequence[str] | None = None) -> list[SuspectRow]:
    """Scored pairs of a run (default: the latest), most suspect first.

    Raises:
        SuspectError: no such run.
    """
    info = _resolve_run(source, run)
    sql = "SELECT qa_id, rank, score, signals, reasons FROM suspect_score WHERE run_id = ?"
    params: list[Any] = [info.run_id]
    if qa_ids is not None:
        sql += " AND list_contains(?, qa_id)"
        params.append(list(qa_ids))
    sql += " ORDER BY rank"
    if limit is not None:
        sql += " LIMIT ? OFFSET ?"
        params += [int(limit), int(offset)]
    with source.cursor() as cur:
        rows = cur.execute(sql, params).fetchall()
    return [SuspectRow(q, int(r), float(s), json.loads(sig), tuple(json.loads(rs))) for q, r, s, sig, rs in rows]


def suspect_ids(source: CursorSource, top_n: int, *, run: str | None = None) -> list[str]:
    """The ``top_n`` most suspect QA ids of a run (default: the latest).

    Raises:
        SuspectError: no such run, or a negative ``top_n``.
    """
    if top_n < 0:
        raise SuspectError(f"--exclude-suspects needs a count of 0 or more, got {top_n}")
    return [r.qa_id for r in suspect_rows(source, run=run, limit=top_n)]


def save_embeddings(source: CursorSource, *, qa_ids: Sequence[str], grid: np.ndarray, text_keys: Sequence[str],
                    question_keys: Sequence[str], texts: Mapping[str, np.ndarray], grid_model: str, text_model: str,
                    now: datetime | None = None) -> None:
    """Replace the stored embeddings: a grid vector per pair, a text vector per distinct text.

    Raises:
        SuspectError: vectors of the wrong size.
    """
    if grid.shape != (len(qa_ids), GRID_EMBEDDING_DIM):
        raise SuspectError(f"grid embeddings of shape {grid.shape}; expected ({len(qa_ids)}, {GRID_EMBEDDING_DIM})")
    keys = list(texts)
    text_mat = np.stack([texts[k] for k in keys]).astype(np.float32) if keys else np.zeros((0, TEXT_EMBEDDING_DIM),
                                                                                           np.float32)
    if text_mat.shape[1] != TEXT_EMBEDDING_DIM:
        raise SuspectError(f"text embeddings of {text_mat.shape[1]} floats; expected {TEXT_EMBEDDING_DIM}")
    grid_table = pa.table({
        "qa_id": pa.array(list(qa_ids), pa.string()),
        "text_key": pa.array(list(text_keys), pa.string()),
        "question_key": pa.array(list(question_keys), pa.string()),
        "vec": pa.FixedSizeListArray.from_arrays(pa.array(grid.astype(np.float32).ravel(), pa.float32()),
                                                 GRID_EMBEDDING_DIM),
    })
    text_table = pa.table({
        "text_key": pa.array(keys, pa.string()),
        "vec": pa.FixedSizeListArray.from_arrays(pa.array(text_mat.ravel(), pa.float32()), TEXT_EMBEDDING_DIM),
    })
    created = now or datetime.now().replace(microsecond=0)
    with source.transaction() as cur:
        cur.execute("DELETE FROM grid_embedding")
        cur.execute("DELETE FROM text_embedding")
        cur.register("_grid_emb", grid_table)
        cur.register("_text_emb", text_table)
        try:
            cur.execute(f"INSERT INTO grid_embedding SELECT qa_id, text_key, question_key, "
                        f"vec::FLOAT[{GRID_EMBEDDING_DIM}] FROM _grid_emb")
            cur.execute(f"INSERT INTO text_embedding SELECT text_key, vec::FLOAT[{TEXT_EMBEDDING_DIM}] FROM _text_emb")
        finally:
            cur.unregister("_grid_emb")
            cur.unregister("_text_emb")
        cur.execute("DELETE FROM embedding_info")
        cur.execute("INSERT INTO embedding_info VALUES ('grid', ?, ?, '{}'), ('text', ?, ?, '{}')",
                    [grid_model, created, text_model, created])


_EFF = effective_sql("q")


def neighbours(source: CursorSource, qa_id: str, *, by: str = "grid", k: int = 10,
               text_vector: np.ndarray | None = None) -> list[Neighbour]:
    """The ``k`` pairs nearest to ``qa_id`` by grid or by explanation, nearest first (the pair itself left out).

    By grid, pairs of equal grid similarity (to 4 decimals) are ordered by the similarity of their
    explanations, so a pair's exact duplicate (same cells, same answer) comes first. By text, the
    distinct explanations are searched first and their pairs then ordered by grid similarity.

    Args:
        source: the store.
        qa_id: the pair to search from.
        by: ``grid`` or ``text``.
        k: how many pairs.
        text_vector: the embedding of ``qa_id``'s explanation when it has none stored (edited after the run).

    Raises:
        SuspectError: an unknown ``by``, an unknown pair, or no embeddings (run ``failatlas suspects``).
    """
    if by not in SIMILAR_BY:
        raise SuspectError(f"unknown similarity {by!r}; expected one of {', '.join(SIMILAR_BY)}")
    with source.cursor() as cur:
        own = cur.execute("SELECT g.vec, g.text_key, t.vec FROM grid_embedding g LEFT JOIN text_embedding t "
                          "USING (text_key) WHERE g.qa_id = ?", [qa_id]).fetchone()
        if own is None:
            known = cur.execute("SELECT count(*) FROM qa WHERE qa_id = ?", [qa_id]).fetchone()
            if not known or not known[0]:
                raise SuspectError(f"no QA pair {qa_id!r} in this store")
            raise SuspectError(f"QA {qa_id} has no stored embedding; run `failatlas suspects ROOT` to embed the "
                               "dataset (pairs ingested since the last run have none)")
        grid_vec, _, own_text = own
        tvec = list(map(float, text_vector)) if text_vector is not None else own_text
        cols = (f"q.qa_id, {{sim}} AS sim, {_EFF.label}, coalesce({_EFF.failure_type}, 'none'), q.question, "
                f"{_EFF.explanation}, q.task, q.subtask")
        if by == "grid":
            text_sim = (f"coalesce(array_cosine_similarity(t.vec, ?::FLOAT[{TEXT_EMBEDDING_DIM}]), 0)"
                        if tvec is not None else "0")
            sql = (f"WITH near AS (SELECT qa_id, text_key, array_cosine_similarity(vec, ?::FLOAT[{GRID_EMBEDDING_DIM}]) "
                   f"AS sim FROM grid_embedding WHERE qa_id <> ? ORDER BY round(sim, 4) DESC LIMIT ?) "
                   f"SELECT {cols.format(sim='n.sim')}, {text_sim} AS tsim FROM near n "
                   f"JOIN qa q USING (qa_id) LEFT JOIN text_embedding t ON t.text_key = n.text_key "
                   "ORDER BY round(n.sim, 4) DESC, tsim DESC, q.qa_id LIMIT ?")
            # Ties at the cut are widened: k * 4 candidates (at least 64) are re-ordered by text.
            params: list[Any] = [list(map(float, grid_vec)), qa_id, max(4 * k, 64)]
            if tvec is not None:
                params.append(list(map(float, tvec)))
            params.append(k)
        else:
            if tvec is None:
                raise SuspectError(f"QA {qa_id} has no stored text embedding; run `failatlas suspects ROOT` again")
            sql = (f"WITH texts AS (SELECT text_key, array_cosine_similarity(vec, ?::FLOAT[{TEXT_EMBEDDING_DIM}]) AS sim "
                   f"FROM text_embedding ORDER BY sim DESC LIMIT ?), "
                   f"near AS (SELECT g.qa_id, t.sim, array_cosine_similarity(g.vec, ?::FLOAT[{GRID_EMBEDDING_DIM}]) "
                   f"AS gsim FROM grid_embedding g JOIN texts t USING (text_key) WHERE g.qa_id <> ? "
                   f"ORDER BY t.sim DESC, gsim DESC LIMIT ?) "
                   f"SELECT {cols.format(sim='n.sim')}, n.gsim FROM near n JOIN qa q USING (qa_id) "
                   "ORDER BY n.sim DESC, n.gsim DESC, q.qa_id")
            params = [list(map(float, tvec)), max(k, 16), list(map(float, grid_vec)), qa_id, k]
        rows = cur.execute(sql, params).fetchall()
    return [Neighbour(qa_id=r[0], similarity=float(r[1]), label=r[2], failure_type=r[3], question=r[4],
                      explanation=r[5] or "", task=r[6], subtask=int(r[7])) for r in rows]
