"""Assignment batches: QA pairs handed to annotators as per-user queues, each pair to ``overlap`` of them.

A batch is chosen by a SQL filter over ``qa_effective``'s columns, run through the store's
read-only console (:meth:`store.Store.sql`), so a filter can read but never write. The plan is a
pure function of its inputs (:func:`plan`): the matching pairs sorted by id (the first ``limit``
of them), pair ``i`` going to the ``overlap`` annotators that follow ``i * overlap`` round the
list of users; every user gets the same number of pairs, give or take one.

A batch remembers the last annotation event before it (``after_event``): a user's event on one of
their pairs after that is what counts as done (:func:`status`) and as their version of the pair
(:mod:`annotations.agreement`).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime
from typing import Any

import duckdb

from annotations.events import AnnotationError
from annotations.users import can_edit, get_user
from store.errors import ReadOnlyQueryError
from store.protocols import StoreLike

__all__ = ["DONE_ACTIONS", "AssignmentError", "Batch", "QueueStatus", "UserQueue", "batch_names", "batches_of", "create_batch",
           "get_batch", "plan", "queue", "queue_for", "status"]

# The events of an assigned user on a pair that make it done for them.
DONE_ACTIONS: tuple[str, ...] = ("edit", "annotate", "accept", "reject")


class AssignmentError(AnnotationError):
    """A batch that cannot be made or read (bad filter, unknown user or batch, bad overlap)."""


@dataclass(frozen=True)
class Batch:
    """One assignment batch."""

    name: str
    where: str
    users: tuple[str, ...]
    overlap: int
    limit: int | None
    after_event: int
    created_at: datetime
    created_by: str | None
    pairs: int = 0  # distinct QA pairs in the batch
    per_user: dict[str, int] = field(default_factory=dict)  # pairs per user

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {"name": self.name, "where": self.where, "users": list(self.users), "overlap": self.overlap,
                "limit": self.limit, "after_event": self.after_event, "created_at": self.created_at.isoformat(),
                "created_by": self.created_by, "pairs": self.pairs, "per_user": dict(self.per_user)}


@dataclass(frozen=True)
class QueueStatus:
    """Progress of one user in one batch."""

    batch: str
    user: str
    assigned: int
    done: int

    @property
    def remaining(self) -> int:
        """Pairs not done yet."""
        return self.assigned - self.done

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {"batch": self.batch, "user": self.user, "assigned": self.assigned, "done": self.done,
                "remaining": self.remaining}


@dataclass(frozen=True)
class UserQueue:
    """One user's queue in one batch: the pairs in their order, each with whether it is done."""

    batch: str
    user: str
    qa_ids: tuple[str, ...]
    done: tuple[bool, ...]

    @property
    def total(self) -> int:
        """Pairs in the queue."""
        return len(self.qa_ids)

    @property
    def done_count(self) -> int:
        """Pairs done."""
        return sum(self.done)

    def marked_done(self, qa_id: str) -> UserQueue:
        """This queue with ``qa_id`` done (unchanged when it is not in the queue)."""
        if qa_id not in self.qa_ids:
            return self
        return replace(self, done=tuple(d or q == qa_id for q, d in zip(self.qa_ids, self.done, strict=True)))

    def position(self, qa_id: str | None) -> int | None:
        """0-based place of ``qa_id`` in the queue (None: not in it)."""
        try:
            return self.qa_ids.index(qa_id) if qa_id is not None else None
        except ValueError:
            return None

    def next_open(self, qa_id: str | None) -> str | None:
        """The first pair not done after ``qa_id`` (from the start when it is not in the queue), wrapping.

        None when every pair is done.
        """
        here = self.position(qa_id)
        start = 0 if here is None else here + 1
        n = self.total
        for k in range(n):
            i = (start + k) % n
            if not self.done[i] and i != here:
                return self.qa_ids[i]
        return None

    def previous(self, qa_id: str | None) -> str | None:
        """The pair before ``qa_id`` (the last one when ``qa_id`` is not in the queue); None at the start."""
        here = self.position(qa_id)
        if here is None:
            return self.qa_ids[-1] if self.qa_ids else None
        return self.qa_ids[here - 1] if here > 0 else None


