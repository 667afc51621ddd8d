"""``failatlas import llava``: QA pairs from LLaVA items, images and thumbnails, provenance, bad input."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from PIL import Image

from failgen_core.importers import (
    DatasetImportError,
    classify_answer,
    gallery_image,
    import_llava,
    legible_image,
    strip_image_token,
)
from failgen_core.importers.images import THUMB_MAX_SIDE, VIEW_MAX_SIDE
from tests.failgen_core.import_factory import LlavaSource, good_source, image_bytes, turns


def _qa(root: Path) -> dict[str, dict]:
    (shard,) = (root / "shards").iterdir()
    return {r["qa_id"]: r for r in pq.read_table(shard / "qa.parquet").to_pylist()}


def _episodes(root: Path) -> dict[str, dict]:
    (shard,) = (root / "shards").iterdir()
    return {r["episode_id"]: r for r in pq.read_table(shard / "episodes.parquet").to_pylist()}


def test_answer_words_and_types() -> None:
    assert classify_answer("Yes, fine.")[:2] == ("yes", "none")
    assert classify_answer("yes")[:2] == ("yes", "none")
    assert classify_answer("NO, the cube slipped out of the gripper")[:2] == ("no", "slip")
    assert classify_answer("no the gripper never closed")[:2] == ("no", "grasp")
    assert classify_answer("No. Something happened.")[:2] == ("no", "unknown")
    assert classify_answer("Nope, it failed")[0] == ""  # "nope" is not "no"
    assert classify_answer("Maybe")[0] == ""
    assert strip_image_token("<image>\nDid it work?") == "Did it work?"
    assert strip_image_token("Did it work?\n<image>") == "Did it work?"
    assert strip_image_token("Look: <image> did it work?") == "Look: did it work?"
    assert strip_image_token("<image>\n<image>\nTwo lines?\nYes two.") == "Two lines?\nYes two."


def test_import_good_items(tmp_path: Path) -> None:
    src = good_source(tmp_path / "src")
    src.write()
    report = import_llava(src.json_path, images=src.images, out=tmp_path / "root")
    assert (report.items, report.imported, report.episodes, report.issues) == (5, 5, 5, ())
    root = tmp_path / "root"
    qa = _qa(root)
    assert sorted(qa) == ["7", "a1", "a2", "b1", "c1"]  # the original ids (7 was a number)
    assert qa["a1"]["question"] == "Did the robot grasp the red cube?"
    assert qa["a2"]["explanation"] == "No, the red cube slipped out of the gripper."
    assert {k: (r["label"], r["failure_type"], r["failure_mode"]) for k, r in qa.items()} == {
        "a1": ("yes", "none", "none"), "a2": ("no", "slip", "slip"), "b1": ("no", "grasp", "no_grasp"),
        "7": ("no", "unknown", "unknown"), "c1": ("yes", "none", "none"),
    }
    episodes = _episodes(root)
    for row in qa.values():
        ep = episodes[row["episode_id"]]
        assert ep["num_steps"] == 0 and ep["failed_subtask"] is None and json.loads(ep["failure_spec"])["source"] == "import"
        meta = json.loads(ep["params"])["items"][0]
        original = next(i for i in src.items if str(i["id"]) == row["qa_id"])
        assert meta["id"] == str(original["id"]) and meta["image"] == original["image"]
        assert meta["original"] == original  # the full text, exactly
        grid = root / row["grid_path"]
        assert grid.read_bytes() == (src.images / original["image"]).read_bytes()
        assert grid.stat().st_ino == (src.images / original["image"]).stat().st_ino  # hard-linked
        assert Path(row["grid_path"]).suffix == (".jpg" if original["image"].lower().endswith(".jpg") else ".png")
        with Image.open(root / meta["thumb"]) as thumb:
            assert max(thumb.size) <= THUMB_MAX_SIDE and thumb.format == "PNG"
        with Image.open(root / meta["view"]) as view:
            assert max(view.size) <= max(VIEW_MAX_SIDE, max(meta["width"], meta["height"]))
    wide = json.loads(episodes[qa["7"]["episode_id"]]["params"])["items"][0]
    assert gallery_image(root, wide["grid"]) == root / wide["thumb"]
    assert legible_image(root, wide["grid"]) == root / wide["view"]
    small = qa["a1"]["grid_path"]
    assert legible_image(root, small) == root / small  # small grids are their own view
    assert gallery_image(root, "grids/t/e/0.png") == root / "grids/t/e/0.png"  # no thumbnail: the grid
    assert (wide["width"], wide["height"]) == (12_000, 120)
    assert wide["view"] != wide["grid"]
    with Image.open(root / wide["view"]) as view:
        assert view.size == (VIEW_MAX_SIDE, 41)
    with Image.open(root / wide["thumb"]) as thumb:
        assert thumb.size[0] == THUMB_MAX_SIDE
    meta = json.loads((root / "dataset.json").read_text())
    assert meta["source"] == "import" and meta["has_trajectory"] is False
    prov = meta["provenance"]
    assert prov["file"] == str(src.json_path) and prov["format"] == "llava"
    assert prov["sha256"] == hashlib.sha256(src.json_path.read_bytes()).hexdigest()
    assert prov["options"]["images"] == str(src.images) and prov["options"]["episode_pattern"] is None
    assert not list(root.parent.glob(".root.import-tmp-*"))  # the temp folder was renamed


def test_episode_pattern_groups_items(tmp_path: Path) -> None:
    src = LlavaSource(tmp_path / "src")
    src.add("s1", src.image("ep9_1.png"), turns("sub-task 1?", "No, the cube slipped."))
    src.add("s0", src.image("ep9_0.png"), turns("sub-task 0?", "Yes."))
    src.add("t0", src.image("ep10_0.png"), turns("sub-task 0?", "Yes."))
    src.add("dup", src.image("ep10_00.png"), turns("sub-task 0 again?", "Yes."))
    src.add("odd", src.image("other.png"), turns("no match?", "Yes."))
    src.write()
    report = import_llava(src.json_path, images=src.images, out=tmp_path / "root", name="lab set",
                          episode_pattern=r"(?P<episode>ep\d+)_(?P<subtask>\d+)\.png")
    assert report.episodes == 3 and report.imported == 5
    kinds = {(i.index, i.kind) for i in report.issues}
    assert kinds == {(3, "subtask_renumbered"), (4, "pattern_mismatch")}
    qa = _qa(tmp_path / "root")
    assert qa["s0"]["episode_id"] == qa["s1"]["episode_id"] != qa["t0"]["episode_id"]
    assert (qa["s0"]["subtask"], qa["s1"]["subtask"], qa["t0"]["subtask"], qa["dup"]["subtask"]) == (0, 1, 0, 1)
    assert {r["task"] for r in qa.values()} == {"lab_set"}
    ep = _episodes(tmp_path / "root")[qa["s1"]["episode_id"]]
    assert (ep["failure_type"], ep["num_keyframes"], ep["success"]) == ("slip", 2, False)
    assert qa["s1"]["grid_path"].endswith(f"{ep['episode_id']}/1.png")
    with pytest.raises(DatasetImportError, match="no named group 'episode'"):
        import_llava(src.json_path, out=tmp_path / "other", episode_pattern=r"(?P<ep>\d+)")
    with pytest.raises(DatasetImportError, match="not a valid regular expression"):
        import_llava(src.json_path, out=tmp_path / "other", episode_pattern=r"(?P<episode>")


def test_bad_items_are_located_and_the_rest_imported(tmp_path: Path) -> None:
    src = LlavaSource(tmp_path / "src")
    ok = src.image("ok.png")
    src.add("good", ok, turns("fine?", "Yes, fine."))
    src.add("missing", "nowhere.png", turns("q?", "No, it slipped."))
    (src.images / "corrupt.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    src.add("corrupt", "corrupt.png", turns("q?", "No."))
    (src.images / "cut.jpg").write_bytes(image_bytes((200, 100), (9, 9, 9), "JPEG")[:300])
    src.add("truncated", "cut.jpg", turns("q?", "No."))
    (tmp_path / "secret.png").write_bytes(image_bytes((8, 8), (1, 1, 1), "PNG"))
    src.add("escape", "../secret.png", turns("q?", "No."))
    src.add("absolute", str(tmp_path / "secret.png"), turns("q?", "No."))
    os.symlink(tmp_path / "secret.png", src.images / "link.png")
    src.add("symlink", "link.png", turns("q?", "No."))
    src.add("good", ok, turns("again?", "Yes."))  # duplicate id
    src.add("no-gpt", ok, turns("q?", None))
    src.add("several", ok, turns("first?", "No, the gripper never closed.", ("human", "why?"), ("gpt", "No, because.")))
    src.add("maybe", ok, turns("q?", "It is unclear."))
    src.add("latin1", ok, turns("q?", "No, the cube PLACEHOLDER slipped."))
    src.add(None, ok, turns("no id?", "Yes."))
    src.add("noimage", None, turns("q?", "Yes."))
    src.items.append("not an object")
    src.write(raw_replacements={"PLACEHOLDER": b"caf\xe9"})
    report = import_llava(src.json_path, images=src.images, out=tmp_path / "root")
    by_id = {(i.item_id, i.kind) for i in report.issues}
    assert by_id == {
        ("missing", "missing_image"), ("corrupt", "unreadable_image"), ("truncated", "unreadable_image"),
        ("escape", "image_escapes"), ("absolute", "image_escapes"), ("symlink", "image_escapes"),
        ("good", "duplicate_id"), ("no-gpt", "no_gpt_turn"), ("several", "several_turns"),
        ("maybe", "no_yes_no"), ("latin1", "non_utf8"), ("noimage", "missing_image"), (None, "bad_item"),
    }
    dup = next(i for i in report.issues if i.kind == "duplicate_id")
    assert dup.index == 7 and "already used by item 0" in dup.message
    assert next(i for i in report.issues if i.kind == "non_utf8").index == 11
    assert "byte 0xe9" in next(i for i in report.issues if i.kind == "non_utf8").message
    assert next(i for i in report.issues if i.kind == "bad_item").index == 14
    assert report.imported == 3 and report.items == 15 and len(report.errors) == 12
    qa = _qa(tmp_path / "root")
    several = qa["several"]
    assert several["question"] == "first?" and several["explanation"] == "No, the gripper never closed."
    assert several["failure_type"] == "grasp"
    ep = _episodes(tmp_path / "root")[several["episode_id"]]
    assert len(json.loads(ep["params"])["items"][0]["original"]["conversations"]) == 4  # every turn kept
    (shard,) = (tmp_path / "root" / "shards").iterdir()
    lines = [json.loads(line) for line in (shard / "errors.jsonl").read_text().splitlines()]
    assert [line["extra"]["message"] for line in lines] == [i.located() for i in report.issues]
    assert all(line["spec"]["index"] is not None and line["exception"] for line in lines)
    assert "imported 3 of 15 items" in report.summary() and "12 items left out" in report.summary()


def test_unusable_sources_and_outputs(tmp_path: Path) -> None:
    src = good_source(tmp_path / "src")
    src.write()
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "x").write_text("x")
    with pytest.raises(DatasetImportError, match="not empty"):
        import_llava(src.json_path, images=src.images, out=tmp_path / "busy")
    bad = tmp_path / "bad.json"
    bad.write_text('[{"id": 1,\n "image": ]')
    with pytest.raises(DatasetImportError, match=r"not valid JSON: .* line 2"):
        import_llava(bad, out=tmp_path / "x")
    empty = tmp_path / "none.json"
    empty.write_text(json.dumps([{"id": 1, "image": "a.png", "conversations": []}]))
    with pytest.raises(DatasetImportError, match="no well-formed item"):
        import_llava(empty, out=tmp_path / "y")
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_json_lines_items_carry_their_line(tmp_path: Path) -> None:
    src = good_source(tmp_path / "src")
    path = tmp_path / "src" / "data.jsonl"
    lines = [json.dumps(i) for i in src.items[:2]] + ["{broken", json.dumps(src.items[2])]
    path.write_text("\n".join(lines) + "\n")
    report = import_llava(path, images=src.images, out=tmp_path / "root")
    assert report.imported == 3
    (issue,) = report.issues
    assert issue.index == 2 and issue.where.endswith("data.jsonl:3") and issue.kind == "bad_item"


def test_check_and_import_share_one_vocabulary_and_imports_go_one_way() -> None:
    import ast

    import annotations.checks as checks
    import failgen_core.dataset.vocabulary as vocabulary

    assert checks.TYPE_PATTERNS is vocabulary.TYPE_PATTERNS
    assert checks.named_failure_types is vocabulary.named_failure_types and checks.answer_word is vocabulary.answer_word
    folder = Path(vocabulary.__file__).parent
    for path in [folder / "vocabulary.py", *sorted((folder / "importers").glob("*.py"))]:
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            for name in names:
                assert name.split(".")[0] not in ("store", "annotations", "evaluation", "explorer"), (path, name)


def test_image_modes_and_shared_images(tmp_path: Path) -> None:
    src = LlavaSource(tmp_path / "src")
    src.images.mkdir(parents=True)
    Image.new("P", (64, 32), 3).save(src.images / "palette.png")
    Image.new("RGBA", (64, 32), (1, 2, 3, 100)).save(src.images / "alpha.png")
    Image.new("I;16", (64, 32), 4000).save(src.images / "deep.png")
    Image.new("CMYK", (64, 32), (0, 50, 90, 10)).save(src.images / "print.jpg")
    Image.new("L", (300, 5000), 128).save(src.images / "tall.jpg")
    for i, name in enumerate(["palette.png", "alpha.png", "deep.png", "print.jpg", "tall.jpg", "alpha.png"]):
        src.add(f"m{i}", name, turns("q?", "Yes."))
    src.write()
    report = import_llava(src.json_path, images=src.images, out=tmp_path / "root")
    assert report.imported == 6 and report.issues == ()
    qa = _qa(tmp_path / "root")
    episodes = _episodes(tmp_path / "root")
    for row in qa.values():
        meta = json.loads(episodes[row["episode_id"]]["params"])["items"][0]
        with Image.open(tmp_path / "root" / meta["thumb"]) as thumb:
            assert max(thumb.size) <= THUMB_MAX_SIDE
        assert (tmp_path / "root" / row["grid_path"]).read_bytes() == (src.images / meta["image"]).read_bytes()
    assert qa["m1"]["grid_path"] != qa["m5"]["grid_path"]  # one source image, two QA pairs, two grids
