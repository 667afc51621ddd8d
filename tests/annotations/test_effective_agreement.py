"""One meaning of "the current label": every reader agrees on every pair after edits, rejects and undos."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from annotations import checks
from annotations import corrections as C
from annotations.exports import ExportOptions, export
from annotations.splits import create_split
from store import Store
from store.effective import REJECTED, REVIEW_STATUSES, current_label_view_sql, view_sql
from tests.annotations.curation_factory import Dataset


def _curate(store: Store, dataset: Dataset) -> dict[str, str]:
    """A sequence of edits / accepts / rejects / undos over a few pairs; returns role -> qa_id."""
    yes = [q for q in dataset.qa if q.label == "yes"]
    no = [q for q in dataset.qa if q.label == "no"]
    roles = {
        "corrected_then_rejected": yes[0].qa_id,  # the defect: yes -> no, then reject
        "corrected": yes[1].qa_id,
        "corrected_type": no[0].qa_id,
        "accepted": no[1].qa_id,
        "rejected": no[2].qa_id,
        "undone_reject": no[3].qa_id,
        "edit_undone_twice": yes[2].qa_id,
        "reject_after_accept_undone": yes[3].qa_id,
    }
    s = C.edit(store, roles["corrected_then_rejected"], author="a", base_revision=0, label="no",
               explanation="No, it slipped.", failure_type="slip")
    C.reject(store, s.qa_id, author="b", base_revision=s.revision)
    C.edit(store, roles["corrected"], author="a", base_revision=0, label="no", explanation="No, it dropped it.")
    C.edit(store, roles["corrected_type"], author="a", base_revision=0, failure_type="rotation_z")
    C.accept(store, roles["accepted"], author="a", base_revision=0)
    C.reject(store, roles["rejected"], author="a", base_revision=0)
    s = C.reject(store, roles["undone_reject"], author="a", base_revision=0)
    C.undo(store, s.qa_id, author="a", base_revision=s.revision)
    s = C.edit(store, roles["edit_undone_twice"], author="a", base_revision=0, explanation="Yes, fine.")
    s = C.edit(store, s.qa_id, author="a", base_revision=s.revision, label="no")
    s = C.undo(store, s.qa_id, author="a", base_revision=s.revision)
    C.undo(store, s.qa_id, author="a", base_revision=s.revision)
    s = C.accept(store, roles["reject_after_accept_undone"], author="a", base_revision=0)
    s = C.reject(store, s.qa_id, author="a", base_revision=s.revision)
    s = C.undo(store, s.qa_id, author="a", base_revision=s.revision)
    return roles


def _export_rows(store: Store, tmp_path: Path) -> dict[str, dict[str, dict[str, Any]]]:
    """format -> qa_id -> {label, answer, failure_type, status} as each export wrote them."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    llava = tmp_path / "llava"
    export(store, ExportOptions(format="llava", split="main"), llava)
    out["llava"] = {r["id"]: {"answer": r["conversations"][1]["value"]}
                    for p in ("train", "val", "test") for r in json.loads((llava / f"{p}.json").read_text())}
    vqa = tmp_path / "vqa"
    export(store, ExportOptions(format="vqa", split="main", images="none"), vqa)
    out["vqa"] = {}
    for p in ("train", "val", "test"):
        for q, a in zip((vqa / f"questions_{p}.jsonl").read_text().splitlines(),
                        (vqa / f"answers_{p}.jsonl").read_text().splitlines(), strict=True):
            q, a = json.loads(q), json.loads(a)
            out["vqa"][a["qa_id"]] = {"answer": a["text"], "label": a["label"], "failure_type": q["category"]}
    pqdir = tmp_path / "parquet"
    export(store, ExportOptions(format="parquet", split="main", images="none"), pqdir)
    out["parquet"] = {r["qa_id"]: {"answer": r["answer"], "label": r["label"], "failure_type": r["failure_type"],
                                   "failure_mode": r["failure_mode"], "status": r["status"]}
                      for p in ("train", "val", "test") for r in pq.read_table(pqdir / f"{p}.parquet").to_pylist()}
    hf = tmp_path / "hf"
    export(store, ExportOptions(format="hf", split="main"), hf)
    out["hf"] = {r["qa_id"]: {"answer": r["answer"], "label": r["label"], "failure_type": r["failure_type"],
                              "failure_mode": r["failure_mode"], "status": r["status"]}
                 for f in sorted((hf / "data").glob("*.parquet")) for r in pq.read_table(f).to_pylist()}
    return out