def plan(qa_ids: Sequence[str], users: Sequence[str], *, overlap: int,
         limit: int | None = None) -> dict[str, list[str]]:
    """Each user's queue: the pairs sorted by id (first ``limit``), pair i to users i*overlap ... round the list.

    Raises:
        AssignmentError: No users, a user named twice, or an overlap outside 1..len(users).
    """
    users = list(users)
    if not users:
        raise AssignmentError("give at least one annotator (--to a,b)")
    if len(set(users)) != len(users):
        raise AssignmentError(f"an annotator is named twice in --to {','.join(users)}")
    if not 1 <= overlap <= len(users):
        raise AssignmentError(f"--overlap must be within 1..{len(users)} (the number of annotators), got {overlap}")
    if limit is not None and limit < 1:
        raise AssignmentError(f"--limit must be at least 1, got {limit}")
    ids = sorted(set(qa_ids))[:limit]
    queues: dict[str, list[str]] = {u: [] for u in users}
    for i, qa_id in enumerate(ids):
        for k in range(overlap):
            queues[users[(i * overlap + k) % len(users)]].append(qa_id)
    return queues


def _matching(store: StoreLike, where: str) -> list[str]:
    where = (where or "").strip()
    if not where:
        raise AssignmentError("--where needs a condition over qa_effective's columns, e.g. \"label = 'no'\"")
    query = f"SELECT qa_id FROM qa_effective WHERE ({where})"
    try:
        rows = store.sql(query).rows
    except ReadOnlyQueryError as exc:
        raise AssignmentError(f"--where {where!r} refused: {exc}") from None
    except duckdb.Error as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise AssignmentError(f"--where {where!r} is not a valid filter over qa_effective: {first}") from None
    return [str(r[0]) for r in rows]


