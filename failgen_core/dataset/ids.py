"""Deterministic ids: a hash of the inputs that define an item."""

from __future__ import annotations

import hashlib
import json
from typing import Any


def stable_hash(*parts: Any, length: int = 16) -> str:
    """Hex digest (``length`` chars) of the canonical JSON of ``parts``; stable across runs."""
    blob = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:length]


def episode_id(task: str, seed: int, failure_spec: dict[str, Any] | None, generator_version: str) -> str:
    """Id of the episode (task, seed, failure spec or None for nominal, generator version)."""
    return stable_hash("episode", task, seed, failure_spec, generator_version)


def qa_id(episode_id_: str, subtask: int) -> str:
    """Id of the QA pair of sub-task ``subtask`` of an episode."""
    return stable_hash("qa", episode_id_, subtask)


def split_bucket(key: str) -> int:
    """Bucket 0..99 of a split key; equals DuckDB ``('0x' || left(md5(key), 8))::UBIGINT % 100``."""
    return int(hashlib.md5(key.encode()).hexdigest()[:8], 16) % 100


def external_id(raw: Any) -> str | None:
    """The id a value of another tool's file stands for: a QA id is a string, wherever it is read.

    A string is itself (surrounding blanks stripped); an integer, or a float with an integral
    value, is its decimal text (``5`` and ``5.0`` mean ``"5"``), never a position in some order.
    Booleans, other types and blank strings are no id (None).
    """
    if isinstance(raw, bool):
        return None
    if isinstance(raw, float) and raw.is_integer():
        raw = int(raw)
    if isinstance(raw, int):
        return str(raw)
    if isinstance(raw, str) and raw.strip():
        return raw.strip()
    return None
