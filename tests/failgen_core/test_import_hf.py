"""``failatlas import hf``: a FailAtlas hf export round-trips; other datasets folders; bad rows located."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from annotations import corrections as C
from annotations.exports import ExportOptions, export
from annotations.splits import create_split
from explorer.cli import main
from failgen_core.importers import DatasetImportError, import_hf
from store import Store
from tests.annotations.curation_factory import make_dataset
from tests.failgen_core.import_factory import image_bytes


def _rows(folder: Path) -> dict[str, list[dict]]:
    return {p.name.split("-")[0]: sorted(pq.read_table(p).to_pylist(), key=lambda r: r["qa_id"])
            for p in sorted((folder / "data").glob("*.parquet"))}


def test_failatlas_hf_export_round_trips(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = make_dataset(tmp_path / "data", tasks=("pick_cube", "open_drawer"), seeds=range(3))
    with Store.open(data.root / "store.duckdb", root=data.root) as st:
        assert st.ingest().ok
        create_split(st, "main", heldout_tasks=["open_drawer"], val_percent=40)
        no_pair = next(q for q in data.qa if q.label == "no")
        C.edit(st, no_pair.qa_id, author="a", base_revision=0, explanation="No, a curated answer.")
        export(st, ExportOptions(format="hf", split="main"), tmp_path / "hf1")
    first = _rows(tmp_path / "hf1")
    assert set(first) == {"train", "validation", "test"}

    root = tmp_path / "again"
    assert main(["import", "hf", str(tmp_path / "hf1"), "--out", str(root)]) == 0
    out = capsys.readouterr().out
    split_cmd = next(line for line in out.splitlines() if line.startswith("the export's split"))
    assert "--name main --val-percent 40 --heldout-tasks open_drawer" in split_cmd
    assert main(["ingest", str(root)]) == 0
    assert main(["split", str(root), "--name", "main", "--val-percent", "40", "--heldout-tasks", "open_drawer"]) == 0
    assert main(["export", str(root), "--format", "hf", "--split", "main", "--out", str(tmp_path / "hf2")]) == 0
    second = _rows(tmp_path / "hf2")
    assert second.keys() == first.keys()
    corrected = 0
    for part in first:
        a = first[part]
        b = second[part]
        assert len(a) == len(b) > 0
        for ra, rb in zip(a, b, strict=True):
            if ra["status"] == "corrected":  # the corrected text is the imported original now
                assert rb["status"] == "unreviewed" and rb["answer"] == "No, a curated answer."
                corrected += 1
                ra, rb = {**ra, "status": None}, {**rb, "status": None}
            assert ra == rb  # every column, the image bytes and path included
    assert corrected == 1 and first["train"][0]["image"]["bytes"]
    meta = json.loads((root / "dataset.json").read_text())
    assert meta["provenance"]["format"] == "hf" and meta["provenance"]["export_manifest"]["split"]["name"] == "main"


def test_generic_folder_and_bad_rows(tmp_path: Path) -> None:
    folder = tmp_path / "hf"
    (folder / "data").mkdir(parents=True)
    (folder / "pics").mkdir()
    (folder / "pics" / "p.png").write_bytes(image_bytes((40, 20), (3, 4, 5), "PNG"))
    good_jpeg = image_bytes((2_000, 64), (80, 20, 20), "JPEG")
    rows = [
        {"id": "r0", "image": {"bytes": good_jpeg, "path": None}, "question": "<image>\nDid it grasp?",
         "answer": "No, the gripper never closed.", "label": None},
        {"id": "r1", "image": {"bytes": None, "path": "pics/p.png"}, "question": "Did it lift?",
         "answer": "It lifted the cube.", "label": "yes"},
        {"id": "r2", "image": {"bytes": None, "path": "../outside.png"}, "question": "q", "answer": "No.", "label": None},
        {"id": "r3", "image": {"bytes": b"garbage", "path": None}, "question": "q", "answer": "No.", "label": None},
        {"id": "r0", "image": {"bytes": good_jpeg, "path": None}, "question": "q", "answer": "No.", "label": None},
        {"id": "r5", "image": {"bytes": good_jpeg, "path": None}, "question": "q", "answer": "Perhaps.", "label": None},
        {"id": "r6", "image": {"bytes": None, "path": None}, "question": "q", "answer": "Yes.", "label": None},
        {"id": "r7", "image": {"bytes": good_jpeg, "path": None}, "question": "q", "answer": None, "label": None},
    ]
    image_type = pa.struct([("bytes", pa.binary()), ("path", pa.string())])
    table = pa.table({
        "id": [r["id"] for r in rows], "image": pa.array([r["image"] for r in rows], image_type),
        "question": [r["question"] for r in rows], "answer": [r["answer"] for r in rows],
        "label": [r["label"] for r in rows],
    })
    pq.write_table(table, folder / "data" / "test-00000-of-00001.parquet")
    report = import_hf(folder, out=tmp_path / "root", name="real robot")
    kinds = {(i.item_id, i.kind) for i in report.issues}
    assert kinds == {("r2", "image_escapes"), ("r3", "unreadable_image"), ("r0", "duplicate_id"),
                     ("r5", "no_yes_no"), ("r6", "missing_image"), ("r7", "no_gpt_turn")}
    assert all(" row " in i.where for i in report.issues)
    assert report.imported == 2
    (shard,) = (tmp_path / "root" / "shards").iterdir()
    qa = {r["qa_id"]: r for r in pq.read_table(shard / "qa.parquet").to_pylist()}
    assert qa["r0"]["question"] == "Did it grasp?" and qa["r0"]["failure_type"] == "grasp"
    assert qa["r0"]["grid_path"].endswith(".jpg") and qa["r1"]["label"] == "yes"  # the label column decides
    assert (tmp_path / "root" / qa["r0"]["grid_path"]).read_bytes() == good_jpeg
    assert {r["task"] for r in qa.values()} == {"real_robot"}
    assert not list(tmp_path.glob(".root.*"))  # no spool or temp folder left beside the output
    with pytest.raises(DatasetImportError, match="no .parquet or .arrow"):
        import_hf(tmp_path / "root" / "grids", out=tmp_path / "x")


_SAVE_TO_DISK = """
import io, sys
import datasets
from PIL import Image

