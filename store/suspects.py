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
    "search_text",
    "suspect_page",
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
    if qa_ids is not None and len(qa_ids) == 1:  # a point lookup on the primary key
        sql += " AND qa_id = ?"
        params.append(qa_ids[0])
    elif qa_ids is not None:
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


def _fixed(values: np.ndarray, dim: int) -> pa.FixedSizeListArray:
    return pa.FixedSizeListArray.from_arrays(pa.array(values.astype(np.float32).ravel(), pa.float32()), dim)


def _lists(values: Sequence[Any], groups: list[np.ndarray], typ: pa.DataType) -> pa.ListArray:
    order = np.concatenate(groups) if groups else np.zeros(0, np.int64)
    offsets = np.concatenate([[0], np.cumsum([len(g) for g in groups])]).astype(np.int32)
    return pa.ListArray.from_arrays(pa.array(offsets, pa.int32()), pa.array([values[i] for i in order], typ))


def _insert(cur: duckdb.DuckDBPyConnection, table_name: str, table: pa.Table, casts: Mapping[str, str]) -> None:
    cur.register("_emb_rows", table)
    try:
        cols = ", ".join(f"{c}::{casts[c]}" if c in casts else c for c in table.column_names)
        cur.execute(f"INSERT INTO {table_name} ({', '.join(table.column_names)}) SELECT {cols} FROM _emb_rows")
    finally:
        cur.unregister("_emb_rows")


_EMBEDDING_TABLES = ("grid_embedding", "text_embedding", "embedding_info")


def save_embeddings(source: CursorSource, *, qa_ids: Sequence[str], grid: np.ndarray, text_keys: Sequence[str | None],
                    question_keys: Sequence[str], texts: Mapping[str, np.ndarray], grid_model: str, text_model: str,
                    now: datetime | None = None) -> None:
    """Replace the stored embeddings (one transaction): a grid vector per pair, a text vector per distinct text.

    Raises:
        SuspectError: vectors of the wrong size.
    """
    n = len(qa_ids)
    if grid.shape != (n, GRID_EMBEDDING_DIM):
        raise SuspectError(f"grid embeddings of shape {grid.shape}; expected ({n}, {GRID_EMBEDDING_DIM})")
    keys = list(texts)
    text_mat = (np.stack([texts[k] for k in keys]).astype(np.float32) if keys
                else np.zeros((0, TEXT_EMBEDDING_DIM), np.float32))
    if text_mat.shape[1] != TEXT_EMBEDDING_DIM:
        raise SuspectError(f"text embeddings of {text_mat.shape[1]} floats; expected {TEXT_EMBEDDING_DIM}")
    created = now or datetime.now().replace(microsecond=0)
    with source.transaction() as cur:
        rowid_of = dict(cur.execute("SELECT qa_id, rowid FROM qa").fetchall())
        rids = [int(rowid_of.get(q, -1)) for q in qa_ids]
        for table_name in _EMBEDDING_TABLES:
            cur.execute(f"DELETE FROM {table_name}")
        _insert(cur, "grid_embedding", pa.table({
            "qa_id": pa.array(list(qa_ids), pa.string()), "rid": pa.array(rids, pa.int64()),
            "text_key": pa.array(list(text_keys), pa.string()),
            "question_key": pa.array(list(question_keys), pa.string()), "vec": _fixed(grid, GRID_EMBEDDING_DIM),
        }), {"vec": f"FLOAT[{GRID_EMBEDDING_DIM}]"})
        if keys:
            by_text: dict[str, list[int]] = {k: [] for k in keys}
            for i, k in enumerate(text_keys):
                if k in by_text:
                    by_text[k].append(i)
            groups = [np.array(by_text[k], dtype=np.int64) for k in keys]
            _insert(cur, "text_embedding", pa.table({
                "text_key": pa.array(keys, pa.string()), "vec": _fixed(text_mat, TEXT_EMBEDDING_DIM),
                "qa_ids": _lists(list(qa_ids), groups, pa.string()), "rids": _lists(rids, groups, pa.int64()),
                "question_keys": _lists(list(question_keys), groups, pa.string()),
            }), {"vec": f"FLOAT[{TEXT_EMBEDDING_DIM}]"})
        cur.execute("INSERT INTO embedding_info VALUES ('grid', ?, ?, '{}'), ('text', ?, ?, '{}')",
                    [grid_model, created, text_model, created])


