"""Import a LLaVA conversation file made elsewhere, correct one label, and export the cleaned set.

    python examples/04_import_llava.py --out data/imported_example

Writes a tiny LLaVA file (three items, one of them broken) with its images under ``OUT/source``,
imports it as the dataset folder ``OUT/dataset``, ingests it, corrects one answer and exports the
split as LLaVA JSON again.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from PIL import Image

from annotations import corrections
from annotations.exports import ExportOptions, export
from annotations.splits import create_split
from failgen_core.importers import import_llava
from store import Store


def write_source(folder: Path) -> Path:
    """A LLaVA file as another lab might ship it: id, image, a human and a gpt turn per item."""
    images = folder / "images"
    images.mkdir(parents=True)
    Image.new("RGB", (768, 256), (40, 90, 160)).save(images / "ep1_0.jpg", quality=90)
    Image.new("RGB", (768, 256), (160, 90, 40)).save(images / "ep1_1.png")
    items = [
        {"id": "lab-001", "image": "ep1_0.jpg", "conversations": [
            {"from": "human", "value": "<image>\nDid the robot successfully grasp the mug?"},
            {"from": "gpt", "value": "Yes"}]},
        {"id": "lab-002", "image": "ep1_1.png", "conversations": [
            {"from": "human", "value": "<image>\nDid the robot successfully lift the mug?"},
            {"from": "gpt", "value": "No, the mug slipped out of the gripper."}]},
        {"id": "lab-003", "image": "ep1_2.png", "conversations": [
            {"from": "human", "value": "<image>\nDid the robot place the mug?"},
            {"from": "gpt", "value": "No."}]},  # its image was never copied: reported, the rest imported
    ]
    path = folder / "eval.json"
    path.write_text(json.dumps(items, indent=1))
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("data/imported_example"))
    args = parser.parse_args()
    out = args.out.resolve()
    shutil.rmtree(out, ignore_errors=True)
    source = write_source(out / "source")
    root = out / "dataset"
    report = import_llava(source, images=source.parent / "images", out=root, name="lab_eval",
                          episode_pattern=r"(?P<episode>ep\d+)_(?P<subtask>\d+)")
    for issue in report.issues:
        print(issue.located())
    print(report.summary())
    with Store.open(root / "store.duckdb", root=root) as st:
        st.ingest()
        detail = st.episode_detail(st.qa("lab-002")["episode_id"])
        print(f"episode {detail.episode['episode_id']}: {len(detail.qa)} QA pairs, "
              f"3D replay recorded: {detail.has_trajectory}")
        for row in detail.qa:
            print(f"  sub-task {row['subtask']} [{row['label']:>3} {row['failure_type']:>7}] {row['question']}")
        state = corrections.get_label(st, "lab-001")
        corrections.edit(st, "lab-001", author="curator", base_revision=state.revision,
                         explanation="Yes, the gripper closed around the mug's handle.")
        create_split(st, "all", val_percent=0)
        result = export(st, ExportOptions(format="llava", split="all"), out / "export")
    for item in json.loads((result.out_dir / "train.json").read_text()):
        print(f"exported {item['id']}: {item['conversations'][1]['value']}")


if __name__ == "__main__":
    main()
