"""Suspect labels and embeddings as stored: runs, per-pair scores and reasons, and the similarity search.

A *suspects run* ranks every included QA pair by how likely its current label is wrong
(:mod:`evaluation.suspects` computes the scores). Its ``run_id`` is a digest of its name, and the
default name is ``suspects-f{folds}-s{seed}``, so running again with the same folds and seed
replaces the run instead of adding one: a run is idempotent per ``(seed, folds)``.

Tables (migration 11, :mod:`store.schema`): ``suspect_run`` (run_id, name, folds, seed,
created_at, pairs, seconds, settings JSON), ``suspect_score`` (run_id, qa_id, rank, score, signals
JSON, reasons JSON), ``grid_embedding`` (qa_id, qa rowid, text_key, question_key, vec FLOAT[64],
sketch FLOAT[16]), ``text_embedding`` (text_key, vec FLOAT[384], sketch FLOAT[32], and the
pairs carrying the text: one row per distinct explanation, since template answers repeat) and
``embedding_info`` (models, and the sketch bases as JSON).

Similarity is searched in DuckDB: ``array_inner_product`` over the short sketches (the vectors'
leading principal components) picks candidates, ``array_cosine_similarity`` of the full vectors
ranks them (:func:`neighbours`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Any

import duckdb
import numpy as np
import pyarrow as pa

from store.effective import effective_sql
from store.errors import StoreError
from store.predictions import CursorSource
from store.schema import GRID_EMBEDDING_DIM, GRID_SKETCH_DIM, TEXT_EMBEDDING_DIM, TEXT_SKETCH_DIM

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


def _unit(vectors: np.ndarray) -> np.ndarray:
    v = np.asarray(vectors, dtype=np.float32)
    return v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-12)


def _basis(unit: np.ndarray, dim: int) -> np.ndarray:
    """The ``dim`` leading principal directions (uncentred, so inner products are kept) of a sample; (D, dim)."""
    sample = unit[np.random.default_rng(0).choice(len(unit), min(len(unit), 20_000), replace=False)]
    _, _, vt = np.linalg.svd(sample.astype(np.float64), full_matrices=False)
    basis = np.zeros((unit.shape[1], dim), dtype=np.float32)
    basis[:, : min(dim, vt.shape[0])] = vt[:dim].T
    return basis


SKETCH_CANDIDATES = 256  # sketch hits re-ranked with the full vectors (plus 4 k)


def save_embeddings(source: CursorSource, *, qa_ids: Sequence[str], grid: np.ndarray, text_keys: Sequence[str | None],
                    question_keys: Sequence[str], texts: Mapping[str, np.ndarray], grid_model: str, text_model: str,
                    now: datetime | None = None) -> None:
    """Replace the stored embeddings (one transaction): a grid vector per pair, a text vector per distinct text.

    Each vector is stored L2-normalised with its sketch (its projection on the leading principal
    directions, whose basis goes into ``embedding_info``).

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
    grid_unit, text_unit = _unit(grid), _unit(text_mat)
    grid_basis = _basis(grid_unit, GRID_SKETCH_DIM) if n else np.zeros((GRID_EMBEDDING_DIM, GRID_SKETCH_DIM), np.float32)
    text_basis = (_basis(text_unit, TEXT_SKETCH_DIM) if keys
                  else np.zeros((TEXT_EMBEDDING_DIM, TEXT_SKETCH_DIM), np.float32))
    created = now or datetime.now().replace(microsecond=0)
    with source.transaction() as cur:
        rowid_of = dict(cur.execute("SELECT qa_id, rowid FROM qa").fetchall())
        rids = [int(rowid_of.get(q, -1)) for q in qa_ids]
        for table_name in _EMBEDDING_TABLES:
            cur.execute(f"DELETE FROM {table_name}")
        _insert(cur, "grid_embedding", pa.table({
            "qa_id": pa.array(list(qa_ids), pa.string()), "rid": pa.array(rids, pa.int64()),
            "text_key": pa.array(list(text_keys), pa.string()),
            "question_key": pa.array(list(question_keys), pa.string()), "vec": _fixed(grid_unit, GRID_EMBEDDING_DIM),
            "sketch": _fixed(grid_unit @ grid_basis, GRID_SKETCH_DIM),
        }), {"vec": f"FLOAT[{GRID_EMBEDDING_DIM}]", "sketch": f"FLOAT[{GRID_SKETCH_DIM}]"})
        if keys:
            by_text: dict[str, list[int]] = {k: [] for k in keys}
            for i, k in enumerate(text_keys):
                if k in by_text:
                    by_text[k].append(i)
            groups = [np.array(by_text[k], dtype=np.int64) for k in keys]
            _insert(cur, "text_embedding", pa.table({
                "text_key": pa.array(keys, pa.string()), "vec": _fixed(text_unit, TEXT_EMBEDDING_DIM),
                "sketch": _fixed(text_unit @ text_basis, TEXT_SKETCH_DIM),
                "qa_ids": _lists(list(qa_ids), groups, pa.string()), "rids": _lists(rids, groups, pa.int64()),
                "grid_rows": _lists([0] * n, [g[:0] for g in groups], pa.int64()),  # set below, once committed
                "question_keys": _lists(list(question_keys), groups, pa.string()),
            }), {"vec": f"FLOAT[{TEXT_EMBEDDING_DIM}]", "sketch": f"FLOAT[{TEXT_SKETCH_DIM}]"})
        cur.execute("INSERT INTO embedding_info VALUES ('grid', ?, ?, ?), ('text', ?, ?, ?)",
                    [grid_model, created, json.dumps({"basis": np.round(grid_basis, 6).tolist()}),
                     text_model, created, json.dumps({"basis": np.round(text_basis, 6).tolist()})])
    if keys:
        # Rows appended in a transaction read back transaction-local rowids: the grid rows each
        # text's pairs are at are read once the rows are committed.
        with source.transaction() as cur:
            grid_row_of = dict(cur.execute("SELECT qa_id, rowid FROM grid_embedding").fetchall())
            grid_rows = [int(grid_row_of[q]) for q in qa_ids]
            _update_grid_rows(cur, keys, [_group(grid_rows, g) for g in groups])


