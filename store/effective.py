"""The one definition of a QA pair's *effective* (curated) values, of how they are stored, and of the review-status names.

Every reader of curated labels (the browse queries of :mod:`store.queries`, the item iterator of
:mod:`store.items`, ``annotations.corrections``, ``annotations.checks`` and ``annotations.exports``)
builds its SQL from :func:`effective_sql`; every writer (``annotations.corrections``, ingest, the
schema migration) goes through :func:`set_one_label_sql`, :func:`set_labels_sql` or
:func:`restore_from_events_sql`.

Storage (migration 7): a pair's current label lives in its own ``qa`` row, in the nullable
columns :data:`LABEL_COLUMNS` (``cl_label``, ``cl_failure_type``, ``cl_explanation``,
``cl_status``, ``cl_revision``, ``cl_updated_by``, ``cl_updated_at``), all NULL while the pair has
never been touched. Migration 8 adds :data:`MODE_COLUMN` (``cl_failure_mode``), the AHA mode of
``cl_failure_type``, written with it (:func:`failure_mode_of`): reading a stored mode costs a
browse query a column, where mapping the type in SQL cost it a 13-branch CASE to plan. ``current_label`` is a view of the rows whose ``cl_status`` is set (the same
columns as the table it replaced) and ``qa_effective`` a view of every pair's effective values.
There is no second copy to keep in step: a browse page is one statement on ``qa`` with no join.
The append-only ``annotation_event`` log stays the history; a pair's stored label is always its
latest event's new values (ingest restores it from the log for re-ingested pairs).

The rule:

* A pair without a current label (``cl_status`` NULL) is ``unreviewed`` and shows the generator's values.
* A pair with one shows its label / failure type / explanation (each column falls back to the
  generator's when NULL), *whatever its status*. ``accepted`` labels hold the generator's values
  by construction (``annotations.corrections`` derives the status), so only ``corrected`` and
  ``rejected`` pairs can differ from the generator.
* A ``rejected`` pair keeps its (possibly corrected) values for display and history, and is
  *excluded* from exports and consistency checks (:attr:`EffectiveSql.included`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from failgen_core.dataset.vocabulary import STORED_MODES, failure_mode_of

UNREVIEWED = "unreviewed"  # no review yet: the generator's values
ACCEPTED = "accepted"  # reviewed, the generator's values are right
CORRECTED = "corrected"  # reviewed, values differ from the generator's
REJECTED = "rejected"  # reviewed, the pair must not be used (left out of exports and checks)
REVIEW_STATUSES: tuple[str, ...] = (UNREVIEWED, ACCEPTED, CORRECTED, REJECTED)

# The current-label columns of qa: (qa column, current_label column, DuckDB type), in table order.
LABEL_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("cl_label", "label", "VARCHAR"),
    ("cl_failure_type", "failure_type", "VARCHAR"),
    ("cl_explanation", "explanation", "VARCHAR"),
    ("cl_status", "status", "VARCHAR"),  # NULL: never touched (unreviewed)
    ("cl_revision", "revision", "BIGINT"),  # event id of the pair's last event
    ("cl_updated_by", "updated_by", "VARCHAR"),
    ("cl_updated_at", "updated_at", "TIMESTAMP"),
)
# The mode of the stored failure type (migration 8): derived, set whenever cl_failure_type is.
MODE_COLUMN = "cl_failure_mode"


def failure_mode_case_sql(failure_type: str) -> str:
    """SQL of :func:`failure_mode_of` applied to the expression ``failure_type`` (NULL when unmapped)."""
    branches = " ".join(f"WHEN '{t}' THEN '{m}'" for t, m in STORED_MODES.items())
    return f"CASE {failure_type} {branches} END"


# The same, as the values an annotation event sets: (qa column, annotation_event column).
_EVENT_SOURCES: tuple[tuple[str, str], ...] = (
    ("cl_label", "new_label"), ("cl_failure_type", "new_failure_type"), ("cl_explanation", "new_explanation"),
    ("cl_status", "new_status"), ("cl_revision", "event_id"), ("cl_updated_by", "author"),
    ("cl_updated_at", "created_at"),
)


@dataclass(frozen=True)
class EffectiveSql:
    """SQL expressions of the effective values over the ``qa`` table (alias ``qa``); no join needed."""

    label: str  # effective label ("yes" / "no")
    failure_type: str  # effective failure type
    failure_mode: str  # AHA mode of the effective failure type
    explanation: str  # effective explanation (answer text)
    review_status: str  # one of REVIEW_STATUSES
    revision: str  # the pair's revision: event id of its last event, 0 when never touched
    updated_by: str  # who made the last event (NULL when never touched)
    updated_at: str  # when (NULL when never touched)
    included: str  # true when the pair may be exported / checked (not rejected)
    untouched: str  # true for a pair never touched: its effective values are the generator's columns


def effective_sql(qa: str = "q", *, stored_mode: bool = True) -> EffectiveSql:
    """The effective-value expressions for the alias ``qa`` of table ``qa``.

    Args:
        qa: alias of the ``qa`` table in the caller's query.
        stored_mode: read the mode from :data:`MODE_COLUMN`; False maps ``cl_failure_type`` in SQL
            instead (the same values: what migration 7's views did, before the column existed).

    Returns:
        The expressions (they read ``qa``'s own columns only).
    """
    status = f"coalesce({qa}.cl_status, '{UNREVIEWED}')"
    mode = (f"coalesce({qa}.{MODE_COLUMN}, {qa}.failure_mode)" if stored_mode else
            f"CASE WHEN {qa}.cl_failure_type IS NULL THEN {qa}.failure_mode "
            f"ELSE coalesce({failure_mode_case_sql(f'{qa}.cl_failure_type')}, {qa}.failure_mode) END")
    return EffectiveSql(
        label=f"coalesce({qa}.cl_label, {qa}.label)",
        failure_type=f"coalesce({qa}.cl_failure_type, {qa}.failure_type)",
        # A pair's mode changes only with a corrected failure type (a mode is stored with it).
        failure_mode=mode,
        explanation=f"coalesce({qa}.cl_explanation, {qa}.explanation)",
        review_status=status,
        revision=f"coalesce({qa}.cl_revision, 0)",
        updated_by=f"{qa}.cl_updated_by",
        updated_at=f"{qa}.cl_updated_at",
        included=f"{status} <> '{REJECTED}'",
        untouched=f"{qa}.cl_status IS NULL",
    )


def view_sql(*, stored_mode: bool = True) -> str:
    """``CREATE VIEW qa_effective``: every QA pair with its effective values (see the module rule).

    Args:
        stored_mode: see :func:`effective_sql` (False: the view as migration 7 made it).
    """
    e = effective_sql("q", stored_mode=stored_mode)
    return f"""CREATE OR REPLACE VIEW qa_effective AS
SELECT q.qa_id, q.episode_id, q.task, q.seed, q.subtask, q.question,
  {e.label} AS label, {e.failure_type} AS failure_type, {e.explanation} AS explanation,
  {e.review_status} AS review_status, {e.revision} AS revision, {e.included} AS included,
  {e.failure_mode} AS failure_mode, q.failure_keyframe, q.grid_path, q.shard_id,
  q.label AS original_label, q.failure_type AS original_failure_type, q.explanation AS original_explanation,
  q.failure_mode AS original_failure_mode,
  {e.updated_by} AS updated_by, {e.updated_at} AS updated_at
FROM qa q"""


def current_label_view_sql() -> str:
    """``CREATE VIEW current_label``: the stored current labels, with the columns of the former table."""
    cols = ", ".join(f"{qa_col} AS {name}" for qa_col, name, _ in LABEL_COLUMNS)
    return f"CREATE OR REPLACE VIEW current_label AS SELECT qa_id, {cols} FROM qa WHERE cl_status IS NOT NULL"


def set_one_label_sql(condition: str, values: Mapping[str, Any], params: Sequence[Any] = ()) -> tuple[str, list[Any]]:
    """``UPDATE qa`` of one pair's current label (or of some of its columns), and its parameters.

    Args:
        condition: selects the pair's row (``store.schema.point_condition`` without alias, or ``rowid = ?``).
        values: new values keyed by ``current_label`` name (label, failure_type, explanation,
            status, revision, updated_by, updated_at); a save passes only what changed. A new
            failure type also sets its mode (:data:`MODE_COLUMN`).
        params: the condition's parameters.

    Returns:
        The statement and its parameters.
    """
    by_name = {name: qa_col for qa_col, name, _ in LABEL_COLUMNS}
    sets = {by_name[name]: value for name, value in values.items()}
    if "failure_type" in values:
        sets[MODE_COLUMN] = failure_mode_of(values["failure_type"])
    sql = f"UPDATE qa SET {', '.join(f'{col} = ?' for col in sets)} WHERE {condition}"
    return sql, [*sets.values(), *params]


def set_labels_sql(source: str, *, stored_mode: bool = True) -> str:
    """``UPDATE qa`` of the current labels of the pairs in ``source``.

    Args:
        source: a relation (table, view or parenthesised query) with a ``qa_id`` column and one
            column per :data:`LABEL_COLUMNS` entry named as in ``current_label``
            (label, failure_type, explanation, status, revision, updated_by, updated_at), at most
            one row per qa_id.
        stored_mode: also set :data:`MODE_COLUMN` (False: migration 7, before the column existed).
    """
    sets = [f"{qa_col} = s.{name}" for qa_col, name, _ in LABEL_COLUMNS]
    if stored_mode:
        sets.append(f"{MODE_COLUMN} = {failure_mode_case_sql('s.failure_type')}")
    return f"UPDATE qa SET {', '.join(sets)} FROM {source} s WHERE qa.qa_id = s.qa_id"


def latest_events_sql(where: str = "true") -> str:
    """A query of each pair's current label as its latest event left it (``current_label`` columns).

    Args:
        where: a condition on ``annotation_event`` columns selecting the events considered.
    """
    cols = ", ".join(f"{src} AS {name}" for (_, src), (_, name, _) in zip(_EVENT_SOURCES, LABEL_COLUMNS, strict=True))
    return (f"(SELECT qa_id, {cols} FROM annotation_event WHERE {where} "
            "QUALIFY row_number() OVER (PARTITION BY qa_id ORDER BY event_id DESC) = 1)")


def restore_from_events_sql(event_condition: str) -> str:
    """``UPDATE qa``: set the current labels of the pairs whose events match ``event_condition`` from their latest event.

    Used by ingest for pairs whose rows come (back) into the store while the log holds events of them.

    Args:
        event_condition: a condition on ``annotation_event`` columns, e.g. ``qa_id IN (SELECT ...)``.
    """
    return set_labels_sql(latest_events_sql(event_condition))
