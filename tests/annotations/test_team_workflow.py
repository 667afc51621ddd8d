"""Two annotators and a reviewer: assign 20 pairs with overlap 2, annotate (5 planted disagreements),
measure agreement (checked against plain formulas here), adjudicate the 5, export the settled labels."""

from __future__ import annotations

import json
import subprocess
import sys
from datetime import datetime, timedelta
from pathlib import Path

import pyarrow.parquet as pq

from annotations import assignments, corrections, splits, users
from store import Store
from tests.annotations.curation_factory import Dataset

T0 = datetime(2025, 1, 6, 9, 0, 0)


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "explorer", *args], capture_output=True, text=True, timeout=120)


def _cohen_kappa(a: list[str], b: list[str]) -> float:
    """Cohen's kappa by its definition: (p_o - p_e) / (1 - p_e)."""
    n = len(a)
    p_o = sum(x == y for x, y in zip(a, b, strict=True)) / n
    p_e = sum((a.count(c) / n) * (b.count(c) / n) for c in set(a) | set(b))
    return (p_o - p_e) / (1 - p_e)


def _nominal_alpha(a: list[str], b: list[str]) -> float:
    """Krippendorff's alpha, nominal, two raters, no missing values: 1 - D_o / D_e from the coincidences."""
    values = a + b
    n = len(values)
    disagreeing = sum(x != y for x, y in zip(a, b, strict=True))
    d_o = 2 * disagreeing / n
    counts = {c: values.count(c) for c in set(values)}
    d_e = sum(counts[c] * counts[k] for c in counts for k in counts if c != k) / (n * (n - 1))
    return 1 - d_o / d_e


def _export_labels(root: str, out: Path, *require: str) -> dict[str, dict]:
    res = _cli("export", root, "--format", "parquet", "--split", "main", "--out", str(out), "--images", "none",
               *require)
    assert res.returncode == 0, res.stderr
    rows = {}
    for part in ("train", "val", "test"):
        for r in pq.read_table(out / f"{part}.parquet").to_pylist():
            rows[r["qa_id"]] = r
    return rows