def _group(values: Sequence[int], idx: np.ndarray) -> list[int]:
    return [values[i] for i in idx]


def _update_grid_rows(cur: duckdb.DuckDBPyConnection, keys: Sequence[str], rows: Sequence[list[int]]) -> None:
    cur.register("_grid_rows", pa.table({"text_key": pa.array(list(keys), pa.string()),
                                         "grid_rows": pa.array(list(rows), pa.list_(pa.int64()))}))
    try:
        cur.execute("UPDATE text_embedding t SET grid_rows = g.grid_rows FROM _grid_rows g WHERE t.text_key = g.text_key")
    finally:
        cur.unregister("_grid_rows")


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


def _grid_candidates(cur: duckdb.DuckDBPyConnection, vec: list[float], sketch: list[float], n: int) -> list[tuple]:
    """(qa_id, rid, question_key, text_key, cosine) of the ``n`` pairs whose grid sketches are nearest, re-ranked exactly."""
    rows = [r[0] for r in cur.execute(
        f"SELECT rowid FROM grid_embedding ORDER BY array_inner_product(sketch, ?::FLOAT[{GRID_SKETCH_DIM}]) DESC "
        "LIMIT ?", [sketch, n]).fetchall()]
    return cur.execute(
        f"SELECT qa_id, rid, question_key, text_key, array_cosine_similarity(vec, ?::FLOAT[{GRID_EMBEDDING_DIM}]) "
        "FROM grid_embedding WHERE rowid = ANY(?::BIGINT[])", [vec, rows]).fetchall()


def _text_candidates(cur: duckdb.DuckDBPyConnection, vec: list[float], sketch: list[float], n: int,
                     keep: int) -> list[tuple]:
    """(qa_ids, rids, grid_rows, question_keys, cosine) of the ``keep`` nearest texts among ``n`` sketch hits."""
    rows = [r[0] for r in cur.execute(
        f"SELECT rowid FROM text_embedding ORDER BY array_inner_product(sketch, ?::FLOAT[{TEXT_SKETCH_DIM}]) DESC "
        "LIMIT ?", [sketch, n]).fetchall()]
    return cur.execute(
        f"SELECT qa_ids, rids, grid_rows, question_keys, array_cosine_similarity(vec, ?::FLOAT[{TEXT_EMBEDDING_DIM}]) "
        "AS sim FROM text_embedding WHERE rowid = ANY(?::BIGINT[]) ORDER BY sim DESC LIMIT ?", [vec, rows, keep]).fetchall()


