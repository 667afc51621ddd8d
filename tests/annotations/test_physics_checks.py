"""Physics rules of ``failatlas check`` on a real generated dataset (re-measured from its Parquet files)."""

from __future__ import annotations

import importlib.util
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest

from annotations import checks, corrections
from annotations.physics_checks import RULES as PHYSICS_RULES
from failgen_core.generation import GenerationOptions, run_generation
from store import Store


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("phys") / "ds"
    options = GenerationOptions(root=root, tasks=("pick_and_lift",), seeds=1,
                                types=("grasp", "slip", "translation_z", "wrong_object"),
                                cameras=("front",), image_size=32)
    summary = run_generation(options)
    assert summary.kept >= 3 and summary.errored == 0
    return root


@pytest.fixture
def store(generated: Path, tmp_path: Path) -> Iterator[Store]:
    root = tmp_path / "ds"
    shutil.copytree(generated, root)
    with Store.open(root / "store.duckdb", root=root) as st:
        assert st.ingest().ok
        yield st


def test_generated_labels_agree_with_the_physics(store: Store) -> None:
    report = checks.run_checks(store, rules=list(PHYSICS_RULES), images="skip")
    assert report.findings == ()
    assert report.not_computable == {}
    assert set(PHYSICS_RULES) <= set(report.counts())


def test_a_label_the_physics_contradicts_is_flagged(store: Store) -> None:
    with store.cursor() as cur:
        qa_id, subtask = cur.execute(
            "SELECT q.qa_id, q.subtask FROM qa q JOIN episode e USING (episode_id) "
            "WHERE e.failure_type = 'grasp' AND q.subtask = e.failed_subtask").fetchall()[0]
    state = corrections.get_label(store, qa_id)
    corrections.edit(store, qa_id, author="test", base_revision=state.revision, label="yes",
                     explanation="Yes, the robot managed to grasp the red bar.")
    report = checks.run_checks(store, rules=["physics_label_contradiction"], images="skip")
    flagged = [f for f in report.findings if f.rule == "physics_label_contradiction"]
    assert [f.qa_id for f in flagged] == [qa_id]
    assert f"sub-task {subtask}" in flagged[0].message and "did not hold the red bar" in flagged[0].message


def test_an_older_recording_says_which_rules_cannot_be_computed(store: Store) -> None:
    # Strip what generator 0.1 did not record: the held body and the contacts.
    for steps in (Path(store.root) / "shards").glob("*/steps.parquet"):
        table = pq.read_table(steps)
        keep = [n for n in table.column_names if n not in ("held", "finger_contacts", "arm_contacts", "held_contacts")]
        pq.write_table(table.select(keep), steps)
    report = checks.run_checks(store, rules=list(PHYSICS_RULES), images="skip")
    assert "held body not recorded" in report.not_computable["physics_label_contradiction"]
    assert "held body not recorded" in report.not_computable["physics_slip_nothing_held"]
    assert "contacts not recorded" in report.not_computable["physics_unexplained_motion"]
    assert [f for f in report.findings if f.rule == "physics_label_contradiction"] == []


def test_an_unmeasured_clause_in_a_stored_answer_is_flagged(store: Store) -> None:
    """The claim rules read the effective explanation: a corrected answer is re-checked, older data too."""
    with store.cursor() as cur:
        qa_id, = cur.execute(
            "SELECT q.qa_id FROM qa q JOIN episode e USING (episode_id) "
            "WHERE e.failure_type = 'grasp' AND q.subtask = e.failed_subtask").fetchall()[0]
    rules = ["physics_angle_claim", "physics_cause_not_named", "physics_unmeasured_clause", "physics_offset_claim"]
    assert checks.run_checks(store, rules=rules, images="skip").findings == ()
    state = corrections.get_label(store, qa_id)
    corrections.edit(store, qa_id, author="test", base_revision=state.revision,
                     explanation="No, the gripper was approaching the red bar tilted, so it failed to grasp it.")
    report = checks.run_checks(store, rules=rules, images="skip")
    assert [(f.rule, f.qa_id) for f in report.findings] == [("physics_unmeasured_clause", qa_id)]
    assert "approaching" in report.findings[0].message


def _audit_module() -> Any:
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "audit.py"
    spec = importlib.util.spec_from_file_location("failatlas_audit", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_audit_counts_every_claim_kind_and_finds_none_contradicted(generated: Path) -> None:
    audit = _audit_module()
    counts = audit.audit(generated)
    assert set(counts) == set(audit.KINDS)
    shards = [f for f in (generated / "shards").iterdir() if (f / "qa.parquet").is_file()]
    episodes = {e["episode_id"]: e for f in shards for e in pq.read_table(f / "episodes.parquet").to_pylist()}
    all_qa = [r for f in shards for r in pq.read_table(f / "qa.parquet").to_pylist()]
    assert len(episodes) >= 3 and counts["yes_label"]["checked"] == sum(r["label"] == "yes" for r in all_qa) > 0
    failure_answers = [r for r in all_qa if episodes[r["episode_id"]]["failure_type"] != "none"
                       and r["subtask"] == episodes[r["episode_id"]]["failed_subtask"]]
    assert counts["skeletons"]["checked"] == len(failure_answers) > 0
    assert {kind: c["contradicted"] for kind, c in counts.items() if kind != "skeletons" and c["contradicted"]} == {}
    assert counts["translation_head"]["checked"] >= 1  # translation_z was generated
    rendered = audit.table(counts)
    assert all(f"| {kind} |" in rendered for kind in audit.KINDS)


def test_the_audit_skeleton_masks_numbers_only() -> None:
    audit = _audit_module()
    assert audit.skeleton("No, it ended 4.5 cm and 12 mm off.") == "No, it ended # cm and # mm off."
