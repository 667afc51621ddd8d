"""Store.items / items_to_arrow / items_to_pandas: typed curated items, in qa_id order, paths checked."""

from __future__ import annotations

from dataclasses import FrozenInstanceError, fields

import pytest

from store import QAFilter, QAItem, Store, StoreError, StoreLike
from store.items import ITEM_SCHEMA
from tests.store.conftest import put_label


def _label(st: Store, qa_id: str, *, label: str, status: str, revision: int) -> None:
    with st.transaction() as cur:
        put_label(cur, qa_id, label=label, failure_type="slip", explanation="No, it slipped.", status=status,
                  revision=revision, updated_by="t")


def test_items_are_typed_ordered_and_leave_rejected_out(ingested: Store) -> None:
    st = ingested
    assert isinstance(st, StoreLike)
    ids = [r[0] for r in st.sql("SELECT qa_id FROM qa ORDER BY qa_id").rows]
    _label(st, ids[0], label="no", status="corrected", revision=1)
    _label(st, ids[1], label="no", status="rejected", revision=2)
    items = list(st.items())
    assert all(isinstance(it, QAItem) for it in items)
    assert [it.qa_id for it in items] == [i for i in ids if i != ids[1]]
    first = items[0]
    assert (first.label, first.failure_type, first.failure_mode, first.review_status, first.revision) == (
        "no", "slip", "slip", "corrected", 1)
    assert first.explanation == "No, it slipped." and first.original_explanation != first.explanation
    assert first.image_path == st.root.resolve() / first.grid_path and first.image_path.is_absolute()
    assert first.split is None and first.part is None
    # Keyset batches give the same items as one batch; rejected come back when asked for.
    assert list(st.items(batch_size=7)) == items
    assert [it.qa_id for it in st.items(include_rejected=True)] == ids
    with pytest.raises(FrozenInstanceError):
        first.label = "yes"  # type: ignore[misc]


def test_items_by_split_and_part(ingested: Store) -> None:
    st = ingested
    episodes = [r[0] for r in st.sql("SELECT episode_id FROM episode ORDER BY episode_id").rows]
    with st.transaction() as cur:
        cur.execute("INSERT INTO split VALUES ('s', 1, now()::TIMESTAMP, '{}')")
        for i, ep in enumerate(episodes):
            cur.execute("INSERT INTO split_assignment VALUES ('s', 1, ?, ?)", [ep, ("train", "test")[i % 2]])
    test_eps = set(episodes[1::2])
    test = list(st.items(split="s", part="test"))
    assert test and {it.episode_id for it in test} == test_eps
    assert {(it.split, it.part) for it in test} == {("s", "test")}
    assert len(list(st.items(QAFilter(task=test[0].task), split="s"))) == st.sql(
        "SELECT count(*) FROM qa WHERE task = ?", [test[0].task]).rows[0][0]
    with pytest.raises(StoreError, match="part needs split"):
        list(st.items(part="test"))


def test_escaping_grid_path_has_no_image_path(ingested: Store) -> None:
    st = ingested
    qa_id = st.sql("SELECT min(qa_id) FROM qa").rows[0][0]
    with st.transaction() as cur:
        cur.execute("UPDATE qa SET grid_path = '../../etc/passwd' WHERE qa_id = ?", [qa_id])
    item = next(st.items())
    assert item.qa_id == qa_id and item.grid_path == "../../etc/passwd" and item.image_path is None


def test_arrow_and_pandas_views(ingested: Store) -> None:
    st = ingested
    table = st.items_to_arrow(QAFilter(label="no"))
    assert table.schema == ITEM_SCHEMA
    frame = st.items_to_pandas(QAFilter(label="no"))
    assert list(frame.columns) == [f.name for f in fields(QAItem)]
    assert len(frame) == table.num_rows == st.sql("SELECT count(*) FROM qa WHERE label = 'no'").rows[0][0]
    assert list(frame["qa_id"]) == sorted(frame["qa_id"])
    assert frame["image_path"].iloc[0] == str(st.root.resolve() / frame["grid_path"].iloc[0])
