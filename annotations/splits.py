"""Leakage-safe, named and versioned train/val/test splits.

Assignment is per episode *group*: a nominal episode and all its perturbations share the task and
the seed, so the group key is ``f"{task}:{seed}"`` and the whole group lands in one part.
Held-out tasks go to ``test`` entirely (as AHA holds out tasks); every other group goes to
``val`` when ``split_bucket(key) < val_percent`` and to ``train`` otherwise, where
:func:`failgen_core.dataset.ids.split_bucket` is the first 32 bits of the key's md5 modulo 100 (the same
value DuckDB computes in SQL, which is where the assignment runs). A ``seed`` salts the key
(``f"{seed}:{task}:{seed_of_episode}"``) to draw a different but equally reproducible split.

Each call of :func:`create_split` stores a new version of the named split; earlier versions stay.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

import duckdb

from failgen_core.dataset.ids import split_bucket
from failgen_core.errors import FailAtlasError
from store.protocols import StoreLike

PARTS = ("train", "val", "test")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


class SplitError(FailAtlasError, ValueError):
    """A split request that cannot be honoured (bad name, unknown task or split, bad percent)."""


@dataclass(frozen=True)
class SplitRef:
    """A reference to a stored split: ``NAME``, ``NAME@VERSION``, optionally ``:PART``."""

    name: str  # split name
    version: int | None  # None = the latest version
    part: str | None  # None = every part


@dataclass(frozen=True)
class SplitCount:
    """Number of episodes and QA pairs of one (part, task, failure type) cell of a split."""

    part: str
    task: str
    failure_type: str
    episodes: int
    qa_pairs: int


@dataclass(frozen=True)
class SplitInfo:
    """A stored split version with its parameters and counts."""

    name: str
    version: int
    created_at: datetime
    params: dict[str, Any]  # heldout_tasks, val_percent, seed, key (how groups were hashed)
    counts: tuple[SplitCount, ...]  # per part, task and failure type

    def totals(self) -> dict[str, dict[str, int]]:
        """Episodes and QA pairs per part: ``{part: {"episodes": n, "qa_pairs": m}}``."""
        out = {p: {"episodes": 0, "qa_pairs": 0} for p in PARTS}
        for c in self.counts:
            out[c.part]["episodes"] += c.episodes
            out[c.part]["qa_pairs"] += c.qa_pairs
        return out

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (used by ``failatlas split --json`` and export manifests)."""
        return {
            "name": self.name,
            "version": self.version,
            "created_at": self.created_at.isoformat(),
            "params": self.params,
            "totals": self.totals(),
            "counts": [c.__dict__ for c in self.counts],
        }


def group_key(task: str, seed: int, *, salt: int | None = None) -> str:
    """The split key of an episode group (``task:seed``, prefixed by ``salt:`` when salted)."""
    return f"{task}:{seed}" if salt is None else f"{salt}:{task}:{seed}"


def assign_part(task: str, seed: int, *, heldout_tasks: Sequence[str], val_percent: int,
                salt: int | None = None) -> str:
    """The part of one episode group, computed in Python (the SQL in :func:`create_split` agrees)."""
    if task in set(heldout_tasks):
        return "test"
    return "val" if split_bucket(group_key(task, seed, salt=salt)) < val_percent else "train"


def parse_split_ref(text: str) -> SplitRef:
    """Parse ``NAME``, ``NAME:PART``, ``NAME@V`` or ``NAME@V:PART``.

    Raises:
        SplitError: On an empty name, a non-integer version or an unknown part.
    """
    name, _, part = text.partition(":")
    name, at, version_text = name.partition("@")
    if not _NAME.match(name):
        raise SplitError(f"bad split name {name!r}: use letters, digits, '_', '.', '-' (at most 64)")
    version: int | None = None
    if at:
        if not version_text.isdigit() or int(version_text) < 1:
            raise SplitError(f"bad split version {version_text!r} in {text!r}: expected a positive integer")
        version = int(version_text)
    if part and part not in PARTS:
        raise SplitError(f"unknown split part {part!r} in {text!r}; expected one of {', '.join(PARTS)}")
    return SplitRef(name=name, version=version, part=part or None)


