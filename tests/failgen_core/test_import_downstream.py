"""Imported (trajectory-less) datasets through the CLI, the store, checks, splits, corrections and exports."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from annotations import corrections as C
from annotations.checks import run_checks
from annotations.exports import ExportOptions, export
from annotations.splits import create_split
from explorer.cli import main
from failgen_core.importers import import_llava, is_imported
from store import QAFilter, Store
from tests.failgen_core.import_factory import LlavaSource, good_source, turns


@pytest.fixture
def imported(tmp_path: Path) -> tuple[LlavaSource, Path]:
    """The good LLaVA source plus two bad items, imported and ingested."""
    src = good_source(tmp_path / "src")
    src.add("bad", "missing.png", turns("q?", "No."))
    src.add("two", src.image("ep5_0.png"), turns("q?", "No, it dropped the cube.", ("human", "why?"), ("gpt", "Slip.")))
    src.write()
    root = tmp_path / "root"
    import_llava(src.json_path, images=src.images, out=root)
    with Store.open(root / "store.duckdb", root=root) as st:
        assert st.ingest().ok
    return src, root


def test_cli_import_ingest_stats_count_every_good_item(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = good_source(tmp_path / "src")
    src.add("bad", "missing.png", turns("q?", "No."))
    src.add("nogpt", src.items[0]["image"], turns("q?", None))
    src.write()
    root = tmp_path / "root"
    assert main(["import", "llava", str(src.json_path), "--images", str(src.images), "--out", str(root)]) == 0
    out, err = capsys.readouterr()
    assert "imported 5 of 7 items" in out.splitlines()[-2]
    assert "item 5 (id 'bad'): error: image 'missing.png' not found" in err and "item 6 (id 'nogpt')" in err
    assert main(["ingest", str(root)]) == 0
    capsys.readouterr()
    assert main(["stats", str(root), "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert (stats["qa"], stats["episodes"]) == (5, 5)
    assert stats["by_failure_type"] == {"grasp": 1, "none": 2, "slip": 1, "unknown": 1}
    assert main(["import", "llava", str(src.json_path), "--images", str(src.images), "--out", str(root)]) == 2
    assert "not empty" in capsys.readouterr().err
    strict = tmp_path / "strict"
    assert main(["import", "llava", str(src.json_path), "--images", str(src.images), "--out", str(strict),
                 "--strict", "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["imported"] == 5 and len(report["errors"]) == 2


def test_store_detail_without_trajectory(imported: tuple[LlavaSource, Path]) -> None:
    _, root = imported
    with Store.open(root / "store.duckdb", root=root) as st:
        page = st.page(QAFilter(), limit=50)
        assert len(page.rows) == 6
        row = st.qa("two")
        assert row is not None and row["question"] == "q?" and row["failure_type"] == "slip"
        detail = st.episode_detail(row["episode_id"])
        assert detail is not None and not detail.has_trajectory
        assert detail.steps.num_rows == 0 and detail.objects.num_rows == 0 and detail.keyframes == []
        assert detail.problems == [] and detail.qa[0]["grid_file"].is_file()
        assert json.loads(detail.episode["failure_spec"])["source"] == "import" and is_imported(detail.episode)
        assert not is_imported({"failure_spec": json.dumps({"type": "slip", "keyframe": 1})})
        assert not is_imported({"failure_spec": "null"})
        info = json.loads(st.sql("SELECT dataset_json FROM dataset").rows[0][0])
        assert info["source"] == "import" and info["has_trajectory"] is False
        assert st.facets(QAFilter())  # facets run over imported rows


def test_checks_accept_imported_labels_and_unknown(imported: tuple[LlavaSource, Path]) -> None:
    _, root = imported
    with Store.open(root / "store.duckdb", root=root) as st:
        report = run_checks(st, images="full")
        assert report.checked == 6 and report.findings == ()  # JPEG, PNG, wide grid; "unknown" is no contradiction
        state = C.get_label(st, "7")
        assert state.failure_type == "unknown"
        C.edit(st, "7", author="curator", base_revision=state.revision, explanation="No, the cube slipped.")
        assert run_checks(st, images="skip").findings == ()  # an unknown episode names no contradicting type
        later = C.get_label(st, "7")
        C.edit(st, "7", author="curator", base_revision=later.revision, failure_type="unknown", label="yes",
               explanation="Yes, it worked.")
        rules = {f.rule for f in run_checks(st, images="skip").findings}
        assert rules == set()


def test_llava_round_trip_and_a_correction_reach_the_export(imported: tuple[LlavaSource, Path], tmp_path: Path) -> None:
    src, root = imported
    with Store.open(root / "store.duckdb", root=root) as st:
        info = create_split(st, "all", val_percent=0)
        assert info.totals()["train"]["qa_pairs"] == 6
        state = C.get_label(st, "a2")
        C.edit(st, "a2", author="curator", base_revision=state.revision, label="yes", failure_type="none",
               explanation="Yes, the cube stayed in the gripper.")
        C.reject(st, "c1", author="curator", base_revision=0)
        result = export(st, ExportOptions(format="llava", split="all"), tmp_path / "out")
    rows = {r["id"]: r for r in json.loads((tmp_path / "out" / "train.json").read_text())}
    assert result.rows == 5 and "c1" not in rows
    originals = {str(i["id"]): i for i in src.items}
    for qa_id in ("a1", "b1", "7"):  # unchanged single-turn items: the same conversations
        assert rows[qa_id]["conversations"] == originals[qa_id]["conversations"]
        assert (tmp_path / "out" / rows[qa_id]["image"]).read_bytes() == (src.images / originals[qa_id]["image"]).read_bytes()
    assert rows["a2"]["conversations"][1] == {"from": "gpt", "value": "Yes, the cube stayed in the gripper."}
    assert rows["a2"]["conversations"][0] == originals["a2"]["conversations"][0]
    assert rows["two"]["conversations"] == originals["two"]["conversations"][:2]  # the QA pair of a multi-turn item


def test_task_group_feeds_held_out_splits(tmp_path: Path) -> None:
    src = LlavaSource(tmp_path / "src")
    for task in ("pick", "stack"):
        for ep in range(3):
            for k in range(2):
                src.add(f"{task}-{ep}-{k}", src.image(f"{task}/ep{ep}_{k}.png"), turns(f"{task} {k}?", "Yes."))
    src.write()
    root = tmp_path / "root"
    report = import_llava(src.json_path, images=src.images, out=root,
                          episode_pattern=r"(?P<task>\w+)/(?P<episode>ep\d+)_(?P<subtask>\d+)\.png")
    assert (report.imported, report.episodes, report.issues) == (12, 6, ())
    with Store.open(root / "store.duckdb", root=root) as st:
        st.ingest()
        info = create_split(st, "held", heldout_tasks=["stack"], val_percent=50)
        totals = info.totals()
        assert totals["test"] == {"episodes": 3, "qa_pairs": 6}
        assert totals["train"]["qa_pairs"] + totals["val"]["qa_pairs"] == 6
        assert totals["train"]["qa_pairs"] % 2 == 0  # an episode's sub-tasks stay together


def test_a_correction_to_unknown_has_the_unknown_mode(imported: tuple[LlavaSource, Path], tmp_path: Path) -> None:
    import pyarrow.parquet as pq

    _, root = imported
    with Store.open(root / "store.duckdb", root=root) as st:
        create_split(st, "all", val_percent=0)
        C.edit(st, "a2", author="curator", base_revision=0, failure_type="unknown")
        export(st, ExportOptions(format="parquet", split="all"), tmp_path / "pq")
    rows = {r["qa_id"]: r for r in pq.read_table(tmp_path / "pq" / "train.parquet").to_pylist()}
    assert (rows["a2"]["failure_type"], rows["a2"]["failure_mode"], rows["a2"]["status"]) == ("unknown", "unknown", "corrected")
    assert (rows["b1"]["failure_type"], rows["b1"]["failure_mode"]) == ("grasp", "no_grasp")