def png(i):
    buf = io.BytesIO()
    Image.new("RGB", (64, 32), (i * 40, 9, 9)).save(buf, format="PNG")
    return buf.getvalue()

features = datasets.Features({"image": datasets.Image(), "question": datasets.Value("string"),
                              "answer": datasets.Value("string")})
ds = datasets.Dataset.from_dict({
    "image": [{"bytes": png(i), "path": None} for i in range(3)],
    "question": ["Did it grasp?", "Did it lift?", "Did it place?"],
    "answer": ["Yes.", "No, the block fell off.", "No, the gripper went for the wrong object."],
}, features=features)
ds.save_to_disk(sys.argv[1])
"""


def test_save_to_disk_folder(tmp_path: Path) -> None:
    if importlib.util.find_spec("datasets") is None:
        pytest.skip("datasets is not installed")
    # In a child process: importing datasets here would fix its cache folder for the whole session.
    env = {**os.environ, "HF_HOME": str(tmp_path / "hf_home"), "HF_DATASETS_OFFLINE": "1"}
    proc = subprocess.run([sys.executable, "-c", _SAVE_TO_DISK, str(tmp_path / "saved")], env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert list((tmp_path / "saved").glob("*.arrow"))
    report = import_hf(tmp_path / "saved", out=tmp_path / "root")
    assert report.imported == 3 and report.issues == ()
    (shard,) = (tmp_path / "root" / "shards").iterdir()
    types = sorted(r["failure_type"] for r in pq.read_table(shard / "qa.parquet").to_pylist())
    assert types == ["none", "slip", "wrong_object"]
