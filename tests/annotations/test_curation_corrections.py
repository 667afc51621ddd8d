"""Corrections: events plus current label in one transaction, conflicts, undo, history, bulk review."""

from __future__ import annotations

from datetime import datetime

import pytest

from annotations import corrections as C
from annotations.queries import matching_ids
from annotations.text import TextError
from store import QAFilter, Store
from tests.annotations.curation_factory import Dataset

T0 = datetime(2025, 1, 2, 3, 4, 5)


def _failure_qa(dataset: Dataset, ftype: str = "grasp") -> str:
    ep = next(e for e in dataset.episodes if e.failure_type == ftype)
    return next(q.qa_id for q in dataset.qa if q.episode_id == ep.episode_id and q.subtask == ep.failed_subtask)


def _count(store: Store, table: str) -> int:
    with store.cursor() as cur:
        return int(cur.execute(f"SELECT count(*) FROM {table}").fetchone()[0])


def test_edit_appends_an_event_and_updates_the_current_label(store: Store, dataset: Dataset) -> None:
    qa_id = _failure_qa(dataset)
    before = C.get_label(store, qa_id)
    assert (before.status, before.revision) == ("unreviewed", 0)
    after = C.edit(store, qa_id, author="alice", base_revision=0, failure_type="slip",
                   explanation="No, the red block slipped\x00 out.", note="looked at frame 2", now=T0)
    assert after.status == "corrected"
    assert after.explanation == "No, the red block slipped out."
    assert after.failure_type == "slip" and after.label == "no"
    assert after.revision >= 1 and after.updated_by == "alice" and after.updated_at == T0
    [event] = C.history(store, qa_id)
    assert event.event_id == after.revision
    assert (event.action, event.base_revision, event.author, event.note) == ("edit", 0, "alice", "looked at frame 2")
    assert (event.old_failure_type, event.new_failure_type) == ("grasp", "slip")
    assert (event.old_explanation, event.new_explanation) == (before.explanation, after.explanation)
    assert (event.old_status, event.new_status) == ("unreviewed", "corrected")
    # The store's browse queries see the corrected values.
    row = store.qa(qa_id)
    assert row["failure_type"] == "slip" and row["review_status"] == "corrected"
    assert store.revision() == after.revision


def test_stale_save_is_refused_as_a_conflict_naming_who_and_when(store: Store, dataset: Dataset) -> None:
    qa_id = _failure_qa(dataset)
    first = C.edit(store, qa_id, author="alice", base_revision=0, label="yes", now=T0)
    events = _count(store, "annotation_event")
    with pytest.raises(C.ConflictError) as info:
        C.edit(store, qa_id, author="bob", base_revision=0, explanation="No, something else.")
    message = str(info.value)
    assert "alice" in message and "2025-01-02 03:04:05" in message and f"revision {first.revision}" in message
    assert info.value.revision == first.revision and info.value.updated_by == "alice"
    for action in (C.accept, C.reject, C.undo):
        with pytest.raises(C.ConflictError):
            action(store, qa_id, author="bob", base_revision=0)
    assert _count(store, "annotation_event") == events  # nothing written
    assert C.get_label(store, qa_id).label == "yes"
    # Based on the current revision, the save goes through.
    assert C.accept(store, qa_id, author="bob", base_revision=first.revision).updated_by == "bob"


def test_accept_reject_and_status_rules(store: Store, dataset: Dataset) -> None:
    qa_id = _failure_qa(dataset)
    s = C.accept(store, qa_id, author="a", base_revision=0)
    assert s.status == "accepted" and s.values == s.original_values
    s = C.reject(store, qa_id, author="a", base_revision=s.revision)
    assert s.status == "rejected"
    s = C.edit(store, qa_id, author="a", base_revision=s.revision, explanation="No, it never closed.")
    assert s.status == "corrected"
    s = C.accept(store, qa_id, author="a", base_revision=s.revision)
    assert s.status == "corrected" and s.explanation == "No, it never closed."  # accepting keeps the correction
    s = C.edit(store, qa_id, author="a", base_revision=s.revision, explanation=s.original_explanation)
    assert s.status == "accepted"  # back to the generator's values
    with pytest.raises(C.AnnotationError, match="nothing to change"):
        C.edit(store, qa_id, author="a", base_revision=s.revision, explanation=s.original_explanation)
    with pytest.raises(C.AnnotationError, match="unknown QA pair"):
        C.accept(store, "nope", author="a", base_revision=0)