_EFF = effective_sql("q")


def _details(cur: duckdb.DuckDBPyConnection, hits: Sequence[tuple[str, int, float]]) -> list[Neighbour]:
    """Neighbour records of ``(qa_id, rowid, similarity)`` hits, in order; read by rowid, by id where it moved."""
    cols = (f"q.qa_id, {_EFF.label}, coalesce({_EFF.failure_type}, 'none'), q.question, {_EFF.explanation}, "
            "q.task, q.subtask")
    rows = {r[0]: r for r in cur.execute(f"SELECT {cols} FROM qa q WHERE rowid = ANY(?::BIGINT[])",
                                         [[h[1] for h in hits]]).fetchall()}
    moved = [h[0] for h in hits if h[0] not in rows]
    if moved:  # the qa table was rewritten since the embeddings were made (ingest, recluster)
        rows.update({r[0]: r for r in cur.execute(f"SELECT {cols} FROM qa q WHERE list_contains(?, q.qa_id)",
                                                  [moved]).fetchall()})
    out = []
    for qa_id, _, sim in hits:
        r = rows.get(qa_id)
        if r is not None:
            out.append(Neighbour(qa_id=qa_id, similarity=round(float(sim), 6), label=r[1], failure_type=r[2],
                                 question=r[3], explanation=r[4] or "", task=r[5], subtask=int(r[6])))
    return out


def neighbours(source: CursorSource, qa_id: str, *, by: str = "grid", k: int = 10) -> list[Neighbour]:
    """The ``k`` pairs nearest to ``qa_id`` by grid or by explanation, nearest first (the pair itself left out).

    An exact search: one ``array_cosine_similarity`` scan of the pairs' grid vectors, or of the
    distinct explanations' text vectors. Among pairs of equal similarity (to 4 decimals) those with
    the same question, then (by grid) the same explanation come first, so a pair's exact
    duplicate leads the list.

    Raises:
        SuspectError: an unknown ``by``, an unknown pair, or no embeddings (run ``failatlas suspects``).
    """
    if by not in SIMILAR_BY:
        raise SuspectError(f"unknown similarity {by!r}; expected one of {', '.join(SIMILAR_BY)}")
    with source.cursor() as cur:
        own = cur.execute("SELECT vec, text_key, question_key FROM grid_embedding WHERE qa_id = ?", [qa_id]).fetchone()
        if own is None:
            known = cur.execute("SELECT count(*) FROM qa WHERE qa_id = ?", [qa_id]).fetchone()
            if not known or not known[0]:
                raise SuspectError(f"no QA pair {qa_id!r} in this store")
            raise SuspectError(f"QA {qa_id} has no stored embedding; run `failatlas suspects ROOT` to embed the "
                               "dataset (pairs ingested since the last run have none)")
        grid_vec, own_text, own_question = own
        if by == "grid":
            dim = GRID_EMBEDDING_DIM
            # A plain top-N scan first; the tie-breaks then order its few candidates (4 k + 64 of them,
            # so up to 64 pairs tied with the k-th are still seen).
            sql = (f"WITH near AS (SELECT qa_id, rid, question_key, text_key, array_cosine_similarity(vec, "
                   f"?::FLOAT[{dim}]) AS sim FROM grid_embedding WHERE qa_id <> ? ORDER BY sim DESC LIMIT ?) "
                   "SELECT qa_id, rid, sim FROM near ORDER BY round(sim, 4) DESC, (question_key = ?) DESC, "
                   "(text_key IS NOT DISTINCT FROM ?) DESC, qa_id LIMIT ?")
            hits = cur.execute(sql, [list(map(float, grid_vec)), qa_id, 4 * k + 64, own_question, own_text,
                                     k]).fetchall()
        else:
            trow = cur.execute("SELECT vec FROM text_embedding WHERE text_key = ?", [own_text]).fetchone()
            if trow is None:
                raise SuspectError(f"QA {qa_id} has no stored text embedding; run `failatlas suspects ROOT` again")
            dim = TEXT_EMBEDDING_DIM
            # The nearest texts first (enough of them to hold k pairs but the query's own), then their
            # pairs; ties are ordered by the question, then by grid similarity among 4 k + 64 candidates.
            sql = (f"WITH t AS (SELECT qa_ids, rids, question_keys, array_cosine_similarity(vec, ?::FLOAT[{dim}]) "
                   "AS sim FROM text_embedding ORDER BY sim DESC LIMIT ?), "
                   "p AS (SELECT sim, unnest(qa_ids) AS qa_id, unnest(rids) AS rid, unnest(question_keys) AS qk FROM t) "
                   "SELECT qa_id, rid, sim, qk = ? AS same_q FROM p WHERE qa_id <> ? "
                   "ORDER BY round(sim, 4) DESC, same_q DESC, qa_id LIMIT ?")
            cands = cur.execute(sql, [list(map(float, trow[0])), k + 1, own_question, qa_id, 4 * k + 64]).fetchall()
            gsim = dict(cur.execute(
                f"SELECT qa_id, array_cosine_similarity(vec, ?::FLOAT[{GRID_EMBEDDING_DIM}]) FROM grid_embedding "
                "WHERE qa_id IN (SELECT unnest(?::VARCHAR[]))", [list(map(float, grid_vec)), [c[0] for c in cands]]
            ).fetchall()) if cands else {}
            cands.sort(key=lambda c: (-round(c[2], 4), not c[3], -round(gsim.get(c[0]) or -1.0, 4), c[0]))
            hits = cands[:k]
        return _details(cur, [(h[0], int(h[1]), float(h[2])) for h in hits])