def test_every_reader_agrees_on_every_pair(store: Store, dataset: Dataset, tmp_path: Path) -> None:
    create_split(store, "main", heldout_tasks=["open_drawer"], val_percent=30)
    roles = _curate(store, dataset)
    ids = [q.qa_id for q in dataset.qa]
    labels = C.get_labels(store, ids)
    view = {r["qa_id"]: r for r in store.sql("SELECT * FROM qa_effective").dicts()}
    paged: dict[str, dict[str, Any]] = {}
    after = None
    while True:
        page = store.page(after_qa_id=after, limit=17)
        paged.update({r["qa_id"]: r for r in page.rows})
        if page.next_after is None:
            break
        after = page.next_after
    items = {it.qa_id: it for it in store.items()} if hasattr(store, "items") else None
    exported = _export_rows(store, tmp_path)
    report = checks.run_checks(store, images="skip")
    flagged = {(f.rule, f.qa_id) for f in report.findings}
    episodes = {e.episode_id: e for e in dataset.episodes}
    status_counts = C.status_counts(store)

    # The defect on main: Store.qa() showed "yes" while corrections.get_label() showed "no".
    assert store.qa(roles["corrected_then_rejected"])["label"] == "no"
    assert labels[roles["corrected_then_rejected"]].status == REJECTED
    assert labels[roles["corrected_type"]].failure_type == "rotation_z"
    assert labels[roles["undone_reject"]].status == "unreviewed"
    assert labels[roles["edit_undone_twice"]].values == next(
        (q.label, q.failure_type, q.explanation) for q in dataset.qa if q.qa_id == roles["edit_undone_twice"])
    assert labels[roles["reject_after_accept_undone"]].status == "accepted"

    counted = dict.fromkeys(REVIEW_STATUSES, 0)
    for qa_id in ids:
        state = labels[qa_id]
        one = store.qa(qa_id)
        assert one is not None
        for row in (one, paged[qa_id], view[qa_id]):
            assert (row["label"], row["failure_type"], row["explanation"]) == state.values, qa_id
            assert row["review_status"] == state.status, qa_id
        assert one["label_revision"] == state.revision == view[qa_id]["revision"]
        assert one["failure_mode"] == view[qa_id]["failure_mode"]
        if items is not None:
            if state.status == REJECTED:
                assert qa_id not in items
            else:
                it = items[qa_id]
                assert (it.label, it.failure_type, it.explanation, it.review_status) == (*state.values, state.status)
                assert it.failure_mode == one["failure_mode"]
        counted[state.status] += 1
        # Exports: rejected pairs are left out of all four, every other pair carries its values.
        for fmt, rows in exported.items():
            if state.status == REJECTED:
                assert qa_id not in rows, (fmt, qa_id)
                continue
            row = rows[qa_id]
            assert row["answer"] == state.explanation, (fmt, qa_id)
            assert row.get("label", state.label) == state.label, (fmt, qa_id)
            assert row.get("failure_type", state.failure_type) == state.failure_type, (fmt, qa_id)
            assert row.get("status", state.status) == state.status, (fmt, qa_id)
            assert row.get("failure_mode", one["failure_mode"]) == one["failure_mode"], (fmt, qa_id)
        # Checks: rejected pairs are not checked; the label rules read the effective label.
        ep = episodes[one["episode_id"]]
        expect_yes_after = (state.status != REJECTED and state.label == "yes" and ep.failed_subtask is not None
                            and one["subtask"] >= ep.failed_subtask)
        assert (("yes_after_failure", qa_id) in flagged) == expect_yes_after, qa_id
        expect_no_before = (state.status != REJECTED and state.label == "no" and ep.failed_subtask is not None
                            and one["subtask"] < ep.failed_subtask)
        assert (("no_before_failure", qa_id) in flagged) == expect_no_before, qa_id
    assert report.checked == len(ids) - counted[REJECTED]
    assert status_counts == counted
    assert store.stats()["by_review_status"] == {k: v for k, v in counted.items() if v}
    assert store.facets()["review_status"] == {k: v for k, v in counted.items() if v}


def test_the_views_are_the_one_definition(store: Store) -> None:
    """The stored qa_effective and current_label views are exactly what store.effective builds today."""
    sql = "SELECT sql FROM duckdb_views() WHERE view_name = ?"
    for name, make in (("qa_effective", view_sql), ("current_label", current_label_view_sql)):
        with store.cursor() as cur:
            stored = cur.execute(sql, [name]).fetchall()[0][0]
            cur.execute("BEGIN TRANSACTION")
            cur.execute(make().replace(f"VIEW {name}", f"VIEW {name}_now"))
            fresh = cur.execute(sql, [f"{name}_now"]).fetchall()[0][0]
            cur.execute("ROLLBACK")
        assert stored == fresh.replace(f"{name}_now", name)