def neighbours(source: CursorSource, qa_id: str, *, by: str = "grid", k: int = 10) -> list[Neighbour]:
    """The ``k`` pairs nearest to ``qa_id`` by grid or by explanation, nearest first (the pair itself left out).

    The search scans the stored sketches for :data:`SKETCH_CANDIDATES` + 4 ``k`` candidates and
    ranks them by the cosine of the full vectors (by text: the distinct explanations, then their
    pairs). Among pairs of equal similarity (to 4 decimals) those with the same question, then
    (by grid) the same explanation, (by text) the nearest grid come first, so a pair's exact
    duplicate leads the list.

    Raises:
        SuspectError: an unknown ``by``, an unknown pair, or no embeddings (run ``failatlas suspects``).
    """
    if by not in SIMILAR_BY:
        raise SuspectError(f"unknown similarity {by!r}; expected one of {', '.join(SIMILAR_BY)}")
    with source.cursor() as cur:
        own = cur.execute("SELECT vec, sketch, text_key, question_key FROM grid_embedding WHERE qa_id = ?",
                          [qa_id]).fetchone()
        if own is None:
            known = cur.execute("SELECT count(*) FROM qa WHERE qa_id = ?", [qa_id]).fetchone()
            if not known or not known[0]:
                raise SuspectError(f"no QA pair {qa_id!r} in this store")
            raise SuspectError(f"QA {qa_id} has no stored embedding; run `failatlas suspects ROOT` to embed the "
                               "dataset (pairs ingested since the last run have none)")
        grid_vec, grid_sketch, own_text, own_question = (list(map(float, own[0])), list(map(float, own[1])),
                                                         own[2], own[3])
        n = SKETCH_CANDIDATES + 4 * k
        if by == "grid":
            cands = [c for c in _grid_candidates(cur, grid_vec, grid_sketch, n) if c[0] != qa_id]
            cands.sort(key=lambda c: (-round(c[4], 4), c[2] != own_question, c[3] != own_text, c[0]))
            hits = [(c[0], int(c[1]), float(c[4])) for c in cands[:k]]
        else:
            trow = cur.execute("SELECT vec, sketch FROM text_embedding WHERE text_key = ?", [own_text]).fetchone()
            if trow is None:
                raise SuspectError(f"QA {qa_id} has no stored text embedding; run `failatlas suspects ROOT` again")
            texts = _text_candidates(cur, list(map(float, trow[0])), list(map(float, trow[1])), n, k + 1)
            pairs = [(q, int(r), int(g), qk == own_question, float(t[4]))
                     for t in texts for q, r, g, qk in zip(t[0], t[1], t[2], t[3], strict=True) if q != qa_id]
            pairs.sort(key=lambda p: (-round(p[4], 4), not p[3], p[0]))
            pairs = pairs[: 4 * k + 64]  # enough to order ties by the grid
            gsim = dict(cur.execute(
                f"SELECT rowid, array_cosine_similarity(vec, ?::FLOAT[{GRID_EMBEDDING_DIM}]) FROM grid_embedding "
                "WHERE rowid = ANY(?::BIGINT[])", [grid_vec, [p[2] for p in pairs]]).fetchall()) if pairs else {}
            pairs.sort(key=lambda p: (-round(p[4], 4), not p[3], -round(gsim.get(p[2], -1.0), 4), p[0]))
            hits = [(p[0], p[1], p[4]) for p in pairs[:k]]
        return _details(cur, hits)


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
    with source.cursor() as cur:
        info = cur.execute("SELECT settings FROM embedding_info WHERE kind = 'text'").fetchone()
        if info is None:
            return []
        basis = np.asarray(json.loads(info[0])["basis"], dtype=np.float32)
        unit = _unit(np.asarray([vector], dtype=np.float32))[0]
        texts = _text_candidates(cur, list(map(float, unit)), list(map(float, unit @ basis)),
                                 SKETCH_CANDIDATES + 4 * k, k)
        pairs = [(q, int(r), float(t[4])) for t in texts for q, r in zip(t[0], t[1], strict=True)]
        pairs.sort(key=lambda p: (-round(p[2], 4), p[0]))
        return _details(cur, pairs[:k])
