"""Selections over the store used by bulk review: the ids of every QA pair matching a filter."""

from __future__ import annotations

from store.protocols import StoreLike
from store.queries import QAFilter, build_filter


def matching_ids(store: StoreLike, flt: QAFilter) -> list[str]:
    """Every qa_id matching ``flt`` (the store's browse filter), sorted.

    Args:
        store: An open :class:`store.Store`.
        flt: The filter, as used by the browser's pages and facets.

    Returns:
        The ids, in qa_id order.
    """
    with store.cursor() as cur:
        parts = build_filter(cur, flt)
        rows = cur.execute(f"SELECT q.qa_id {parts.from_sql} {parts.where_sql} ORDER BY q.qa_id",
                           parts.params).fetchall()
    return [r[0] for r in rows]
