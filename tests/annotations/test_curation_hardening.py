"""Defects found by trying curation as a new user with bad inputs (issue 8); each failed on main."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from annotations import corrections as C
from annotations import jsonl
from annotations.exports import ExportError, ExportOptions, export
from annotations.splits import create_split
from explorer.cli import main
from store import Store
from tests.annotations.curation_factory import Dataset


@pytest.fixture
def split(store: Store) -> Store:
    create_split(store, "main", val_percent=30)
    return store


def test_exports_leave_out_corrupt_grids(split: Store, dataset: Dataset, tmp_path: Path) -> None:
    garbage, truncated = dataset.qa[0], dataset.qa[1]
    (dataset.root / garbage.grid_path).write_bytes(b"not a png at all" * 8)
    good = (dataset.root / truncated.grid_path).read_bytes()
    (dataset.root / truncated.grid_path).write_bytes(good[: len(good) // 2])
    bad = {garbage.qa_id, truncated.qa_id}
    for fmt, images in (("llava", "link"), ("vqa", "copy"), ("parquet", "link"), ("hf", "link")):
        out = tmp_path / fmt
        result = export(split, ExportOptions(format=fmt, split="main", images=images), out)
        left = result.manifest["left_out"]
        assert left["missing_image"] == 2 and left["image_problems"] == {"missing": 0, "unreadable": 2, "checksum": 0,
                                                                    "escaping": 0}
        assert result.rows == len(dataset.qa) - 2
        assert not (out / garbage.grid_path).exists() and not (out / truncated.grid_path).exists()
        text = "".join(p.read_text(errors="replace") for p in out.rglob("*.json*") if p.name != "manifest.json")
        if fmt == "hf":
            ids = [r["qa_id"] for f in (out / "data").glob("*.parquet") for r in pq.read_table(f).to_pylist()]
            assert not bad & set(ids) and len(ids) == result.rows
        elif fmt == "parquet":
            ids = [r["qa_id"] for f in out.glob("*.parquet") for r in pq.read_table(f).to_pylist()]
            assert not bad & set(ids)
        else:
            assert garbage.qa_id not in text and truncated.qa_id not in text


def test_images_none_drops_escaping_paths(split: Store, dataset: Dataset, tmp_path: Path) -> None:
    victim = dataset.qa[2]
    with split.transaction() as cur:
        cur.execute("UPDATE qa SET grid_path = '../../../etc/passwd' WHERE qa_id = ?", [victim.qa_id])
    out = tmp_path / "none"
    result = export(split, ExportOptions(format="vqa", split="main", images="none"), out)
    assert result.manifest["left_out"]["image_problems"]["escaping"] == 1
    text = "".join(p.read_text() for p in out.glob("*.jsonl"))
    assert "passwd" not in text and victim.qa_id not in text
    # A missing grid is not checked without images: the paths stay relative to the dataset root.
    (dataset.root / dataset.qa[3].grid_path).unlink()
    again = export(split, ExportOptions(format="vqa", split="main", images="none"), tmp_path / "none2")
    assert again.rows == len(dataset.qa) - 1


def test_export_out_inside_the_dataset_or_store_is_refused(split: Store, dataset: Dataset, tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    for inside in (dataset.root / "images" / "exported", dataset.root, dataset.root / "grids" / ".." / "x"):
        with pytest.raises(ExportError, match="inside the dataset root"):
            export(split, ExportOptions(format="llava", split="main"), inside)
    assert not (dataset.root / "images").exists() and not (dataset.root / "x").exists()
    links = dataset.root.parent / "link-to-root"
    links.symlink_to(dataset.root)
    with pytest.raises(ExportError, match="inside the dataset root"):
        export(split, ExportOptions(format="llava", split="main"), links / "out")
    root = str(dataset.root)
    split.close()
    assert main(["export", root, "--format", "llava", "--split", "main", "--out", f"{root}/images/exported"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "inside the dataset root" in err[-1]
    # A store kept elsewhere: its folder is refused too.
    other = tmp_path / "stores"
    other.mkdir()
    with Store.open(other / "s.duckdb", root=dataset.root) as st:
        st.ingest()
        create_split(st, "main")
        with pytest.raises(ExportError, match="inside the store's folder"):
            export(st, ExportOptions(format="llava", split="main"), other / "out")


def test_strict_import_sees_a_save_that_lands_after_its_read(store: Store, dataset: Dataset,
                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    qa_id = dataset.qa[0].qa_id
    real = jsonl.get_labels

    def read_then_someone_saves(st: Store, ids: list[str]) -> dict[str, C.LabelState]:
        states = real(st, ids)
        C.edit(st, qa_id, author="bob", base_revision=0, explanation="No, bob's text.")  # lands in between
        return states

    monkeypatch.setattr(jsonl, "get_labels", read_then_someone_saves)
    line = json.dumps({"qa_id": qa_id, "explanation": "No, my text.", "base_revision": 0})
    report = jsonl.import_corrections(store, [line], author="ana", strict=True)
    assert report.applied == 0 and len(report.errors) == 1 and "conflict" in report.errors[0].message
    assert "bob" in report.errors[0].message
    assert C.get_label(store, qa_id).explanation == "No, bob's text."


def test_json_error_message_reads_once() -> None:
    error = jsonl.parse_line('{"qa_id": "abc', 3)
    assert isinstance(error, jsonl.LineError)
    assert "at at" not in error.message and error.message.startswith("invalid JSON at column")


def test_a_bug_is_reported_as_one(store: Store, dataset: Dataset, monkeypatch: pytest.MonkeyPatch,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    root = str(store.root)
    store.close()
    assert main(["review", "show", root, "no-such-pair"]) == 2
    assert capsys.readouterr().err.strip() == "failatlas: error: unknown QA pair 'no-such-pair'"

    def broken(*args: object, **kwargs: object) -> None:
        raise KeyError("oops")

    monkeypatch.setattr(C, "get_label", broken)
    assert main(["review", "show", root, dataset.qa[0].qa_id]) == 70
    err = capsys.readouterr().err
    assert "this is a bug" in err and "KeyError: 'oops'" in err and "failatlas: error" not in err
