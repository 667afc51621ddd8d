"""The generation pipeline end to end: dataset folder, labels, resume, kill -9, bad input."""

from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from failgen_core.dataset.records import EpisodeRecord, QARecord, arrow_schema
from failgen_core.grid import composed_grid_file

SMALL = ["--image-size", "32", "--cameras", "front,wrist"]


def failatlas(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "explorer", *args], capture_output=True, text=True, timeout=timeout)


def read_all(root: Path, name: str) -> list[dict]:
    rows: list[dict] = []
    for shard in sorted((root / "shards").iterdir()):
        rows += pq.read_table(shard / name).to_pylist()
    return rows


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("gen") / "ds"
    proc = failatlas("generate", "--out", str(root), "--tasks", "pick_and_lift", "--types", "grasp,slip,wrong_object",
                     "--seeds", "2", "--workers", "2", *SMALL)
    assert proc.returncode == 0, proc.stderr
    assert "kept episodes" in proc.stdout
    return root


def test_dataset_folder_layout_and_columns(dataset: Path) -> None:
    meta = json.loads((dataset / "dataset.json").read_text())
    assert meta["cameras"] == ["front", "wrist"] and meta["image_size"] == [32, 32]
    assert (dataset / "tasks" / "pick_and_lift.yaml").exists()
    assert (dataset / "failures" / "pick_and_lift.yaml").exists()
    shards = sorted((dataset / "shards").iterdir())
    assert len(shards) == 2
    for shard in shards:
        assert (shard / "shard.json").exists()
        assert pq.read_schema(shard / "episodes.parquet").names == arrow_schema(EpisodeRecord).names
        assert pq.read_schema(shard / "qa.parquet").names == arrow_schema(QARecord).names


def test_failure_episodes_fail_and_link_to_their_nominal(dataset: Path) -> None:
    episodes = read_all(dataset, "episodes.parquet")
    nominal = {e["seed"]: e for e in episodes if e["failure_type"] == "none"}
    assert set(nominal) == {0, 1}
    assert all(e["success"] for e in nominal.values())
    failures = [e for e in episodes if e["failure_type"] != "none"]
    assert {e["failure_type"] for e in failures} == {"grasp", "slip", "wrong_object"}
    for e in failures:
        assert e["success"] is False
        assert e["source_episode_id"] == nominal[e["seed"]]["episode_id"]
        assert json.loads(e["failure_spec"])["type"] == e["failure_type"]
    assert len({e["episode_id"] for e in episodes}) == len(episodes)


def test_qa_labels_follow_the_convention_and_grids_exist(dataset: Path) -> None:
    episodes = {e["episode_id"]: e for e in read_all(dataset, "episodes.parquet")}
    qa = read_all(dataset, "qa.parquet")
    assert len(qa) == 3 * len(episodes)
    for row in qa:
        ep = episodes[row["episode_id"]]
        failed = ep["failed_subtask"]
        expected = "no" if failed is not None and row["subtask"] >= failed else "yes"
        assert row["label"] == expected
        assert row["explanation"].lower().startswith(expected + ",")
        assert "front, wrist" in row["question"]
        assert not (dataset / row["grid_path"]).exists() and not Path(row["grid_path"]).is_absolute()
        grid = composed_grid_file(dataset, row["grid_path"])  # composed from the episode's frames
        assert grid is not None
        assert row["grid_sha256"] == hashlib.sha256(grid.read_bytes()).hexdigest()  # recorded as generated


def test_rerun_does_no_new_work_and_keeps_ids(dataset: Path) -> None:
    before = {p: p.stat().st_mtime_ns for p in (dataset / "shards").rglob("*.parquet")}
    ids_before = sorted(e["episode_id"] for e in read_all(dataset, "episodes.parquet"))
    proc = failatlas("generate", "--out", str(dataset), "--tasks", "pick_and_lift", "--types", "grasp,slip,wrong_object",
                     "--seeds", "2", "--workers", "2", *SMALL)
    assert proc.returncode == 0, proc.stderr
    assert "0 shards, 2 already done" in proc.stdout
    after = {p: p.stat().st_mtime_ns for p in (dataset / "shards").rglob("*.parquet")}
    assert before == after
    assert sorted(e["episode_id"] for e in read_all(dataset, "episodes.parquet")) == ids_before