def create_batch(store: StoreLike, name: str, *, where: str, users: Sequence[str], overlap: int,
                 limit: int | None = None, created_by: str | None = None, now: datetime | None = None) -> Batch:
    """Make the batch ``name``: the pairs ``where`` selects, queued per user (:func:`plan`).

    Args:
        store: An open :class:`store.Store`.
        name: The batch name (new).
        where: A SQL condition over ``qa_effective``'s columns (read-only; checked by the store's console).
        users: The annotators: users of the store whose role may edit.
        overlap: Annotators per pair.
        limit: At most this many pairs.
        created_by: Who made it.
        now: Creation time (UTC).

    Raises:
        AssignmentError: A bad filter, an unknown user or one who may not edit, an existing batch,
            or a filter that matches nothing.
    """
    name = (name or "").strip()
    if not name:
        raise AssignmentError("--name must not be empty")
    for user in users:
        found = get_user(store, user)
        if found is None:
            raise AssignmentError(f"no user {user!r}; add them with `failatlas users ROOT add {user} --role annotator`")
        if not can_edit(found.role):
            raise AssignmentError(f"user {user!r} is a {found.role} and may not edit labels; assign annotators")
    queues = plan(_matching(store, where), users, overlap=overlap, limit=limit)
    pairs = len({q for queue in queues.values() for q in queue})
    if not pairs:
        raise AssignmentError(f"--where {where!r} matches no QA pair")
    created = (now or datetime.now(UTC)).replace(tzinfo=None)
    with store.transaction() as cur:
        if cur.execute("SELECT count(*) FROM assignment_batch WHERE name = ?", [name]).fetchall()[0][0]:
            raise AssignmentError(f"batch {name!r} exists; choose another --name")
        after = int(cur.execute("SELECT coalesce(max(event_id), 0) FROM annotation_event").fetchall()[0][0])
        cur.execute("INSERT INTO assignment_batch VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                    [name, where, json.dumps(list(users)), overlap, limit, after, created, created_by])
        rows = [(name, user, pos, qa_id) for user, queue in queues.items() for pos, qa_id in enumerate(queue)]
        cur.executemany("INSERT INTO assignment VALUES (?, ?, ?, ?)", rows)
    return Batch(name=name, where=where, users=tuple(users), overlap=overlap, limit=limit, after_event=after,
                 created_at=created, created_by=created_by, pairs=pairs,
                 per_user={u: len(q) for u, q in queues.items()})


def get_batch(store: StoreLike, name: str) -> Batch:
    """The batch ``name``.

    Raises:
        AssignmentError: There is no such batch.
    """
    with store.cursor() as cur:
        rows = cur.execute("SELECT name, where_sql, users, overlap, max_pairs, after_event, created_at, created_by "
                           "FROM assignment_batch WHERE name = ?", [name]).fetchall()
        if not rows:
            known = [r[0] for r in cur.execute("SELECT name FROM assignment_batch ORDER BY name").fetchall()]
            raise AssignmentError(f"no assignment batch {name!r}; batches: {', '.join(known) or 'none'}")
        counts = cur.execute("SELECT user_name, count(*) FROM assignment WHERE batch = ? GROUP BY 1",
                             [name]).fetchall()
        pairs = cur.execute("SELECT count(DISTINCT qa_id) FROM assignment WHERE batch = ?", [name]).fetchall()[0][0]
    r = rows[0]
    users = tuple(json.loads(r[2]))
    per_user = {u: 0 for u in users} | {str(u): int(n) for u, n in counts}
    return Batch(name=r[0], where=r[1], users=users, overlap=int(r[3]), limit=r[4], after_event=int(r[5]),
                 created_at=r[6], created_by=r[7], pairs=int(pairs), per_user=per_user)


def queue(store: StoreLike, batch: str, user: str) -> list[tuple[str, bool]]:
    """A user's queue in a batch, in order: (qa_id, done)."""
    b = get_batch(store, batch)
    marks = ", ".join("?" * len(DONE_ACTIONS))
    with store.cursor() as cur:
        rows = cur.execute(
            f"""SELECT a.qa_id, EXISTS (SELECT 1 FROM annotation_event e WHERE e.qa_id = a.qa_id
                   AND e.author = a.user_name AND e.event_id > ? AND e.action IN ({marks}))
                FROM assignment a WHERE a.batch = ? AND a.user_name = ? ORDER BY a.position""",
            [b.after_event, *DONE_ACTIONS, batch, user]).fetchall()
    return [(str(q), bool(d)) for q, d in rows]


def status(store: StoreLike, *, batch: str | None = None) -> list[QueueStatus]:
    """Per batch (all, or ``batch``) and user: pairs assigned and done (see :data:`DONE_ACTIONS`)."""
    if batch is not None:
        get_batch(store, batch)  # an unknown batch is an error, not an empty table
    marks = ", ".join("?" * len(DONE_ACTIONS))
    where = "WHERE a.batch = ?" if batch is not None else ""
    with store.cursor() as cur:
        rows = cur.execute(
            f"""SELECT a.batch, a.user_name, count(*) AS assigned,
                   count(*) FILTER (WHERE EXISTS (SELECT 1 FROM annotation_event e WHERE e.qa_id = a.qa_id
                       AND e.author = a.user_name AND e.event_id > b.after_event AND e.action IN ({marks}))) AS done
                FROM assignment a JOIN assignment_batch b ON b.name = a.batch {where}
                GROUP BY a.batch, a.user_name, b.created_at ORDER BY b.created_at, a.batch, a.user_name""",
            [*DONE_ACTIONS, *([batch] if batch is not None else [])]).fetchall()
    return [QueueStatus(batch=str(b), user=str(u), assigned=int(n), done=int(d)) for b, u, n, d in rows]


def queue_for(store: StoreLike, user: str) -> list[UserQueue]:
    """Every queue of ``user``, oldest batch first (empty when they have none)."""
    with store.cursor() as cur:
        names = [str(r[0]) for r in cur.execute(
            "SELECT b.name FROM assignment_batch b WHERE EXISTS (SELECT 1 FROM assignment a "
            "WHERE a.batch = b.name AND a.user_name = ?) ORDER BY b.created_at, b.name", [user]).fetchall()]
    out = []
    for name in names:
        items = queue(store, name, user)
        out.append(UserQueue(batch=name, user=user, qa_ids=tuple(q for q, _ in items),
                             done=tuple(d for _, d in items)))
    return out


def batches_of(store: StoreLike, qa_id: str) -> list[str]:
    """The batches that hold ``qa_id``, oldest first."""
    with store.cursor() as cur:
        rows = cur.execute(
            "SELECT b.name FROM assignment_batch b WHERE EXISTS (SELECT 1 FROM assignment a "
            "WHERE a.batch = b.name AND a.qa_id = ?) ORDER BY b.created_at, b.name", [qa_id]).fetchall()
    return [str(r[0]) for r in rows]


def batch_names(store: StoreLike) -> list[str]:
    """Every batch, oldest first."""
    with store.cursor() as cur:
        rows = cur.execute("SELECT name FROM assignment_batch ORDER BY created_at, name").fetchall()
    return [str(r[0]) for r in rows]
