"""One integrity rule for images: the checksum recorded at write time, verified by check and every export."""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from annotations.checks import image_problem, run_checks
from annotations.exports import ExportOptions, export
from annotations.splits import create_split
from explorer.cli import main
from failgen_core.importers import import_llava
from store import Store
from store.integrity import check_image
from tests.annotations.curation_factory import Dataset, make_dataset
from tests.failgen_core.import_factory import good_source


def corrupt_body(path: Path) -> None:
    """Keep the PNG signature, the header chunk and the end marker; replace everything between with garbage."""
    data = path.read_bytes()
    head, tail = data[:33], data[-12:]  # signature + IHDR chunk; IEND chunk
    body = bytes((b * 7 + 3) % 256 for b in os.urandom(len(data) - 45))
    path.write_bytes(head + body + tail)


@pytest.fixture
def checked(tmp_path: Path) -> Iterator[tuple[Store, Dataset]]:
    """A dataset whose shard records grid checksums, ingested and split; one grid corrupted after writing."""
    dataset = make_dataset(tmp_path / "data", checksums=True)
    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as st:
        assert st.ingest().ok
        create_split(st, "main", val_percent=30)
        corrupt_body(dataset.root / dataset.qa[4].grid_path)
        yield st, dataset


def test_the_corruption_passes_the_header_check_but_not_the_checksum(checked: tuple[Store, Dataset]) -> None:
    st, dataset = checked
    victim = dataset.qa[4]
    path = dataset.root / victim.grid_path
    assert image_problem(path, "quick") is None  # what every writer checked before: signature and end marker
    assert image_problem(path, "full") is not None  # a decoder sees it
    problem = check_image(path, "quick", sha256=victim.grid_sha256)
    assert problem is not None and problem.kind == "checksum" and problem.rule == "grid_unreadable"
    good = dataset.qa[5]
    assert check_image(dataset.root / good.grid_path, "quick", sha256=good.grid_sha256) is None
    report = run_checks(st, rules=["grid_missing", "grid_unreadable"], images="quick", save=False)
    assert [(f.rule, f.qa_id) for f in report.findings] == [("grid_unreadable", victim.qa_id)]
    assert "checksum" in report.findings[0].message and victim.grid_path in report.findings[0].message


@pytest.mark.parametrize(("fmt", "images", "with_bytes"), [("llava", "link", False), ("hf", "link", False),
                                                           ("parquet", "link", False), ("parquet", "none", True),
                                                           ("vqa", "copy", False)])
def test_every_export_leaves_the_corrupt_pair_out_and_says_so(checked: tuple[Store, Dataset], tmp_path: Path,
                                                               fmt: str, images: str, with_bytes: bool) -> None:
    st, dataset = checked
    victim = dataset.qa[4]
    said: list[str] = []
    out = tmp_path / fmt
    result = export(st, ExportOptions(format=fmt, split="main", images=images, with_image_bytes=with_bytes), out,
                    progress=said.append)
    left = result.manifest["left_out"]
    assert left["missing_image"] == 1 and left["image_problems"]["checksum"] == 1
    assert left["missing_image_examples"] == [victim.qa_id]
    assert any("left out 1 QA pair(s)" in m and "1 checksum" in m and victim.qa_id in m for m in said)
    assert result.rows == len(dataset.qa) - 1
    assert not (out / victim.grid_path).exists()
    if fmt in ("hf", "parquet"):
        rows = [r for f in out.rglob("*.parquet") for r in pq.read_table(f).to_pylist()]
        assert len(rows) == result.rows and victim.qa_id not in {r["qa_id"] for r in rows}
        if fmt == "hf":  # every embedded grid is the file its writer recorded
            sums = {q.qa_id: q.grid_sha256 for q in dataset.qa}
            assert all(hashlib.sha256(r["image"]["bytes"]).hexdigest() == sums[r["qa_id"]] for r in rows)
    else:
        text = "".join(p.read_text() for p in out.glob("*.json*") if p.name != "manifest.json")
        assert victim.qa_id not in text and dataset.qa[5].qa_id in text


def test_the_cli_export_names_the_count(checked: tuple[Store, Dataset], tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    st, dataset = checked
    st.close()
    assert main(["export", str(dataset.root), "--format", "llava", "--split", "main", "--out",
                 str(tmp_path / "cli")]) == 0
    err = capsys.readouterr().err
    assert "left out 1 QA pair(s) whose grid cannot be shipped (1 checksum)" in err
    assert "1 with a missing or unreadable image" in err


def test_a_dataset_without_checksums_keeps_the_header_check(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "old")
    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as st:
        assert st.ingest().ok
        create_split(st, "main", val_percent=30)
        assert st.sql("SELECT count(grid_sha256) FROM qa").rows == [(0,)]
        (dataset.root / dataset.qa[0].grid_path).write_bytes(b"not a png")
        result = export(st, ExportOptions(format="llava", split="main"), tmp_path / "out")
    assert result.manifest["left_out"]["image_problems"] == {"missing": 0, "unreadable": 1, "checksum": 0,
                                                             "escaping": 0}
    assert result.rows == len(dataset.qa) - 1


def test_the_importer_records_each_grid_checksum(tmp_path: Path) -> None:
    src = good_source(tmp_path / "src")
    src.write()
    root = tmp_path / "root"
    import_llava(src.json_path, images=src.images, out=root)
    rows = [r for f in root.glob("shards/*/qa.parquet") for r in pq.read_table(f).to_pylist()]
    assert len(rows) == 5
    for row in rows:
        assert row["grid_sha256"] == hashlib.sha256((root / row["grid_path"]).read_bytes()).hexdigest()
    with Store.open(root / "store.duckdb", root=root) as st:
        assert st.ingest().ok
        assert st.sql("SELECT count(*) FROM qa WHERE grid_sha256 IS NULL").rows == [(0,)]
        items = list(st.items())
    assert all(it.grid_sha256 and check_image(it.image_path, sha256=it.grid_sha256) is None for it in items)
    assert json.loads((root / "dataset.json").read_text())["counts"]["imported"] == 5
