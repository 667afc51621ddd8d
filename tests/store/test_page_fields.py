"""Summary pages (what the explorer's results list asks for) hold the full rows' values, page for page."""

from __future__ import annotations

import pytest

from annotations import corrections
from store import QAFilter, Store
from store.errors import FilterError

SUMMARY_KEYS = ["qa_id", "episode_id", "task", "seed", "subtask", "label", "failure_type", "failure_mode",
                "failure_keyframe", "grid_path", "review_status", "label_revision"]


def _pages(st: Store, flt: QAFilter, fields: str) -> list[list[dict]]:
    pages, after = [], None
    while True:
        page = st.page(flt, after_qa_id=after, limit=7, fields=fields)
        pages.append(page.rows)
        if page.next_after is None:
            return pages
        after = page.next_after


@pytest.mark.parametrize("flt", [
    QAFilter(), QAFilter(label="no"), QAFilter(failure_mode="rotation"), QAFilter(text="slipped"),
    QAFilter(review_status="corrected"),
])
def test_summary_pages_are_the_full_pages_cut_to_their_columns(ingested: Store, flt: QAFilter) -> None:
    """Same rows, same order, same cursors, same values in every summary column (labels edited first)."""
    ids = [r["qa_id"] for r in ingested.page(limit=12).rows]
    state = corrections.get_label(ingested, ids[0])
    corrections.edit(ingested, ids[0], author="t", base_revision=state.revision, failure_type="rotation_y",
                     explanation="No, it slipped while turning.")
    flipped = ingested.page(QAFilter(label="no"), after_qa_id=ids[0], limit=1).rows[0]["qa_id"]
    state = corrections.get_label(ingested, flipped)
    corrections.edit(ingested, flipped, author="t", base_revision=state.revision, label="yes", failure_type="none")
    assert ingested.qa(flipped)["label"] == "yes"
    full, summary = _pages(ingested, flt, "full"), _pages(ingested, flt, "summary")
    assert sum(map(len, full)) > 0
    assert [[{k: r[k] for k in SUMMARY_KEYS} for r in rows] for rows in full] == summary
    assert all(set(r) == set(SUMMARY_KEYS) for rows in summary for r in rows)


def test_summary_pages_keep_split_and_prediction_columns(ingested: Store) -> None:
    """A split or run filter adds its columns to summary rows as to full ones."""
    with ingested.transaction() as cur:
        cur.execute("INSERT INTO split VALUES ('s', 1, now()::TIMESTAMP, '{}')")
        cur.execute("INSERT INTO split_assignment SELECT 's', 1, episode_id, 'test' FROM episode")
    rows = ingested.page(QAFilter(split="s", split_part="test"), limit=3, fields="summary").rows
    assert [r["split_part"] for r in rows] == ["test"] * 3 and rows[0]["split"] == "s"


def test_unknown_fields_are_refused(ingested: Store) -> None:
    with pytest.raises(FilterError, match="fields must be one of full, summary, got 'all'"):
        ingested.page(fields="all")
