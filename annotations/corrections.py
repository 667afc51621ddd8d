"""Label corrections and review: append-only events plus the current label, one transaction each.

Every change of a QA pair (edit, annotate, accept, reject, undo, import, adjudicate) appends one ``annotation_event``
row with the old and new values and stores the pair's new current label (in its ``qa`` row,
:mod:`store.effective`; the ``current_label`` view shows it) in the same transaction. A pair's *revision* is the id of its last event (0 while it
has none); every single-item save carries the revision it was based on and a stale one is refused
with a :class:`ConflictError` that names who changed the pair and when.

Status rules: reject gives ``rejected`` (the values stay as they were: a rejected correction is
still shown, exports leave the pair out); edit, accept and import give ``corrected`` when the
resulting values differ from the generator's, else ``accepted`` (so ``accepted`` and
``unreviewed`` always carry the generator's values); undo restores the values and status from
before the latest event not yet undone (undos stack: undo twice reverts two events). What a pair
*shows* is defined once, in :mod:`store.effective`, for every reader.

Team curation adds two actions: ``annotate`` (an annotator's full version of a pair, recorded
even when it equals the current values: agreeing is a judgement too) and ``adjudicate`` (a
reviewer's settled version of a pair the annotators disagreed on; being the pair's latest event,
it is what the pair shows). A write that names the writer's ``role`` is refused with
:class:`annotations.users.PermissionDenied`, before anything is written, unless the role may
write that action (:func:`annotations.users.check_action`); ``role=None`` is the single-user
explorer without users, where every action is allowed.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Iterable, Sequence
from dataclasses import replace
from datetime import UTC, datetime

import duckdb
import pyarrow as pa

from annotations.events import (  # re-exported: the records of this module's calls
    EVENT_COLUMNS,
    EVENT_SCHEMA,
    AnnotationError,
    AnnotationEvent,
    Change,
    ConflictError,
    LabelState,
)
from annotations.text import (
    TextError,
    clean_author,
    clean_explanation,
    clean_failure_type,
    clean_label,
    clean_note,
)
from annotations.users import check_action
from store.effective import (
    ACCEPTED,
    CORRECTED,
    REJECTED,
    REVIEW_STATUSES,
    UNREVIEWED,
    effective_sql,
    set_labels_sql,
    set_one_label_sql,
)
from store.protocols import StoreLike
from store.schema import point_condition

# One writer at a time inside the owner process: DuckDB would otherwise raise "Conflict on
# update" for two cursors touching one row, and event ids are allocated as max + 1.
_WRITE_LOCK = threading.RLock()
# The next event id of each open store, known after its first write (under _WRITE_LOCK): a save
# then skips the max(event_id) scan of the log, a fifth of its time at 1M QA pairs. Events are
# written only by this module; should anything else append one, annotation_event's primary key
# refuses the stale id, and the save rolls back and runs again on an id read from the log.
_NEXT_EVENT_ID: weakref.WeakKeyDictionary[StoreLike, int] = weakref.WeakKeyDictionary()
CHECKPOINT_AFTER_EVENTS = 1000  # a bulk write of at least this many events is followed by CHECKPOINT


_EFF = effective_sql("q")
_STATE_COLUMNS = f"""q.qa_id, {_EFF.label}, {_EFF.failure_type}, {_EFF.explanation}, {_EFF.review_status},
           {_EFF.revision}, {_EFF.updated_by}, {_EFF.updated_at}, q.label, q.failure_type, q.explanation"""
# The row id comes along (after the state's columns): a save updates the rows it read by row id,
# which DuckDB fetches directly instead of scanning for the key again (same transaction, so stable).
_STATE_SQL = f"SELECT {_STATE_COLUMNS}, q.rowid FROM qa q"


def _now() -> datetime:
    return datetime.now(UTC).replace(tzinfo=None)


def _state(r: tuple) -> LabelState:
    return LabelState(r[0], r[1], r[2], r[3], r[4], int(r[5]), r[6], r[7], r[8], r[9], r[10])


def _states(cur: duckdb.DuckDBPyConnection, qa_ids: Sequence[str],
            rowids: dict[str, int] | None = None) -> dict[str, LabelState]:
    """Current states of ``qa_ids`` (unknown ids are absent from the result); their qa row ids go into ``rowids``."""
    unique = sorted(set(qa_ids))
    if not unique:
        return {}
    if len(unique) == 1:
        where, params = point_condition(unique[0])
        rows = cur.execute(f"{_STATE_SQL} WHERE {where}", params).fetchall()
    elif len(unique) <= 64:
        marks = ", ".join("?" * len(unique))
        rows = cur.execute(f"{_STATE_SQL} WHERE q.qa_id IN ({marks})", unique).fetchall()
    else:
        ids = pa.table({"qa_id": pa.array(unique, pa.string())})
        cur.register("_wanted_ids", ids)
        try:
            rows = cur.execute(f"{_STATE_SQL} JOIN _wanted_ids w ON w.qa_id = q.qa_id").fetchall()
        finally:
            cur.unregister("_wanted_ids")
    if rowids is not None:
        rowids.update((r[0], int(r[11])) for r in rows)
    return {r[0]: _state(r) for r in rows}


def get_label(store: StoreLike, qa_id: str) -> LabelState:
    """The current label of one QA pair.

    Raises:
        AnnotationError: When the store has no such QA pair.
    """
    with store.cursor() as cur:
        state = _states(cur, [qa_id]).get(qa_id)
    if state is None:
        raise AnnotationError(f"unknown QA pair {qa_id!r}")
    return state


def get_labels(store: StoreLike, qa_ids: Sequence[str]) -> dict[str, LabelState]:
    """Current labels of several QA pairs, keyed by id (unknown ids are left out)."""
    with store.cursor() as cur:
        return _states(cur, qa_ids)


def history(store: StoreLike, qa_id: str) -> list[AnnotationEvent]:
    """Every event of one QA pair, oldest first."""
    cols = ", ".join(EVENT_COLUMNS)
    with store.cursor() as cur:
        rows = cur.execute(f"SELECT {cols} FROM annotation_event WHERE qa_id = ? ORDER BY event_id", [qa_id]).fetchall()
    return [AnnotationEvent(*r) for r in rows]


def _undo_target(events: Sequence[AnnotationEvent]) -> AnnotationEvent | None:
    """The latest event not yet undone (undo events cancel the latest live event before them)."""
    pending = 0
    for event in reversed(events):
        if event.action == "undo":
            pending += 1
        elif pending:
            pending -= 1
        else:
            return event
    return None


def _derive_status(values: tuple[str, str, str], state: LabelState) -> str:
    return ACCEPTED if values == state.original_values else CORRECTED


def _plan(change: Change, state: LabelState, *, event_id: int, author: str, created_at: datetime,
          events_of: dict[str, list[AnnotationEvent]], check_revision: bool) -> AnnotationEvent | None:
    """The event a change produces on ``state``; None when it changes nothing (bulk and import)."""
    if check_revision and change.base_revision is not None and change.base_revision != state.revision:
        raise ConflictError(state.qa_id, base_revision=change.base_revision, revision=state.revision,
                            updated_by=state.updated_by, updated_at=state.updated_at)
    note = change.note
    if change.action == "undo":
        target = _undo_target(events_of.get(state.qa_id, []))
        if target is None:
            raise AnnotationError(f"nothing to undo on QA pair {state.qa_id}")
        new = (target.old_label, target.old_failure_type, target.old_explanation)
        status = target.old_status
        note = note or f"undo of event {target.event_id} ({target.action})"
    else:
        new = (
            change.label if change.label is not None else state.label,
            change.failure_type if change.failure_type is not None else state.failure_type,
            change.explanation if change.explanation is not None else state.explanation,
        )
        if change.action == "reject" or change.status == REJECTED:
            status = REJECTED
        elif change.status == UNREVIEWED and new == state.original_values:
            status = UNREVIEWED
        else:
            # accepted/unreviewed always mean "the generator's values", corrected means "other values".
            status = _derive_status(new, state)
        if change.action == "edit" and new == state.values:
            raise AnnotationError(f"nothing to change on QA pair {state.qa_id}: the values are the current ones")
        if change.action == "import" and new == state.values and status == state.status:
            return None
    return AnnotationEvent(
        event_id=event_id, qa_id=state.qa_id, author=change.author or author, created_at=created_at,
        base_revision=state.revision, action=change.action,
        old_label=state.label, new_label=new[0], old_failure_type=state.failure_type, new_failure_type=new[1],
        old_explanation=state.explanation, new_explanation=new[2], old_status=state.status, new_status=status,
        note=note,
    )


def _write(cur: duckdb.DuckDBPyConnection, events: Sequence[AnnotationEvent], rowids: dict[str, int]) -> None:
    """Append events and store the current labels they lead to (inside the caller's transaction).

    The current label is stored in the pair's ``qa`` row (:mod:`store.effective`): one ``UPDATE``
    per pair for a few events (by the row id read in this transaction), one ``UPDATE ... FROM`` for many.
    """
    if len(events) <= 8:
        first: dict[str, AnnotationEvent] = {}
        final: dict[str, AnnotationEvent] = {}
        for e in events:
            first.setdefault(e.qa_id, e)
            final[e.qa_id] = e
        marks = ", ".join("?" * len(EVENT_COLUMNS))
        for e in events:
            cur.execute(f"INSERT INTO annotation_event ({', '.join(EVENT_COLUMNS)}) VALUES ({marks})",
                        [getattr(e, c) for c in EVENT_COLUMNS])
        for qa_id, e in final.items():
            new = {"label": e.new_label, "failure_type": e.new_failure_type, "explanation": e.new_explanation,
                   "status": e.new_status, "revision": e.event_id, "updated_by": e.author, "updated_at": e.created_at}
            before = first[qa_id]
            if before.base_revision:  # the pair has a stored label: write only what changed
                old = {"label": before.old_label, "failure_type": before.old_failure_type,
                       "explanation": before.old_explanation, "status": before.old_status}
                new = {k: v for k, v in new.items() if k not in old or old[k] != v}
            cur.execute(*set_one_label_sql("rowid = ?", new, [rowids[qa_id]]))
        return
    table = pa.table({c: [getattr(e, c) for e in events] for c in EVENT_COLUMNS}, schema=EVENT_SCHEMA)
    cur.register("_new_events", table)
    try:
        cur.execute(f"INSERT INTO annotation_event ({', '.join(EVENT_COLUMNS)}) SELECT * FROM _new_events")
        cur.execute(set_labels_sql(
            "(SELECT qa_id, new_label AS label, new_failure_type AS failure_type, new_explanation AS explanation, "
            "new_status AS status, event_id AS revision, author AS updated_by, created_at AS updated_at "
            "FROM _new_events QUALIFY row_number() OVER (PARTITION BY qa_id ORDER BY event_id DESC) = 1)"
        ))
    finally:
        cur.unregister("_new_events")


def apply_changes(store: StoreLike, changes: Sequence[Change], *, author: str, strict: bool = True,
                  now: datetime | None = None,
                  conflicts: list[tuple[int, ConflictError]] | None = None,
                  role: str | None = None) -> list[AnnotationEvent]:
    """Apply changes in order, in one transaction: all or nothing.

    Revisions are checked inside the write transaction (under the write lock), against the
    values the write will replace: a save that landed after the caller read its revisions is seen.

    Args:
        store: An open :class:`store.Store`.
        changes: The changes; several may touch one pair (each sees the previous one's result).
        author: Author of the events (a change's own ``author`` wins).
        strict: Check ``base_revision`` of changes that carry one (raise :class:`ConflictError`).
        now: Event time (defaults to the current UTC time).
        conflicts: With ``strict``, collect ``(index, ConflictError)`` of stale changes here and
            apply the others, instead of raising on the first.
        role: The writer's role: every action must be allowed to it (None: no check).

    Returns:
        The events written (changes that changed nothing write none).

    Raises:
        AnnotationError: Unknown pair, nothing to change or undo, or (ConflictError) a stale base.
        PermissionDenied: ``role`` may not write one of the actions (nothing is written).
        TextError: A value is invalid.
    """
    return _apply(store, changes, author=author, strict=strict, now=now, conflicts=conflicts, role=role)[0]


def _apply(store: StoreLike, changes: Sequence[Change], *, author: str, strict: bool = True,
           now: datetime | None = None, conflicts: list[tuple[int, ConflictError]] | None = None,
           role: str | None = None) -> tuple[list[AnnotationEvent], dict[str, LabelState]]:
    """See :func:`apply_changes`; also returns the new states of the touched pairs."""
    author = clean_author(author)
    if role is not None:
        for action in sorted({c.action for c in changes}):
            check_action(role, action, who=author)
    elif any(c.action == "adjudicate" for c in changes):
        check_action(None, "adjudicate", who=author)  # settling a disagreement always needs a reviewer
    created_at = (now or _now()).replace(tzinfo=None)
    with _WRITE_LOCK:
        known = _NEXT_EVENT_ID.pop(store, None)  # put back only after a commit
        reported = len(conflicts) if conflicts is not None else 0
        try:
            written, states, next_id = _apply_locked(store, changes, author=author, strict=strict,
                                                     created_at=created_at, conflicts=conflicts, next_id=known)
        except duckdb.ConstraintException:
            if known is None:
                raise
            # Someone else appended an event: the remembered id is taken. Read it from the log.
            if conflicts is not None:
                del conflicts[reported:]
            written, states, next_id = _apply_locked(store, changes, author=author, strict=strict,
                                                     created_at=created_at, conflicts=conflicts, next_id=None)
        _remember_next_id(store, next_id)
    if len(written) >= CHECKPOINT_AFTER_EVENTS:
        # A large write left a large WAL; folding it in now keeps the next single saves fast.
        store.checkpoint()
    return written, states


def _remember_next_id(store: StoreLike, next_id: int) -> None:
    try:
        _NEXT_EVENT_ID[store] = next_id
    except TypeError:  # a store object that cannot be weakly referenced: read the id each time
        pass


def _apply_locked(store: StoreLike, changes: Sequence[Change], *, author: str, strict: bool, created_at: datetime,
                  conflicts: list[tuple[int, ConflictError]] | None, next_id: int | None,
                  ) -> tuple[list[AnnotationEvent], dict[str, LabelState], int]:
    """One write transaction of :func:`_apply` (under ``_WRITE_LOCK``); also returns the next free event id.

    Args:
        next_id: the next event id when known, else None (read from the log).
    """
    with store.transaction() as cur:
        rowids: dict[str, int] = {}
        states = _states(cur, [c.qa_id for c in changes], rowids)
        missing = sorted({c.qa_id for c in changes} - set(states))
        if missing:
            more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
            raise AnnotationError(f"unknown QA pair {missing[0]!r}{more}")
        events_of: dict[str, list[AnnotationEvent]] = {}
        undo_ids = sorted({c.qa_id for c in changes if c.action == "undo"})
        if undo_ids:
            cols = ", ".join(EVENT_COLUMNS)
            marks = ", ".join("?" * len(undo_ids))
            rows = cur.execute(
                f"SELECT {cols} FROM annotation_event WHERE qa_id IN ({marks}) ORDER BY event_id", undo_ids
            ).fetchall()
            for r in rows:
                events_of.setdefault(r[1], []).append(AnnotationEvent(*r))
        if next_id is None:
            next_id = int(cur.execute("SELECT coalesce(max(event_id), 0) + 1 FROM annotation_event").fetchall()[0][0])
        written: list[AnnotationEvent] = []
        for index, change in enumerate(changes):
            state = states[change.qa_id]
            try:
                event = _plan(change, state, event_id=next_id, author=author, created_at=created_at,
                              events_of=events_of, check_revision=strict)
            except ConflictError as exc:
                if conflicts is None:
                    raise
                conflicts.append((index, exc))
                continue
            if event is None:
                continue
            written.append(event)
            events_of.setdefault(event.qa_id, []).append(event)
            states[event.qa_id] = replace(
                state, label=event.new_label, failure_type=event.new_failure_type,
                explanation=event.new_explanation, status=event.new_status, revision=event.event_id,
                updated_by=event.author, updated_at=created_at,
            )
            next_id += 1
        if written:
            _write(cur, written, rowids)
    return written, states, next_id


def _single(store: StoreLike, change: Change, author: str, now: datetime | None,
            role: str | None = None) -> LabelState:
    _, states = _apply(store, [change], author=author, now=now, role=role)
    return states[change.qa_id]


def edit(store: StoreLike, qa_id: str, *, author: str, base_revision: int, label: str | None = None,
         failure_type: str | None = None, explanation: str | None = None, note: str | None = None,
         now: datetime | None = None, role: str | None = None) -> LabelState:
    """Correct a pair's label, failure type and/or explanation.

    Args:
        store: An open :class:`store.Store`.
        qa_id: The pair.
        author: Who makes the change.
        base_revision: The revision the change is based on (``LabelState.revision`` as read).
        label: New label (``"yes"``/``"no"``), or None to keep it.
        failure_type: New failure type, or None to keep it.
        explanation: New explanation (plain text, sanitised, at most 2,000 characters), or None.
        note: Optional note kept with the event.
        now: Event time (defaults to now, UTC).
        role: The author's role (:mod:`annotations.users`); None: no role check.

    Returns:
        The pair's new state.

    Raises:
        ConflictError: ``base_revision`` is stale.
        PermissionDenied: ``role`` may not edit.
        TextError: A value is invalid or too long.
        AnnotationError: Unknown pair, or nothing would change.
    """
    change = Change(
        qa_id=qa_id, action="edit",
        label=None if label is None else clean_label(label),
        failure_type=None if failure_type is None else clean_failure_type(failure_type),
        explanation=None if explanation is None else clean_explanation(explanation),
        note=clean_note(note), base_revision=int(base_revision),
    )
    return _single(store, change, author, now, role)


def _full_change(action: str, qa_id: str, *, label: str, failure_type: str, explanation: str, note: str | None,
                 base_revision: int | None) -> Change:
    return Change(qa_id=qa_id, action=action, label=clean_label(label),
                  failure_type=clean_failure_type(failure_type), explanation=clean_explanation(explanation),
                  note=clean_note(note), base_revision=None if base_revision is None else int(base_revision))


def annotate(store: StoreLike, qa_id: str, *, author: str, base_revision: int, label: str, failure_type: str,
             explanation: str, note: str | None = None, now: datetime | None = None,
             role: str | None = None) -> LabelState:
    """Record an annotator's full version of a pair, even when it equals the current values.

    The team workflow's save: in an assignment batch, each annotator's version of a pair is their
    last ``edit``, ``annotate`` or ``accept`` of it (:mod:`annotations.agreement`), so agreeing
    with what the pair shows must write an event too. Arguments as for :func:`edit`, but every
    value is required.
    """
    change = _full_change("annotate", qa_id, label=label, failure_type=failure_type, explanation=explanation,
                          note=note, base_revision=base_revision)
    return _single(store, change, author, now, role)


def adjudicate(store: StoreLike, qa_id: str, *, author: str, role: str, label: str, failure_type: str,
               explanation: str, note: str | None = None, base_revision: int | None = None,
               now: datetime | None = None) -> LabelState:
    """Settle a pair the annotators disagreed on: a reviewer's version becomes what the pair shows.

    Args:
        store: An open :class:`store.Store`.
        qa_id: The pair.
        author: The reviewer.
        role: The reviewer's role: ``reviewer`` or ``admin`` (anything else is refused).
        label: The settled label; failure_type and explanation likewise.
        failure_type: The settled failure type.
        explanation: The settled explanation.
        note: Kept with the event (e.g. which annotator's version was picked).
        base_revision: Checked when given (a stale one raises :class:`ConflictError`).
        now: Event time.

    Raises:
        PermissionDenied: ``role`` may not adjudicate.
    """
    change = _full_change("adjudicate", qa_id, label=label, failure_type=failure_type, explanation=explanation,
                          note=note, base_revision=base_revision)
    return _single(store, change, author, now, role)


def accept(store: StoreLike, qa_id: str, *, author: str, base_revision: int, note: str | None = None,
           now: datetime | None = None, role: str | None = None) -> LabelState:
    """Mark the pair's current label as reviewed and right (see :func:`edit` for the arguments)."""
    change = Change(qa_id=qa_id, action="accept", note=clean_note(note), base_revision=int(base_revision))
    return _single(store, change, author, now, role)


def reject(store: StoreLike, qa_id: str, *, author: str, base_revision: int, note: str | None = None,
           now: datetime | None = None, role: str | None = None) -> LabelState:
    """Mark the pair as rejected: exports leave it out (see :func:`edit` for the arguments)."""
    change = Change(qa_id=qa_id, action="reject", note=clean_note(note), base_revision=int(base_revision))
    return _single(store, change, author, now, role)


def undo(store: StoreLike, qa_id: str, *, author: str, base_revision: int, note: str | None = None,
         now: datetime | None = None, role: str | None = None) -> LabelState:
    """Append an event restoring the values from before the latest event not yet undone.

    Raises:
        AnnotationError: The pair has nothing left to undo.
        ConflictError: ``base_revision`` is stale.
        PermissionDenied: ``role`` may not undo.
    """
    change = Change(qa_id=qa_id, action="undo", note=clean_note(note), base_revision=int(base_revision))
    return _single(store, change, author, now, role)


def bulk_review(store: StoreLike, qa_ids: Iterable[str], *, action: str, author: str, note: str | None = None,
                now: datetime | None = None, role: str | None = None) -> list[AnnotationEvent]:
    """Accept or reject many pairs in one transaction; pairs already in that state are skipped.

    Args:
        store: An open :class:`store.Store`.
        qa_ids: The pairs (e.g. every id of a filter, see :func:`annotations.queries.matching_ids`).
        action: ``"accept"`` or ``"reject"``.
        author: Who makes the change.
        note: Optional note kept with each event.
        now: Event time.
        role: The author's role (None: no role check).

    Returns:
        The events written.
    """
    if action not in ("accept", "reject"):
        raise TextError(f"bulk action must be 'accept' or 'reject', got {action!r}")
    if role is not None:
        check_action(role, action, who=author)
    ids = sorted(set(qa_ids))
    note = clean_note(note)
    with _WRITE_LOCK:
        states = get_labels(store, ids)
        missing = sorted(set(ids) - set(states))
        if missing:
            more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
            raise AnnotationError(f"unknown QA pair {missing[0]!r}{more}")
        changes = []
        for qa_id in ids:
            state = states[qa_id]
            target = REJECTED if action == "reject" else _derive_status(state.values, state)
            if state.status != target:
                changes.append(Change(qa_id=qa_id, action=action, note=note, base_revision=state.revision))
        return apply_changes(store, changes, author=author, now=now, role=role) if changes else []


def status_counts(store: StoreLike) -> dict[str, int]:
    """Number of QA pairs per review status (every status present, zero included)."""
    with store.cursor() as cur:
        rows = cur.execute(f"SELECT {_EFF.review_status}, count(*) FROM qa q GROUP BY 1").fetchall()
    out = dict.fromkeys(REVIEW_STATUSES, 0)
    out.update({str(s): int(n) for s, n in rows})
    return out
