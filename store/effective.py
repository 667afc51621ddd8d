"""The one definition of a QA pair's *effective* (curated) values and of the review-status names.

Every reader of curated labels (the browse queries of :mod:`store.queries`, the item iterator of
:mod:`store.items`, ``annotations.corrections``, ``annotations.checks`` and ``annotations.exports``)
builds its SQL from :func:`effective_sql`; migration 4 creates the ``qa_effective`` view from the
same fragments for the SQL console.

The rule:

* A pair without a ``current_label`` row is ``unreviewed`` and shows the generator's values.
* A pair with a ``current_label`` row shows that row's label / failure type / explanation
  (each column falls back to the generator's when NULL), *whatever its status*. ``accepted`` rows
  hold the generator's values by construction (``annotations.corrections`` derives the status), so
  only ``corrected`` and ``rejected`` pairs can differ from the generator.
* A ``rejected`` pair keeps its (possibly corrected) values for display and history, and is
  *excluded* from exports and consistency checks (:attr:`EffectiveSql.included`).
"""

from __future__ import annotations

from dataclasses import dataclass

from failgen_core.vocabulary import FAILURE_MODES, NOMINAL, UNKNOWN

UNREVIEWED = "unreviewed"  # no review yet: the generator's values
ACCEPTED = "accepted"  # reviewed, the generator's values are right
CORRECTED = "corrected"  # reviewed, values differ from the generator's
REJECTED = "rejected"  # reviewed, the pair must not be used (left out of exports and checks)
REVIEW_STATUSES: tuple[str, ...] = (UNREVIEWED, ACCEPTED, CORRECTED, REJECTED)


@dataclass(frozen=True)
class EffectiveSql:
    """SQL expressions of the effective values over ``qa`` (alias ``qa``) LEFT JOIN ``current_label``."""

    label: str  # effective label ("yes" / "no")
    failure_type: str  # effective failure type
    failure_mode: str  # AHA mode of the effective failure type
    explanation: str  # effective explanation (answer text)
    review_status: str  # one of REVIEW_STATUSES
    revision: str  # the pair's revision: event id of its last event, 0 when never touched
    included: str  # true when the pair may be exported / checked (not rejected)
    join: str  # "LEFT JOIN current_label <cl> ON <cl>.qa_id = <qa>.qa_id"


def effective_sql(qa: str = "q", cl: str = "cl") -> EffectiveSql:
    """The effective-value expressions for table aliases ``qa`` (table ``qa``) and ``cl`` (``current_label``).

    Args:
        qa: alias of the ``qa`` table in the caller's query.
        cl: alias of the ``current_label`` table (joined with :attr:`EffectiveSql.join`).

    Returns:
        The expressions; use them with ``LEFT JOIN current_label {cl} ON {cl}.qa_id = {qa}.qa_id``.
    """
    status = f"coalesce({cl}.status, '{UNREVIEWED}')"
    failure_type = f"coalesce({cl}.failure_type, {qa}.failure_type)"
    modes = " ".join(f"WHEN '{t}' THEN '{m}'" for t, m in {NOMINAL: NOMINAL, **FAILURE_MODES, UNKNOWN: UNKNOWN}.items())
    return EffectiveSql(
        label=f"coalesce({cl}.label, {qa}.label)",
        failure_type=failure_type,
        # Only a corrected failure type can change the mode: no CASE over rows without a label row.
        failure_mode=f"CASE WHEN {cl}.failure_type IS NULL THEN {qa}.failure_mode "
        f"ELSE coalesce(CASE {cl}.failure_type {modes} END, {qa}.failure_mode) END",
        explanation=f"coalesce({cl}.explanation, {qa}.explanation)",
        review_status=status,
        revision=f"coalesce({cl}.revision, 0)",
        included=f"{status} <> '{REJECTED}'",
        join=f"LEFT JOIN current_label {cl} ON {cl}.qa_id = {qa}.qa_id",
    )


def view_sql() -> str:
    """``CREATE VIEW qa_effective``: every QA pair with its effective values (see the module rule)."""
    e = effective_sql("q", "cl")
    return f"""CREATE OR REPLACE VIEW qa_effective AS
SELECT q.qa_id, q.episode_id, q.task, q.seed, q.subtask, q.question,
  {e.label} AS label, {e.failure_type} AS failure_type, {e.explanation} AS explanation,
  {e.review_status} AS review_status, {e.revision} AS revision, {e.included} AS included,
  {e.failure_mode} AS failure_mode, q.failure_keyframe, q.grid_path, q.shard_id,
  q.label AS original_label, q.failure_type AS original_failure_type, q.explanation AS original_explanation,
  q.failure_mode AS original_failure_mode,
  cl.updated_by, cl.updated_at
FROM qa q {e.join}"""