def test_undo_restores_the_previous_value_and_stacks(store: Store, dataset: Dataset) -> None:
    qa_id = _failure_qa(dataset)
    original = C.get_label(store, qa_id)
    with pytest.raises(C.AnnotationError, match="nothing to undo"):
        C.undo(store, qa_id, author="a", base_revision=0)
    s1 = C.edit(store, qa_id, author="a", base_revision=0, explanation="No, first.")
    s2 = C.edit(store, qa_id, author="b", base_revision=s1.revision, explanation="No, second.", label="yes")
    u1 = C.undo(store, qa_id, author="c", base_revision=s2.revision)
    assert (u1.explanation, u1.label, u1.status) == ("No, first.", "no", "corrected")
    u2 = C.undo(store, qa_id, author="c", base_revision=u1.revision)
    assert u2.values == original.values and u2.status == "unreviewed"
    with pytest.raises(C.AnnotationError, match="nothing to undo"):
        C.undo(store, qa_id, author="c", base_revision=u2.revision)
    # A new edit after undos is undone first; then the undo walks further back.
    s3 = C.edit(store, qa_id, author="d", base_revision=u2.revision, explanation="No, third.")
    assert C.undo(store, qa_id, author="d", base_revision=s3.revision).values == original.values
    actions = [e.action for e in C.history(store, qa_id)]
    assert actions == ["edit", "edit", "undo", "undo", "edit", "undo"]
    notes = [e.note for e in C.history(store, qa_id) if e.action == "undo"]
    assert notes[0] == f"undo of event {s2.revision} (edit)"


def test_invalid_text_is_refused_and_nothing_is_written(store: Store, dataset: Dataset) -> None:
    qa_id = _failure_qa(dataset)
    with pytest.raises(TextError, match="limit is 2,000"):
        C.edit(store, qa_id, author="a", base_revision=0, explanation="x" * 2001)
    with pytest.raises(TextError, match="'yes' or 'no'"):
        C.edit(store, qa_id, author="a", base_revision=0, label="perhaps")
    assert _count(store, "annotation_event") == 0
    html = "No, <i>the</i> gripper & <b>cube</b>."
    assert C.edit(store, qa_id, author="a", base_revision=0, explanation=html).explanation == html


def test_bulk_accept_and_reject_over_a_filter(store: Store, dataset: Dataset) -> None:
    ids = matching_ids(store, QAFilter(task="pick_cube", label="no"))
    expected = sorted(q.qa_id for q in dataset.qa if q.task == "pick_cube" and q.label == "no")
    assert ids == expected
    events = C.bulk_review(store, ids, action="reject", author="bulk", note="blurry")
    assert len(events) == len(ids)
    assert {e.new_status for e in events} == {"rejected"} and {e.note for e in events} == {"blurry"}
    assert len({e.event_id for e in events}) == len(ids)
    assert C.bulk_review(store, ids, action="reject", author="bulk") == []  # already rejected: skipped
    counts = C.status_counts(store)
    assert counts["rejected"] == len(ids) and counts["unreviewed"] == len(dataset.qa) - len(ids)
    many = matching_ids(store, QAFilter(review_status="unreviewed"))
    events = C.bulk_review(store, many, action="accept", author="bulk")
    assert len(events) == len(many) > 64  # the Arrow path of the writer
    assert C.status_counts(store) == {"unreviewed": 0, "accepted": len(many), "corrected": 0, "rejected": len(ids)}
    latest = C.get_label(store, many[-1])
    assert latest.revision == max(e.event_id for e in events)


