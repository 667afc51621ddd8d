"""The one shard writer and reader of a dataset folder.

A shard is ``ROOT/shards/<shard_id>/``: the five Parquet files of :data:`SHARD_FILES` (schemas
from :mod:`failgen_core.dataset.records`), ``errors.jsonl`` (one JSON object a line: the items that could
not be used) and ``shard.json`` (the manifest). It is written under a temporary name and renamed
when complete, so a shard exists, for a rerun and for ingest, only once it is whole. Generation,
import and the synthetic benchmark data all write through :func:`write_shard`; every reader opens
the files through :func:`read_shard_table` and :func:`read_manifest`.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from failgen_core.dataset.records import FILE_RECORDS, ErrorRecord, parquet_write_options, to_table
from failgen_core.errors import InputFileError

__all__ = ["ERRORS_FILE", "MANIFEST_FILE", "SHARD_FILES", "ShardFormatError", "commit_shard", "is_complete",
           "is_shard_folder_name", "read_manifest", "read_shard_table", "temporary_shard_folder", "write_shard"]

SHARD_FILES: tuple[str, ...] = tuple(FILE_RECORDS)  # episodes, keyframes, steps, objects, qa (.parquet)
MANIFEST_FILE = "shard.json"
ERRORS_FILE = "errors.jsonl"
TEMP_PREFIX = ".tmp-"


class ShardFormatError(InputFileError):
    """A shard file that is missing or unreadable; the message names it."""


def is_shard_folder_name(name: str) -> bool:
    """Whether a folder name under ``shards/`` may be a finished shard (not hidden, not a temp name)."""
    return not name.startswith(".") and ".tmp" not in name


def is_complete(shard_dir: Path) -> bool:
    """Whether a finished shard is on disk (its manifest is written last, then the folder renamed)."""
    return (Path(shard_dir) / MANIFEST_FILE).is_file()


def temporary_shard_folder(shards_dir: Path, shard_id: str) -> Path:
    """An empty temporary folder for shard ``shard_id`` under ``shards_dir`` (a leftover is cleared)."""
    tmp = Path(shards_dir) / f"{TEMP_PREFIX}{shard_id}-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    return tmp


def _as_table(name: str, value: pa.Table | Sequence[Any] | None) -> pa.Table:
    record = FILE_RECORDS[name]
    if value is None:
        return to_table(record, [])
    if isinstance(value, pa.Table):
        return value
    return to_table(record, list(value))


def write_shard(folder: Path, *, tables: Mapping[str, pa.Table | Sequence[Any] | None],
                manifest: Mapping[str, Any], errors: Iterable[ErrorRecord] = ()) -> None:
    """Write a shard's files into ``folder`` (a temporary folder; see :func:`commit_shard`).

    Args:
        folder: where to write; created if needed.
        tables: file name (one of :data:`SHARD_FILES`) -> an Arrow table of that file's record
            schema, or a sequence of records; a file left out is written empty.
        manifest: the ``shard.json`` object; it must name its ``shard_id``.
        errors: the items that could not be used, one line of ``errors.jsonl`` each.

    Raises:
        ValueError: an unknown file name, or a manifest without ``shard_id``.
    """
    unknown = sorted(set(tables) - set(SHARD_FILES))
    if unknown:
        raise ValueError(f"unknown shard file(s) {unknown}; expected some of {list(SHARD_FILES)}")
    if not manifest.get("shard_id"):
        raise ValueError("a shard manifest must name its shard_id")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name in SHARD_FILES:
        pq.write_table(_as_table(name, tables.get(name)), folder / name, **parquet_write_options(FILE_RECORDS[name]))
    with open(folder / ERRORS_FILE, "w", encoding="utf-8") as fh:
        for line in errors:
            fh.write(json.dumps(asdict(line), sort_keys=True, ensure_ascii=False) + "\n")
    (folder / MANIFEST_FILE).write_text(json.dumps(dict(manifest), indent=2, sort_keys=True), encoding="utf-8")


def commit_shard(tmp: Path, final: Path) -> bool:
    """Rename the written temporary folder ``tmp`` to ``final``; False when a finished twin won.

    The rename is atomic, so ``final`` is either absent or complete; two workers that produced the
    same shard (the same ids, the same contents) leave one copy.
    """
    if Path(final).exists():
        shutil.rmtree(tmp)
        return False
    os.rename(tmp, final)
    return True


def read_manifest(shard_dir: Path) -> dict[str, Any]:
    """The ``shard.json`` object of a shard.

    Raises:
        ShardFormatError: the file is missing, unreadable or not a JSON object.
    """
    path = Path(shard_dir) / MANIFEST_FILE
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ShardFormatError(f"{path}: missing (the shard is not complete)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ShardFormatError(f"{path}: unreadable ({exc})") from None
    if not isinstance(value, dict):
        raise ShardFormatError(f"{path}: expected a JSON object, got {type(value).__name__}")
    return value


def read_shard_table(shard_dir: Path, name: str, *, episode_id: str | None = None,
                     columns: Sequence[str] | None = None) -> pa.Table:
    """One Parquet file of a shard, optionally only one episode's rows and some columns.

    Raises:
        ShardFormatError: the file is missing, truncated or lacks a requested column.
    """
    if name not in SHARD_FILES:
        raise ValueError(f"unknown shard file {name!r}; expected one of {list(SHARD_FILES)}")
    path = Path(shard_dir) / name
    filters = [("episode_id", "=", episode_id)] if episode_id is not None else None
    try:
        return pq.read_table(path, filters=filters, columns=list(columns) if columns is not None else None)
    except FileNotFoundError:
        raise ShardFormatError(f"{path}: missing") from None
    except (OSError, pa.ArrowException) as exc:
        raise ShardFormatError(f"{path}: unreadable ({' '.join(str(exc).split())})") from None
