"""Physics rules of ``failatlas check`` on a real generated dataset (re-measured from its Parquet files)."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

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