def test_corrections_survive_closing_and_reopening(dataset: Dataset, store: Store) -> None:
    qa_id = _failure_qa(dataset)
    C.edit(store, qa_id, author="a", base_revision=0, explanation="No, durable.")
    store.close()
    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as again:
        assert C.get_label(again, qa_id).explanation == "No, durable."
        assert len(C.history(again, qa_id)) == 1


def test_two_threads_saving_on_one_revision_give_one_save_and_one_conflict(store: Store, dataset: Dataset) -> None:
    import threading

    qa_id = _failure_qa(dataset)
    results: list[str] = []
    barrier = threading.Barrier(2)

    def save(text: str) -> None:
        barrier.wait()
        try:
            C.edit(store, qa_id, author=text, base_revision=0, explanation=f"No, {text}.")
            results.append("saved")
        except C.ConflictError:
            results.append("conflict")

    threads = [threading.Thread(target=save, args=(name,)) for name in ("t1", "t2")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(results) == ["conflict", "saved"]
    assert len(C.history(store, qa_id)) == 1


def test_cli_review_verbs(store: Store, dataset: Dataset, capsys) -> None:
    import json

    from explorer.cli import main

    qa_id = _failure_qa(dataset)
    store.close()
    root = str(dataset.root)
    assert main(["review", "edit", root, qa_id, "--base-revision", "0", "--label", "yes", "--author", "cli"]) == 0
    state = json.loads(capsys.readouterr().out)
    assert state["label"] == "yes" and state["status"] == "corrected"
    assert main(["review", "accept", root, qa_id, "--base-revision", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("failatlas: error: conflict") and "changed by cli" in err
    assert main(["review", "undo", root, qa_id, "--base-revision", str(state["revision"])]) == 0
    capsys.readouterr()
    assert main(["review", "show", root, qa_id]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert [e["action"] for e in shown["history"]] == ["edit", "undo"] and shown["current"]["status"] == "unreviewed"
    assert main(["review", "bulk-accept", root]) == 2
    assert "at least one filter" in capsys.readouterr().err
    assert main(["review", "bulk-reject", root, "--task", "stack_blocks", "--label", "no"]) == 0
    n = sum(1 for q in dataset.qa if q.task == "stack_blocks" and q.label == "no")
    assert f"{n:,} changed" in capsys.readouterr().err
    assert main(["review", "edit", root, qa_id, "--base-revision", "2", "--explanation", "x" * 2001]) == 2
    assert "limit is 2,000" in capsys.readouterr().err


def test_matching_ids_with_a_split_and_a_label_filter(store: Store, dataset: Dataset) -> None:
    from annotations.splits import create_split

    create_split(store, "s", heldout_tasks=["open_drawer"])
    ids = matching_ids(store, QAFilter(split="s", split_part="test", label="yes"))
    assert ids == sorted(q.qa_id for q in dataset.qa if q.task == "open_drawer" and q.label == "yes")


def test_large_writes_checkpoint_and_stay_durable(store: Store, dataset: Dataset,
                                                  monkeypatch) -> None:
    wal = dataset.root / "store.duckdb.wal"
    ids = [q.qa_id for q in dataset.qa[:10]]
    C.bulk_review(store, ids[:5], action="accept", author="bulk")
    assert wal.exists() and wal.stat().st_size > 0  # below the threshold: left to DuckDB
    monkeypatch.setattr(C, "CHECKPOINT_AFTER_EVENTS", 2)
    assert len(C.bulk_review(store, ids[5:], action="reject", author="bulk")) == 5
    assert not wal.exists() or wal.stat().st_size == 0  # folded into the database file
    with store.cursor() as cur:
        assert cur.execute("SELECT count(*) FROM current_label WHERE status = 'rejected'").fetchall()[0][0] == 5
