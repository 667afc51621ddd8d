"""Exports: llava, vqa, parquet and hf folders; rejected left out, corrections carried, reproducible."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from annotations import corrections as C
from annotations.exports import ExportError, ExportOptions, export
from annotations.splits import create_split
from explorer.cli import main
from store import Store
from tests.annotations.curation_factory import Dataset


@pytest.fixture
def curated(store: Store, dataset: Dataset) -> dict[str, str]:
    """A split plus one corrected and one rejected pair."""
    create_split(store, "main", heldout_tasks=["open_drawer"], val_percent=30)
    no_pairs = [q for q in dataset.qa if q.label == "no" and q.task == "pick_cube"]
    corrected, rejected = no_pairs[0].qa_id, no_pairs[1].qa_id
    C.edit(store, corrected, author="a", base_revision=0, explanation="No, <b>corrected</b> text.")
    C.reject(store, rejected, author="a", base_revision=0)
    return {"corrected": corrected, "rejected": rejected}


def _tree(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _part_of(store: Store) -> dict[str, str]:
    with store.cursor() as cur:
        rows = cur.execute("SELECT q.qa_id, a.part FROM qa q JOIN split_assignment a USING (episode_id) "
                           "WHERE a.name = 'main'").fetchall()
    return dict(rows)


def test_llava_export(store: Store, dataset: Dataset, curated: dict[str, str], tmp_path: Path) -> None:
    out = tmp_path / "llava"
    result = export(store, ExportOptions(format="llava", split="main"), out)
    part_of = _part_of(store)
    items = {p: json.loads((out / f"{p}.json").read_text()) for p in ("train", "val", "test")}
    for part, rows in items.items():
        assert [r["id"] for r in rows] == sorted(q for q, p in part_of.items() if p == part and q != curated["rejected"])
    by_id = {r["id"]: r for rows in items.values() for r in rows}
    assert curated["rejected"] not in by_id and result.rows == len(dataset.qa) - 1
    row = by_id[curated["corrected"]]
    human, gpt = row["conversations"]
    assert human["from"] == "human" and human["value"].startswith("<image>\nDid the robot")
    assert human["value"].count("<image>") == 1
    assert gpt == {"from": "gpt", "value": "No, <b>corrected</b> text."}
    image = out / row["image"]
    source = dataset.root / row["image"]
    assert image.read_bytes() == source.read_bytes()
    assert image.stat().st_ino == source.stat().st_ino  # hard-linked
    m = json.loads((out / "manifest.json").read_text())
    assert m["store_revision"] == store.revision() and m["split"]["version"] == 1
    assert m["counts"]["total"] == result.rows
    assert m["counts"]["per_split"]["test"] == sum(1 for q in dataset.qa if q.task == "open_drawer")
    assert m["counts"]["per_task"]["test"] == {"open_drawer": m["counts"]["per_split"]["test"]}
    assert sum(m["left_out"]["rejected"].values()) == 1
    assert m["files"]["train"]["sha256"] == hashlib.sha256((out / "train.json").read_bytes()).hexdigest()


def test_vqa_export(store: Store, dataset: Dataset, curated: dict[str, str], tmp_path: Path) -> None:
    out = tmp_path / "vqa"
    export(store, ExportOptions(format="vqa", split="main:val", images="copy"), out)
    assert sorted(p.name for p in out.iterdir() if p.is_file()) == ["answers_val.jsonl", "manifest.json",
                                                                     "questions_val.jsonl"]
    questions = [json.loads(x) for x in (out / "questions_val.jsonl").read_text().splitlines()]
    answers = [json.loads(x) for x in (out / "answers_val.jsonl").read_text().splitlines()]
    # question_id is the qa_id (a string): model_vqa copies it, the jsonl predictor reads it back.
    assert [q["question_id"] for q in questions] == [q["qa_id"] for q in questions]
    assert [q["qa_id"] for q in questions] == sorted(q["qa_id"] for q in questions)
    assert [a["question_id"] for a in answers] == [q["qa_id"] for q in questions]
    truth = {q.qa_id: q for q in dataset.qa}
    for q, a in zip(questions, answers, strict=True):
        assert q["text"] == truth[q["qa_id"]].question.removeprefix("<image>\n")
        assert "<image>" not in q["text"] and (out / q["image"]).is_file()
        assert a["qa_id"] == q["qa_id"] and a["label"] in ("yes", "no")
        assert a["text"].lower().startswith(a["label"])


def test_parquet_export_with_image_bytes(store: Store, dataset: Dataset, curated: dict[str, str],
                                         tmp_path: Path) -> None:
    out = tmp_path / "pq"
    export(store, ExportOptions(format="parquet", split="main", images="none", with_image_bytes=True), out)
    table = pq.read_table(out / "train.parquet")
    for col in ("qa_id", "episode_id", "task", "subtask", "question", "answer", "label", "failure_type",
                "image", "split", "image_bytes"):
        assert col in table.column_names
    rows = table.to_pylist()
    assert {r["split"] for r in rows} == {"train"}
    for r in rows[:5]:
        assert r["image_bytes"] == (dataset.root / r["image"]).read_bytes()
    assert not (out / "grids").exists()  # images="none"
    everything = [r for p in ("train", "val", "test") for r in pq.read_table(out / f"{p}.parquet").to_pylist()]
    by_id = {r["qa_id"]: r for r in everything}
    assert curated["rejected"] not in by_id
    assert by_id[curated["corrected"]]["answer"] == "No, <b>corrected</b> text."
    assert by_id[curated["corrected"]]["status"] == "corrected"


def test_hf_export_loads_with_the_datasets_package(store: Store, dataset: Dataset, curated: dict[str, str],
                                                    tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("HF_HOME", str(tmp_path / "hf_home"))
    monkeypatch.setenv("HF_DATASETS_CACHE", str(tmp_path / "hf_cache"))
    import datasets

    out = tmp_path / "hf"
    result = export(store, ExportOptions(format="hf", split="main"), out)
    ds = datasets.load_dataset(str(out))
    assert set(ds) == {"train", "validation", "test"}
    counts = result.manifest["counts"]["per_split"]
    assert {name: len(ds[name]) for name in ds} == {"train": counts["train"], "validation": counts["val"],
                                                    "test": counts["test"]}
    assert isinstance(ds["train"].features["image"], datasets.Image)
    row = ds["test"][0]
    assert row["image"].size == (6, 4)  # decoded to a PIL image
    assert row["qa_id"] in {q.qa_id for q in dataset.qa} and row["label"] in ("yes", "no")
    ids = [r for split in ds.values() for r in split["qa_id"]]
    assert curated["rejected"] not in ids and len(ids) == len(dataset.qa) - 1


@pytest.mark.parametrize("fmt", ["llava", "vqa", "parquet", "hf"])
def test_same_revision_and_options_give_a_byte_identical_export(store: Store, curated: dict[str, str],
                                                                tmp_path: Path, fmt: str) -> None:
    options = ExportOptions(format=fmt, split="main", with_image_bytes=fmt == "parquet")
    export(store, options, tmp_path / "a")
    export(store, options, tmp_path / "b")
    first, second = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    assert first == second and len(first) > 3
    # A new correction changes the revision, and the export with it.
    C.edit(store, curated["corrected"], author="b", base_revision=C.get_label(store, curated["corrected"]).revision,
           explanation="No, changed again.")
    export(store, options, tmp_path / "c")
    assert _tree(tmp_path / "c")["manifest.json"] != first["manifest.json"]


_SUBPROCESS_EXPORT = """
import sys
from pathlib import Path
from annotations.exports import ExportOptions, export
from store import Store
root, out = Path(sys.argv[1]), Path(sys.argv[2])
with Store.open(root / "store.duckdb", root=root) as st:
    for fmt in sys.argv[3:]:  # one process per hash seed exports every format (each into out-FMT)
        export(st, ExportOptions(format=fmt, split="main", with_image_bytes=fmt == "parquet"), Path(f"{out}-{fmt}"))