def test_assign_annotate_agree_adjudicate_export(store: Store, dataset: Dataset, tmp_path: Path) -> None:
    for name, role in (("alice", "annotator"), ("bob", "annotator"), ("rita", "reviewer")):
        users.add_user(store, name, role=role)
    splits.create_split(store, "main", heldout_tasks=[], val_percent=20)
    last = dataset.qa[-1]
    corrections.edit(store, last.qa_id, author="before", base_revision=0,  # an event before the batch
                     label="no" if last.label == "yes" else "yes")
    store.close()
    root = str(dataset.root)
    made = _cli("assign", root, "--name", "week1", "--where", "task IN ('pick_cube', 'stack_blocks')",
                "--to", "alice,bob", "--overlap", "2", "--limit", "20")
    assert made.returncode == 0, made.stderr

    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as st:
        queue = [q for q, _ in assignments.queue(st, "week1", "alice")]
        assert len(queue) == 20 and queue == [q for q, _ in assignments.queue(st, "week1", "bob")]
        planted = queue[3:8]
        labels: dict[str, list[str]] = {"alice": [], "bob": []}
        for i, qa_id in enumerate(queue):  # alice at one pair per 10 s, bob 20 s after her, one per 15 s
            state = corrections.get_label(st, qa_id)
            ftype = state.failure_type
            corrections.annotate(st, qa_id, author="alice", role="annotator", base_revision=state.revision,
                                 label=state.label, failure_type=ftype, explanation=state.explanation,
                                 now=T0 + timedelta(seconds=10 * i))
            labels["alice"].append(state.label)
        for i, qa_id in enumerate(queue):
            state = corrections.get_label(st, qa_id)
            if qa_id in planted:
                label = "no" if state.label == "yes" else "yes"
                ftype = "slip" if state.failure_type != "slip" else "grasp"
                corrections.edit(st, qa_id, author="bob", role="annotator", base_revision=state.revision,
                                 label=label, failure_type=ftype, explanation=f"Bob disagrees about {label}.",
                                 now=T0 + timedelta(seconds=500 + 15 * i))
            else:
                label = state.label
                reviewed = corrections.accept(st, qa_id, author="rita", role="reviewer", base_revision=state.revision,
                                              now=T0 + timedelta(seconds=499))  # no version of bob's
                corrections.annotate(st, qa_id, author="bob", role="annotator", base_revision=reviewed.revision,
                                     label=label, failure_type=state.failure_type, explanation=state.explanation,
                                     now=T0 + timedelta(seconds=500 + 15 * i))
            labels["bob"].append(label)
        progress = {(s.user, s.done, s.remaining) for s in assignments.status(st)}
        assert progress == {("alice", 20, 0), ("bob", 20, 0)}
        assert len(set(labels["alice"])) == 2  # both labels occur: kappa is defined

    figures = _cli("agreement", root, "--batch", "week1", "--json")
    assert figures.returncode == 0, figures.stderr
    report = json.loads(figures.stdout)
    assert {"label", "failure_type", "pairs"} <= set(report)
    kappa = _cohen_kappa(labels["alice"], labels["bob"])
    assert abs(report["label"]["kappa"] - kappa) < 1e-9
    assert abs(report["label"]["alpha"] - _nominal_alpha(labels["alice"], labels["bob"])) < 1e-9
    assert report["label"]["agreement"] == 15 / 20 and report["items"] == 20
    (pair,) = report["pairs"]
    assert pair["annotators"] == ["alice", "bob"] and pair["n"] == 20 and pair["label"]["kappa"] == report["label"]["kappa"]
    assert report["failure_type"]["agreement"] == 15 / 20 and report["failure_type"]["kappa"] is not None
    assert 0 < report["explanation"]["rouge_l"] < 1
    assert report["per_annotator"]["alice"] == {"assigned": 20, "versions": 20, "median_seconds_per_pair": 10.0}
    assert report["per_annotator"]["bob"]["median_seconds_per_pair"] == 15.0
    assert report["disagreements"] == 5 and report["adjudicated"] == 0
    md = (dataset.root / "reports" / "agreement_week1.md").read_text()
    assert "# Agreement of batch week1" in md and f"{kappa:.3f}" in md

    listed = _cli("adjudicate", root, "--batch", "week1", "--list", "--json")
    assert listed.returncode == 0, listed.stderr
    open_items = json.loads(listed.stdout)
    assert sorted(d["qa_id"] for d in open_items) == sorted(planted)
    assert all([v["user"] for v in d["versions"]] == ["alice", "bob"] and not d["adjudicated"] for d in open_items)

    before = _export_labels(root, tmp_path / "unsettled", "--require", "adjudicated")
    assert not set(planted) & set(before) and set(queue) - set(planted) <= set(before)
    manifest = json.loads((tmp_path / "unsettled" / "manifest.json").read_text())
    assert sum(manifest["left_out"]["unadjudicated"].values()) == 5

    refused = _cli("adjudicate", root, planted[0], "--pick", "alice", "--author", "alice", "--batch", "week1")
    assert refused.returncode == 2 and "may not adjudicate" in refused.stderr
    settled: dict[str, tuple[str, str]] = {}
    for qa_id in planted[:3]:  # rita sides with alice on three
        res = _cli("adjudicate", root, qa_id, "--pick", "alice", "--author", "rita", "--batch", "week1")
        assert res.returncode == 0, res.stderr
        alice_version = next(v for d in open_items if d["qa_id"] == qa_id for v in d["versions"] if v["user"] == "alice")
        settled[qa_id] = (alice_version["label"], alice_version["failure_type"])
        assert json.loads(res.stdout)["label"] == alice_version["label"]
    for qa_id in planted[3:]:  # and writes a merged version of two
        res = _cli("adjudicate", root, qa_id, "--label", "no", "--failure-type", "translation_x",
                   "--explanation", "No, the gripper drifted sideways.", "--author", "rita")
        assert res.returncode == 0, res.stderr
        settled[qa_id] = ("no", "translation_x")

    after = _export_labels(root, tmp_path / "settled", "--require", "adjudicated")
    assert set(queue) <= set(after)
    for qa_id, (label, ftype) in settled.items():
        assert (after[qa_id]["label"], after[qa_id]["failure_type"]) == (label, ftype)
    relisted = json.loads(_cli("adjudicate", root, "--batch", "week1", "--json").stdout)
    assert all(d["adjudicated"] for d in relisted) and len(relisted) == 5
    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as st:
        authors = {e.author for q in planted for e in corrections.history(st, q) if e.action == "adjudicate"}
        assert authors == {"rita"}
    final = json.loads(_cli("agreement", root, "--batch", "week1", "--json").stdout)
    assert (final["disagreements"], final["adjudicated"]) == (5, 5)
    assert final["label"]["kappa"] == report["label"]["kappa"]  # settling changes no annotator's version