def create_split(store: StoreLike, name: str, *, heldout_tasks: Sequence[str] = (), val_percent: int = 10,
                 ignore_unknown: bool = False,
                 seed: int | None = None, now: datetime | None = None) -> SplitInfo:
    """Assign every episode of the store to train/val/test and save it as a new split version.

    Args:
        store: An open :class:`store.Store`.
        name: Split name; a new version is added when the name exists.
        heldout_tasks: Tasks whose episodes all go to ``test``.
        ignore_unknown: Drop held-out tasks the store has no episodes of (a default set) instead of failing.
        val_percent: Percentage (0-100) of the remaining episode groups that go to ``val``.
        seed: Optional salt of the group key, to draw another reproducible split.
        now: Creation time (defaults to the current UTC time).

    Returns:
        The stored split with its counts.

    Raises:
        SplitError: On a bad name or percent, an unknown held-out task, or an empty store.
    """
    if not _NAME.match(name):
        raise SplitError(f"bad split name {name!r}: use letters, digits, '_', '.', '-' (at most 64)")
    if isinstance(val_percent, bool) or not isinstance(val_percent, int) or not 0 <= val_percent <= 100:
        raise SplitError(f"val percent must be an integer from 0 to 100, got {val_percent!r}")
    heldout = sorted(set(heldout_tasks))
    created_at = (now or datetime.now(UTC)).replace(tzinfo=None)
    params = {
        "heldout_tasks": heldout,
        "val_percent": val_percent,
        "seed": seed,
        "key": "md5(task:seed)" if seed is None else "md5(seed:task:episode_seed)",
    }
    prefix = "" if seed is None else f"{seed}:"
    with store.transaction() as cur:
        known = {r[0] for r in cur.execute("SELECT DISTINCT task FROM episode").fetchall()}
        if not known:
            raise SplitError("the store has no episodes; ingest a dataset first")
        unknown = [t for t in heldout if t not in known]
        if unknown and ignore_unknown:  # a default held-out set: keep the tasks this store has
            heldout = [t for t in heldout if t in known]
            params["heldout_tasks"] = heldout
        elif unknown:
            raise SplitError(f"unknown held-out task(s) {', '.join(unknown)}; known tasks: {', '.join(sorted(known))}")
        version = int(cur.execute("SELECT coalesce(max(version), 0) + 1 FROM split WHERE name = ?", [name]).fetchall()[0][0])
        cur.execute(
            "INSERT INTO split (name, version, created_at, params) VALUES (?, ?, ?, ?)",
            [name, version, created_at, json.dumps(params, sort_keys=True)],
        )
        cur.execute(
            """
            INSERT INTO split_assignment (name, version, episode_id, part)
            SELECT ?, ?, episode_id,
                   CASE WHEN list_contains(?::VARCHAR[], task) THEN 'test'
                        WHEN ('0x' || left(md5(? || task || ':' || CAST(seed AS VARCHAR)), 8))::UBIGINT % 100 < ?
                             THEN 'val'
                        ELSE 'train' END
            FROM episode
            """,
            [name, version, heldout, prefix, val_percent],
        )
    return get_split(store, name, version)


def resolve_version(cur: duckdb.DuckDBPyConnection, name: str, version: int | None) -> int:
    """The stored version of ``name`` (latest when ``version`` is None); raises SplitError if absent."""
    if version is None:
        latest = cur.execute("SELECT max(version) FROM split WHERE name = ?", [name]).fetchall()[0][0]
        if latest is None:
            names = [r[0] for r in cur.execute("SELECT DISTINCT name FROM split ORDER BY name").fetchall()]
            known = ", ".join(names) if names else "none yet; run 'failatlas split'"
            raise SplitError(f"no split named {name!r} (known: {known})")
        return int(latest)
    found = cur.execute("SELECT 1 FROM split WHERE name = ? AND version = ?", [name, version]).fetchall()
    if not found:
        raise SplitError(f"split {name!r} has no version {version}")
    return version


def get_split(store: StoreLike, name: str, version: int | None = None) -> SplitInfo:
    """A stored split version (the latest by default) with its counts per part, task and type."""
    with store.cursor() as cur:
        version = resolve_version(cur, name, version)
        created_at, params = cur.execute(
            "SELECT created_at, params FROM split WHERE name = ? AND version = ?", [name, version]
        ).fetchall()[0]
        rows = cur.execute(
            """
            SELECT a.part, e.task, e.failure_type, count(DISTINCT e.episode_id), count(q.qa_id)
            FROM split_assignment a
            JOIN episode e USING (episode_id)
            LEFT JOIN qa q ON q.episode_id = e.episode_id
            WHERE a.name = ? AND a.version = ?
            GROUP BY ALL ORDER BY ALL
            """,
            [name, version],
        ).fetchall()
    counts = tuple(SplitCount(part=p, task=t, failure_type=f, episodes=int(n), qa_pairs=int(m))
                   for p, t, f, n, m in rows)
    return SplitInfo(name=name, version=version, created_at=created_at, params=json.loads(params), counts=counts)


def list_splits(store: StoreLike) -> list[tuple[str, int, datetime]]:
    """Every stored (name, version, created_at), sorted by name then version."""
    with store.cursor() as cur:
        rows = cur.execute("SELECT name, version, created_at FROM split ORDER BY name, version").fetchall()
    return [(str(n), int(v), c) for n, v, c in rows]