def suspect_page(source: CursorSource, *, run: str | None = None, limit: int = 25, offset: int = 0,
                 unreviewed_only: bool = False) -> tuple[SuspectRunInfo, list[dict[str, Any]]]:
    """One page of a run's pairs, most suspect first, with what a list shows of each pair.

    Each row: qa_id, rank, score, reasons (list), task, subtask, label, failure_type, review_status.

    Raises:
        SuspectError: no such run (or no run at all).
    """
    info = _resolve_run(source, run)
    where = f" AND {_EFF.review_status} = 'unreviewed'" if unreviewed_only else ""
    sql = (f"SELECT s.qa_id, s.rank, s.score, s.reasons, q.task, q.subtask, {_EFF.label}, "
           f"coalesce({_EFF.failure_type}, 'none'), {_EFF.review_status} FROM suspect_score s "
           f"JOIN qa q USING (qa_id) WHERE s.run_id = ?{where} ORDER BY s.rank LIMIT ? OFFSET ?")
    with source.cursor() as cur:
        rows = cur.execute(sql, [info.run_id, int(limit), int(offset)]).fetchall()
    keys = ("qa_id", "rank", "score", "reasons", "task", "subtask", "label", "failure_type", "review_status")
    out = [dict(zip(keys, r, strict=True)) for r in rows]
    for row in out:
        row["reasons"] = json.loads(row["reasons"])
    return info, out


def search_text(source: CursorSource, vector: Sequence[float], *, k: int = 10) -> list[Neighbour]:
    """The pairs whose explanations are nearest to a text's embedding (``vector``, 384 floats), nearest first.

    Raises:
        SuspectError: a vector of the wrong size.
    """
    if len(vector) != TEXT_EMBEDDING_DIM:
        raise SuspectError(f"a text embedding has {TEXT_EMBEDDING_DIM} floats, got {len(vector)}")
    sql = (f"WITH t AS (SELECT qa_ids, rids, array_cosine_similarity(vec, ?::FLOAT[{TEXT_EMBEDDING_DIM}]) AS sim "
           "FROM text_embedding ORDER BY sim DESC LIMIT ?), "
           "p AS (SELECT sim, unnest(qa_ids) AS qa_id, unnest(rids) AS rid FROM t) "
           "SELECT qa_id, rid, sim FROM p ORDER BY sim DESC, qa_id LIMIT ?")
    with source.cursor() as cur:
        hits = cur.execute(sql, [list(map(float, vector)), k, k]).fetchall()
        return _details(cur, [(h[0], int(h[1]), float(h[2])) for h in hits])