# A generate run that SIGKILLs itself at the worst moment: its first shard is fully written
# under its temporary name, and the rename that would publish it never happens.
_KILLED_AT_RENAME = """
import os, signal, sys
import failgen_core.dataset.shards as g
g.os.rename = lambda src, dst: os.kill(os.getpid(), signal.SIGKILL)
from explorer.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_kill_9_leaves_real_temporaries_and_a_rerun_matches_an_uninterrupted_run(tmp_path: Path) -> None:
    flags = ["--tasks", "push_button", "--types", "grasp,translation_z", "--seeds", "2", "--workers", "1", *SMALL]
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    proc = subprocess.run([sys.executable, "-c", _KILLED_AT_RENAME, "generate", "--out", str(killed), *flags],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    leftovers = [p for p in (killed / "shards").iterdir() if p.name.startswith(".tmp-")]
    assert len(leftovers) == 1 and (leftovers[0] / "qa.parquet").is_file()  # a real, complete temporary
    assert not [p for p in (killed / "shards").iterdir() if not p.name.startswith(".")]
    proc = failatlas("generate", "--out", str(killed), *flags, timeout=400)
    assert proc.returncode == 0, proc.stderr
    names = sorted(p.name for p in (killed / "shards").iterdir())
    assert not [n for n in names if n.startswith(".")], names  # the leftover was cleaned up
    proc = failatlas("generate", "--out", str(clean), *flags, timeout=400)
    assert proc.returncode == 0, proc.stderr
    assert names == sorted(p.name for p in (clean / "shards").iterdir())
    for table, key in (("episodes.parquet", "episode_id"), ("qa.parquet", "qa_id")):
        got = sorted(r[key] for r in read_all(killed, table))
        assert got == sorted(r[key] for r in read_all(clean, table)) and len(set(got)) == len(got)


def test_generate_ingest_split_export_on_real_data(dataset: Path, tmp_path: Path) -> None:
    """The whole chain on the tiny generated dataset: every generated QA pair reaches an export."""
    (tmp_path / "store").mkdir()
    store = tmp_path / "store" / "store.duckdb"  # the export must be outside the store's folder
    for args in (("ingest", str(dataset), "--store", str(store)),
                 ("check", str(dataset), "--store", str(store)),
                 ("split", str(dataset), "--store", str(store), "--name", "s", "--val-percent", "50"),
                 ("export", str(dataset), "--store", str(store), "--format", "llava", "--split", "s",
                  "--out", str(tmp_path / "llava"))):
        proc = failatlas(*args)
        assert proc.returncode == 0, (args, proc.stderr)
    qa = read_all(dataset, "qa.parquet")
    exported = [r for part in ("train", "val", "test") for r in json.loads((tmp_path / "llava" / f"{part}.json").read_text())]
    assert sorted(r["id"] for r in exported) == sorted(r["qa_id"] for r in qa)
    by_id = {r["qa_id"]: r for r in qa}
    for row in exported:
        assert row["conversations"][1]["value"] == by_id[row["id"]]["explanation"]
        grid = composed_grid_file(dataset, by_id[row["id"]]["grid_path"])
        assert grid is not None and (tmp_path / "llava" / row["image"]).read_bytes() == grid.read_bytes()
    manifest = json.loads((tmp_path / "llava" / "manifest.json").read_text())
    assert manifest["left_out"]["missing_image"] == 0 and manifest["counts"]["total"] == len(qa)


def test_broken_failure_config_names_file_and_key(tmp_path: Path) -> None:
    configs = tmp_path / "failures"
    configs.mkdir()
    bad = configs / "pick_and_lift.yaml"
    bad.write_text("task: pick_and_lift\nfailures:\n  - type: slip\n    keyframes: [2]\n    fail_after: [9, 3]\n")
    proc = failatlas("generate", "--out", str(tmp_path / "ds"), "--tasks", "pick_and_lift", "--seeds", "1",
                     "--failures", str(configs), *SMALL)
    assert proc.returncode == 2
    assert str(bad) in proc.stderr and "failures[0].fail_after" in proc.stderr
    bad.write_text("task: pick_and_lift\nfailures:\n  - type: grasp\n    keyframes: [0]\n")
    proc = failatlas("generate", "--out", str(tmp_path / "ds"), "--tasks", "pick_and_lift", "--seeds", "1",
                     "--failures", str(configs), *SMALL)
    assert proc.returncode == 2 and "failures[0].keyframes[0]" in proc.stderr


def test_broken_task_file_names_file_and_key(tmp_path: Path) -> None:
    task = tmp_path / "bad_task.yaml"
    task.write_text("name: bad_task\nfamily: x\ndescription: x\nrandomisation: x\nsuccess_condition: x\n"
                    "keyframes:\n  - {anchor: ghost, subtask: [go]}\nsuccess: {lifted: {object: ghost}}\n")
    proc = failatlas("generate", "--out", str(tmp_path / "ds"), "--tasks", str(task), "--seeds", "1", *SMALL)
    assert proc.returncode == 2
    assert str(task) in proc.stderr and "keyframes[0].anchor" in proc.stderr


def test_an_item_that_raises_is_recorded_and_the_rest_completes(tmp_path: Path) -> None:
    task = tmp_path / "lift_near_drawer.yaml"
    library = Path(__file__).resolve().parents[2] / "failgen_core" / "tasks" / "library" / "pick_and_lift.yaml"
    text = library.read_text().replace("name: pick_and_lift", "name: lift_near_drawer")
    text = text.replace("keyframes:\n", "fixtures:\n  - {name: drawer, kind: drawer, color: brown, description: drawer,"
                        " place: {x: 0.75, y: 0.3, yaw: 0.0}}\nkeyframes:\n", 1)
    task.write_text(text)
    configs = tmp_path / "failures"
    configs.mkdir()
    # Re-anchoring the grasp onto the drawer asks for a point the drawer does not have: the item raises.
    (configs / "lift_near_drawer.yaml").write_text(
        "task: lift_near_drawer\nfailures:\n  - {type: grasp, keyframes: [1]}\n"
        "  - {type: wrong_object, original: red_bar, alternatives: [drawer]}\n")
    proc = failatlas("generate", "--out", str(tmp_path / "ds"), "--tasks", str(task), "--seeds", "1",
                     "--failures", str(configs), *SMALL)
    assert proc.returncode == 0, proc.stderr
    (shard,) = (tmp_path / "ds" / "shards").iterdir()
    errors = [json.loads(line) for line in (shard / "errors.jsonl").read_text().splitlines()]
    assert len(errors) == 1
    assert errors[0]["spec"]["type"] == "wrong_object" and errors[0]["extra"]["shard_id"] == shard.name and "drawer" in errors[0]["exception"]
    kept = {e["failure_type"] for e in pq.read_table(shard / "episodes.parquet").to_pylist()}
    assert kept == {"none", "grasp"}
    manifest = json.loads((shard / "shard.json").read_text())
    assert manifest["errored"] == 1 and manifest["kept"] == 2


def test_array_jobs_split_the_plan_disjointly(tmp_path: Path) -> None:
    from failgen_core.generation import GenerationOptions, plan_shards, select

    options = GenerationOptions(root=tmp_path, tasks=("pick_and_lift", "push_button"), seeds=3)
    plan = plan_shards(options)
    assert len(plan) == 6 and len({j.shard_id for j in plan}) == 6
    parts = [select(plan, i, 4) for i in range(4)]
    ids_ = [j.shard_id for part in parts for j in part]
    assert sorted(ids_) == sorted(j.shard_id for j in plan)
    assert plan_shards(options) == plan  # deterministic
    other = GenerationOptions(root=tmp_path, tasks=("pick_and_lift", "push_button"), seeds=3, image_size=128)
    assert {j.shard_id for j in plan_shards(other)}.isdisjoint({j.shard_id for j in plan})


def test_shard_index_cli_and_custom_templates(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    terse = Path(__file__).resolve().parents[2] / "failgen_core" / "qa" / "terse_only.yaml"
    for index in ("0", "1"):
        proc = failatlas("generate", "--out", str(root), "--tasks", "push_button", "--types", "grasp,translation_z",
                         "--seeds", "2", "--shard-index", index, "--num-shards", "2", "--templates", str(terse), *SMALL)
        assert proc.returncode == 0, proc.stderr
    assert len([p for p in (root / "shards").iterdir()]) == 2
    from failgen_core.qa import load_templates

    terse_set = load_templates(terse)
    rows = read_all(root, "qa.parquet")
    allowed = {terse_set.template("success"), terse_set.template("after_failure"),
               terse_set.template("grasp"), terse_set.template("translation_z")}
    assert {r["explanation"] for r in rows} <= allowed
    assert terse_set.template("grasp") in {r["explanation"] for r in rows}
    assert json.loads((root / "dataset.json").read_text())["template_set"]["name"] == terse_set.name


def test_sweep_writes_break_rates_and_a_loadable_config(tmp_path: Path) -> None:
    from failgen_core.failures.config import load_failure_config
    from failgen_core.tasks.library import get_task

    config = tmp_path / "push_button.yaml"
    proc = failatlas("sweep", "--task", "push_button", "--seeds", "1", "--out", str(tmp_path / "ds"),
                     "--write-config", str(config))
    assert proc.returncode == 0, proc.stderr
    sweep = json.loads((tmp_path / "ds" / "sweeps" / "push_button.json").read_text())
    rates = {(v["type"], v["keyframe"]): v["break_rate"] for v in sweep["variants"]}
    assert rates[("wrong_object", 0)] == 1.0  # pressing the blue button instead always fails
    assert all(0.0 <= r <= 1.0 for r in rates.values())
    loaded = load_failure_config(config, get_task("push_button"))
    assert {e.type for e in loaded.failures} <= {t for (t, _), r in rates.items() if r >= 0.34}


def test_steps_floats_are_float32_byte_stream_split_without_dictionary(dataset: Path) -> None:
    shard = next(p for p in (dataset / "shards").iterdir())
    meta = pq.ParquetFile(shard / "steps.parquet").metadata
    schema = pq.read_schema(shard / "steps.parquet")
    assert str(schema.field("t").type) == "float" and schema.field("q").type.list_size == 9
    for i in range(meta.num_columns):
        column = meta.row_group(0).column(i)
        if column.path_in_schema.split(".")[0] in ("t", "q", "ee_pos", "ee_quat", "gripper_command"):
            assert "BYTE_STREAM_SPLIT" in column.encodings, column.path_in_schema
            assert "RLE_DICTIONARY" not in column.encodings and "PLAIN_DICTIONARY" not in column.encodings


def test_changed_inputs_do_not_mix_with_old_shards(dataset: Path) -> None:
    proc = failatlas("generate", "--out", str(dataset), "--tasks", "pick_and_lift", "--types", "grasp",
                     "--seeds", "2", *SMALL)
    assert proc.returncode == 2
    assert "same tasks and seeds made from other inputs" in proc.stderr and "pick_and_lift-s0000-" in proc.stderr


def test_out_that_is_a_file_is_refused(tmp_path: Path) -> None:
    target = tmp_path / "not_a_folder"
    target.write_text("x")
    proc = failatlas("generate", "--out", str(target), "--tasks", "push_button", "--seeds", "1", *SMALL)
    assert proc.returncode == 2 and "is not a folder" in proc.stderr
    assert target.read_text() == "x"
