"""A Parquet lake of the store: its tables as hive-partitioned Parquet folders (``task=<name>/``).

``write_lake(store, out)`` writes one folder per table under ``out`` (``episodes/``, ``keyframes/``,
``qa/``, ``current_labels/``, ``annotation_events/``, ``predictions/`` (and ``prediction_scores/`` where the
store has them), ``split_assignments/``,
partitioned by task; ``prediction_runs/`` and ``splits/`` unpartitioned) and ``lake.json`` (counts,
store revision). The ``task`` column is kept inside the files too, so readers that ignore hive
folders (``datasets``, plain ``pyarrow.parquet``) still see it. Any engine that reads hive-partitioned
Parquet reads it: DuckDB ``read_parquet('out/qa/**/*.parquet', hive_partitioning = true)``, Polars
``scan_parquet``, Spark ``spark.read.parquet``, Ray Data ``read_parquet``, ``datasets`` ``parquet``.

The lake is written into a temporary sibling folder and renamed into place, so a reader never sees
half a lake; an existing lake is replaced only with ``force``. An output inside the dataset root is
refused (it would be mistaken for dataset files and copied with it).
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from store.errors import StoreError

MANIFEST = "lake.json"
LAKE_VERSION = 1


class LakeError(StoreError, ValueError):
    """The lake cannot be written (output folder refused, or a table cannot be read)."""


class LakeExistsError(LakeError):
    """The output folder holds a lake already and replacing it was not asked for."""


@dataclass(frozen=True)
class LakeTable:
    """One table of the lake: a store query and whether it is partitioned by task."""

    name: str  # folder name in the lake
    requires: tuple[str, ...]  # store tables it reads; skipped (and listed as absent) when one is missing
    sql: str  # SELECT producing the rows (with a ``task`` column when partitioned)
    partitioned: bool = True
    order: str = ""  # ORDER BY, for deterministic files


# Task is denormalised onto rows that do not carry it (keyframes, labels, events, predictions, splits).
TABLES: tuple[LakeTable, ...] = (
    LakeTable("episodes", ("episode",), "SELECT * FROM episode", order="episode_id"),
    LakeTable("keyframes", ("keyframe", "episode"),
              "SELECT k.*, e.task FROM keyframe k JOIN episode e USING (episode_id)", order="episode_id"),
    LakeTable("qa", ("qa",), "SELECT * FROM qa", order="qa_id"),
    LakeTable("current_labels", ("current_label", "qa"),
              "SELECT c.*, q.task FROM current_label c JOIN qa q USING (qa_id)", order="qa_id"),
    LakeTable("annotation_events", ("annotation_event", "qa"),
              "SELECT a.*, q.task FROM annotation_event a JOIN qa q USING (qa_id)", order="event_id"),
    LakeTable("predictions", ("prediction", "qa"),
              "SELECT p.*, q.task FROM prediction p JOIN qa q USING (qa_id)", order="run_id, qa_id"),
    LakeTable("prediction_scores", ("prediction_score", "qa"),
              "SELECT p.*, q.task FROM prediction_score p JOIN qa q USING (qa_id)", order="run_id, qa_id, metric"),
    LakeTable("prediction_runs", ("prediction_run",), "SELECT * FROM prediction_run", partitioned=False,
              order="run_id"),
    LakeTable("split_assignments", ("split_assignment", "episode"),
              "SELECT s.*, e.task FROM split_assignment s JOIN episode e USING (episode_id)",
              order="name, version, episode_id"),
    LakeTable("splits", ("split",), "SELECT * FROM split", partitioned=False, order="name, version"),
)


@dataclass(frozen=True)
class LakeResult:
    """What :func:`write_lake` wrote."""

    out_dir: Path
    counts: dict[str, int]  # rows per lake table
    absent: tuple[str, ...]  # lake tables whose store tables do not exist in this store


def _sql_path(path: Path) -> str:
    return "'" + str(path).replace("'", "''") + "'"


def _prepare(out_dir: Path, root: Path, force: bool) -> Path:
    out_abs = out_dir.expanduser().absolute()
    root_abs = Path(root).resolve()
    resolved = out_abs.resolve()
    if resolved == root_abs or root_abs in resolved.parents:
        raise LakeError(f"lake output {out_dir} is inside the dataset root {root_abs}; choose a folder outside it")
    if out_abs.exists():
        if not out_abs.is_dir():
            raise LakeError(f"lake output {out_dir} exists and is not a folder")
        if any(out_abs.iterdir()):
            if not (out_abs / MANIFEST).is_file():
                raise LakeError(f"lake output {out_dir} is not empty and holds no FailAtlas lake; "
                                "choose an empty or new folder")
            if not force:
                raise LakeExistsError(f"lake output {out_dir} holds a lake already")
    out_abs.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_abs.with_name(f".{out_abs.name}.tmp-{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    return tmp


def write_lake(store: Any, out_dir: Path, *, force: bool = False,
               progress: Callable[[str], None] | None = None) -> LakeResult:
    """Write the store's tables as hive-partitioned Parquet under ``out_dir``.

    Args:
        store: an open :class:`store.Store`.
        out_dir: the lake folder (created; outside the dataset root).
        force: replace an existing lake at ``out_dir``.
        progress: called with a line per table written.

    Returns:
        The folder, the row count of every table, and the tables this store does not have.

    Raises:
        LakeExistsError: ``out_dir`` holds a lake and ``force`` is False.
        LakeError: the output folder is refused.
    """
    out_dir = Path(out_dir)
    tmp = _prepare(out_dir, store.root, force)
    counts: dict[str, int] = {}
    absent: list[str] = []
    try:
        with store.cursor() as cur:
            present = {r[0] for r in cur.execute(
                "SELECT table_name FROM information_schema.tables WHERE table_catalog = current_database()"
            ).fetchall()}
            revision = store.revision()
            for table in TABLES:
                if not set(table.requires) <= present:
                    absent.append(table.name)
                    continue
                query = f"{table.sql} ORDER BY {table.order}" if table.order else table.sql
                n = cur.execute(f"SELECT count(*) FROM ({table.sql})").fetchone()[0]
                folder = tmp / table.name
                if table.partitioned and n:
                    cur.execute(f"COPY ({query}) TO {_sql_path(folder)} (FORMAT PARQUET, PARTITION_BY (task), "
                                "WRITE_PARTITION_COLUMNS true, FILENAME_PATTERN 'part-{i}', COMPRESSION zstd)")
                else:  # an empty partitioned table is one empty file, so that readers still find its schema
                    folder.mkdir()
                    cur.execute(f"COPY ({query}) TO {_sql_path(folder / 'part-0.parquet')} "
                                "(FORMAT PARQUET, COMPRESSION zstd)")
                counts[table.name] = int(n)
                if progress is not None:
                    progress(f"{table.name}: {n:,} rows")
        manifest = {
            "lake_version": LAKE_VERSION,
            "created_at": datetime.now(UTC).isoformat(timespec="seconds"),
            "dataset_root": str(Path(store.root).resolve()),
            "store_revision": revision,
            "partitioning": {"style": "hive", "column": "task"},
            "tables": {t.name: {"rows": counts[t.name], "partitioned": t.partitioned} for t in TABLES
                       if t.name in counts},
            "absent": absent,
        }
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        final = out_dir.expanduser().absolute()
        if final.exists():
            old = final.with_name(f".{final.name}.old-{os.getpid()}")
            os.rename(final, old)  # checked by _prepare: empty, or a previous lake
            os.rename(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return LakeResult(out_dir=out_dir.expanduser().absolute(), counts=counts, absent=tuple(absent))