"""


def test_an_export_in_another_process_with_another_hash_seed_is_byte_identical(
        store: Store, dataset: Dataset, curated: dict[str, str], tmp_path: Path) -> None:
    """Row order must not depend on Python's per-process hash(): export again under other PYTHONHASHSEEDs."""
    import os
    import subprocess
    import sys

    fmts = ("llava", "vqa", "parquet", "hf")
    for fmt in fmts:
        export(store, ExportOptions(format=fmt, split="main", with_image_bytes=fmt == "parquet"), tmp_path / f"a-{fmt}")
    store.close()
    for seed in ("1", "2024"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        proc = subprocess.run([sys.executable, "-c", _SUBPROCESS_EXPORT, str(dataset.root), str(tmp_path / f"b-{seed}"),
                               *fmts], env=env, capture_output=True, text=True, timeout=240)
        assert proc.returncode == 0, proc.stderr
        for fmt in fmts:
            assert _tree(tmp_path / f"b-{seed}-{fmt}") == _tree(tmp_path / f"a-{fmt}"), (fmt, seed)
    rows = json.loads((tmp_path / "a-llava" / "train.json").read_text())
    assert [r["id"] for r in rows] == sorted(r["id"] for r in rows)  # the order is qa_id order
    table = pq.read_table(tmp_path / "a-parquet" / "train.parquet")
    assert table.column("qa_id").to_pylist() == sorted(table.column("qa_id").to_pylist())


def test_missing_images_are_left_out_and_counted(store: Store, dataset: Dataset, curated: dict[str, str],
                                                 tmp_path: Path) -> None:
    gone = next(q for q in dataset.qa if q.qa_id not in curated.values())
    (dataset.root / gone.grid_path).unlink()
    result = export(store, ExportOptions(format="llava", split="main"), tmp_path / "x")
    assert result.manifest["left_out"]["missing_image"] == 1
    assert result.manifest["left_out"]["missing_image_examples"] == [gone.qa_id]
    ids = [r["id"] for p in ("train", "val", "test") for r in json.loads((tmp_path / "x" / f"{p}.json").read_text())]
    assert gone.qa_id not in ids and result.rows == len(ids)


def test_output_folder_rules(store: Store, curated: dict[str, str], tmp_path: Path) -> None:
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    with pytest.raises(ExportError, match="holds no FailAtlas export"):
        export(store, ExportOptions(format="llava", split="main"), other, force=True)
    assert (other / "keep.txt").read_text() == "mine"
    out = tmp_path / "out"
    export(store, ExportOptions(format="llava", split="main"), out)
    with pytest.raises(ExportError, match="force option"):
        export(store, ExportOptions(format="llava", split="main"), out)
    export(store, ExportOptions(format="parquet", split="main:train"), out, force=True)
    assert not (out / "train.json").exists() and (out / "train.parquet").exists()
    with pytest.raises(ExportError, match="no split named"):
        export(store, ExportOptions(format="llava", split="nope"), tmp_path / "n")
    with pytest.raises(ExportError, match="unknown export format"):
        export(store, ExportOptions(format="coco", split="main"), tmp_path / "n")
    assert not (tmp_path / "n").exists() and not list(tmp_path.glob(".*tmp*"))


def test_cli_export(store: Store, dataset: Dataset, curated: dict[str, str], tmp_path: Path, capsys) -> None:
    store.close()
    root = str(dataset.root)
    out = tmp_path / "cli"
    assert main(["export", root, "--format", "llava", "--split", "main:test", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "exported" in err and (out / "test.json").is_file() and not (out / "train.json").exists()
    assert main(["export", root, "--format", "llava", "--split", "main:dev", "--out", str(tmp_path / "z")]) == 2
    assert "failatlas: error: unknown split part 'dev'" in capsys.readouterr().err


def test_path_resolver_agrees_with_the_store_and_refuses_escapes(store: Store, dataset: Dataset,
                                                                  tmp_path: Path) -> None:
    from annotations._files import PathResolver

    resolve = PathResolver(store.root)
    for q in dataset.qa[:10]:
        assert resolve(q.grid_path) == store.resolve_path(q.grid_path)
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "x.png").write_bytes(b"x")
    (dataset.root / "grids" / "linked").symlink_to(outside)
    (dataset.root / "grids" / "file.png").symlink_to(outside / "x.png")
    inside = dataset.root / "grids" / "inside"
    inside.symlink_to(dataset.root / "grids" / "pick_cube")
    for bad in ("grids/linked/x.png", "grids/file.png", "../outside/x.png", "/etc/passwd", ""):
        with pytest.raises(ValueError):
            resolve(bad)
    some = next(q.grid_path for q in dataset.qa if q.task == "pick_cube")
    via_link = "grids/inside/" + some.split("/", 2)[2]
    assert resolve(via_link) == store.resolve_path(via_link)


def test_hf_export_leaves_out_empty_splits(store: Store, dataset: Dataset, tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")
    monkeypatch.setenv("HF_HOME", str(tmp_path / "hf_home"))
    import datasets

    create_split(store, "noheld", val_percent=30)  # no held-out task: test is empty
    result = export(store, ExportOptions(format="hf", split="noheld"), tmp_path / "hf")
    assert result.manifest["counts"]["per_split"]["test"] == 0
    ds = datasets.load_dataset(str(tmp_path / "hf"))
    assert set(ds) == {"train", "validation"} and len(ds["train"]) + len(ds["validation"]) == len(dataset.qa)
    with pytest.raises(ExportError, match="selection is empty"):
        export(store, ExportOptions(format="hf", split="noheld:test"), tmp_path / "empty")
    assert not (tmp_path / "empty").exists()
