"""The current label stored in qa (store.effective) stays what the event log says after every kind of write."""

from __future__ import annotations

import json
from typing import Any

from annotations import corrections as C
from annotations.jsonl import import_corrections
from store import QAFilter, Store
from store.effective import latest_events_sql
from tests.annotations.curation_factory import Dataset, make_dataset

_LABEL = "qa_id, label, failure_type, explanation, status, revision, updated_by"


def _rows(store: Store, sql: str) -> dict[str, tuple[Any, ...]]:
    with store.cursor() as cur:
        return {r[0]: r[1:] for r in cur.execute(sql).fetchall()}


def assert_consistent(store: Store) -> None:
    """Stored labels == each pair's latest event; every reader shows the same effective values."""
    stored = _rows(store, f"SELECT {_LABEL} FROM current_label")
    from_log = _rows(store, f"SELECT {_LABEL} FROM {latest_events_sql()} e WHERE qa_id IN (SELECT qa_id FROM qa)")
    assert stored == from_log
    view = {r["qa_id"]: r for r in store.sql("SELECT * FROM qa_effective").dicts()}
    ids = sorted(view)
    labels = C.get_labels(store, ids)
    paged: dict[str, dict[str, Any]] = {}
    after = None
    while True:
        page = store.page(after_qa_id=after, limit=29)
        paged.update({r["qa_id"]: r for r in page.rows})
        if (after := page.next_after) is None:
            break
    assert sorted(paged) == ids
    for qa_id in ids:
        state, row, one = labels[qa_id], view[qa_id], store.qa(qa_id)
        assert one is not None
        expected = (*stored[qa_id][:4], stored[qa_id][4]) if qa_id in stored else (
            row["original_label"], row["original_failure_type"], row["original_explanation"], "unreviewed", 0)
        label, failure_type, explanation, status, revision = expected
        label = label or row["original_label"]
        failure_type = failure_type or row["original_failure_type"]
        explanation = explanation or row["original_explanation"]
        for r in (row, one, paged[qa_id]):
            assert (r["label"], r["failure_type"], r["explanation"], r["review_status"]) == (
                label, failure_type, explanation, status), qa_id
        assert (state.values, state.status, state.revision) == ((label, failure_type, explanation), status, revision)
        assert row["revision"] == one["label_revision"] == revision
    counts = store.facets()
    assert counts["total"] == len(ids)
    assert counts["review_status"] == {s: n for s, n in C.status_counts(store).items() if n}


def test_every_kind_of_write_keeps_the_stored_label_equal_to_the_log(store: Store, dataset: Dataset) -> None:
    ids = sorted(q.qa_id for q in dataset.qa)
    assert_consistent(store)
    s = C.edit(store, ids[0], author="a", base_revision=0, label="no", explanation="No, it slipped.",
               failure_type="slip")
    assert_consistent(store)
    s = C.reject(store, ids[0], author="b", base_revision=s.revision)
    assert_consistent(store)
    s = C.undo(store, ids[0], author="b", base_revision=s.revision)
    assert_consistent(store)
    s = C.accept(store, ids[1], author="a", base_revision=0)
    assert_consistent(store)
    C.undo(store, ids[1], author="a", base_revision=s.revision)
    assert C.get_label(store, ids[1]).status == "unreviewed"  # a row at status unreviewed, revision > 0
    assert_consistent(store)
    flip = {"yes": "no", "no": "yes"}[C.get_label(store, ids[2]).label]
    lines = [json.dumps({"qa_id": ids[2], "explanation": "Imported."}),
             json.dumps({"qa_id": ids[3], "action": "reject"}),
             json.dumps({"qa_id": ids[2], "label": flip})]  # two lines on one pair: the last one wins
    assert import_corrections(store, lines, author="imp").applied == 3
    assert_consistent(store)
    # Many events in one transaction take the bulk path (UPDATE ... FROM the new events).
    assert len(C.bulk_review(store, ids[4:30], action="reject", author="bulk")) == 26
    assert_consistent(store)
    assert len(C.bulk_review(store, ids[4:30], action="accept", author="bulk")) == 26
    assert_consistent(store)
    changes = [C.Change(qa_id=ids[30], action="edit", explanation=f"No, step {i}.") for i in range(3)]
    assert len(C.apply_changes(store, changes, author="seq")) == 3
    assert C.get_label(store, ids[30]).explanation == "No, step 2."
    assert_consistent(store)


def test_re_ingested_and_new_pairs_get_their_labels(store: Store, dataset: Dataset) -> None:
    ids = sorted(q.qa_id for q in dataset.qa)
    s = C.edit(store, ids[5], author="a", base_revision=0, explanation="No, it dropped it.")
    C.reject(store, ids[6], author="a", base_revision=0)
    C.edit(store, ids[5], author="b", base_revision=s.revision, label={"yes": "no", "no": "yes"}[s.label])
    before = {r["qa_id"]: r for r in store.sql("SELECT * FROM qa_effective").dicts()}
    # A shard whose rows left the store comes back: its pairs get what their latest events left.
    with store.transaction() as cur:
        cur.execute("DELETE FROM keyframe WHERE episode_id IN (SELECT episode_id FROM episode WHERE shard_id = 's0000')")
        for table in ("qa", "episode", "shard"):
            cur.execute(f"DELETE FROM {table} WHERE shard_id = 's0000'")
    assert store.sql("SELECT count(*) FROM current_label").rows == [(0,)]
    assert store.ingest().rows == len(ids)
    assert {r["qa_id"]: r for r in store.sql("SELECT * FROM qa_effective").dicts()} == before
    assert_consistent(store)
    # New data (and the rewrite of qa in qa_id order that follows it) keeps every stored label.
    make_dataset(dataset.root, tasks=("push_button",), shard_id="s0001")
    report = store.ingest(recluster_min_rows=0)
    assert report.rows > 0 and report.reclustered
    after = {r["qa_id"]: r for r in store.sql("SELECT * FROM qa_effective").dicts()}
    assert {k: after[k] for k in before} == before
    new = set(after) - set(before)
    assert new and {after[k]["review_status"] for k in new} == {"unreviewed"}
    assert store.page(QAFilter(review_status="rejected")).rows[0]["qa_id"] == ids[6]
    assert_consistent(store)


def test_facets_of_a_filter_matching_nothing(store: Store) -> None:
    counts = store.facets(QAFilter(text="no explanation says this"))
    assert counts["total"] == 0
    assert all(counts[d] == {} for d in ("task", "failure_type", "failure_mode", "keyframe", "label",
                                         "review_status", "split", "correct"))
