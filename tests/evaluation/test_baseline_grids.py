"""The baseline reads any grid: cells of any size and aspect, separators of any width; cameras checked."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from annotations.splits import create_split
from evaluation.answers import dataset_templates
from evaluation.items import SplitPart, load_items
from evaluation.predictors.baseline import (
    BaselinePredictor,
    BaselineSettings,
    CameraCountError,
    grid_features,
    train_baseline,
)
from evaluation.predictors.grid_layout import AxisLayout, GridLayoutError, grid_layout
from explorer.cli import main
from failgen_core.grid import render_grid
from failgen_core.importers import import_llava
from store import Store
from tests.failgen_core.import_factory import LlavaSource, turns

CELL_W, CELL_H, SEP = 1280, 720, 10  # REFLECT's frames and separators


def frame(seed: int, size: tuple[int, int] = (CELL_H, CELL_W)) -> np.ndarray:
    """A camera frame with structure in both directions (no uniform pixel row or column)."""
    h, w = size
    y, x = np.mgrid[0:h, 0:w]
    img = np.stack([(x * 255 // w + seed * 40) % 256, (y * 255 // h) % 256, ((x + y) // 7 + seed * 17) % 256], axis=2)
    img[h // 4 : h // 2, w // 3 : w // 3 + w // 8] = (seed * 60 % 256, 200, 30)
    return img.astype(np.uint8)


def reflect_grid(frames: int, *, rows: int = 1, seed: int = 0, separator: tuple[int, int, int] = (0, 0, 0)
                 ) -> np.ndarray:
    """``rows`` x ``frames`` cells of 1280 x 720 px between 10-px separators of ``separator``."""
    grid = np.empty((rows * CELL_H + (rows - 1) * SEP, frames * CELL_W + (frames - 1) * SEP, 3), np.uint8)
    grid[:] = separator
    for r in range(rows):
        for f in range(frames):
            y, x = r * (CELL_H + SEP), f * (CELL_W + SEP)
            grid[y : y + CELL_H, x : x + CELL_W] = frame(seed + 3 * r + f)
    return grid


def test_layout_of_wide_cells_with_10px_separators() -> None:
    grid = reflect_grid(3)
    layout = grid_layout(grid)
    assert layout.rows == AxisLayout(1, CELL_H, 0) and layout.columns == AxisLayout(3, CELL_W, SEP)
    assert np.array_equal(layout.cell(grid, 0, 2), frame(2))
    two = reflect_grid(2, rows=2, separator=(255, 255, 255))
    assert grid_layout(two) == grid_layout(two, rows=2, columns=2)
    assert grid_layout(two).rows == AxisLayout(2, CELL_H, SEP)
    with pytest.raises(GridLayoutError, match=r"does not show 4 frame columns of one size.*separated by uniform"):
        grid_layout(grid, columns=4)


def test_layout_of_generated_grids_with_blank_frames() -> None:
    """The generator's grids: 2-px white gaps, and the frames after the sub-task's are left white."""
    rng = np.random.default_rng(0)
    cams = ("front", "wrist")
    frames = {c: [rng.integers(0, 200, (20, 30, 3), dtype=np.uint8) for _ in range(5)] for c in cams}
    grid = render_grid(frames, camera_order=cams, subtask=0, num_frames=5)
    want = (AxisLayout(2, 20, 2), AxisLayout(5, 30, 2))
    assert (grid_layout(grid).rows, grid_layout(grid).columns) == want  # read from the image alone
    assert (grid_layout(grid, rows=2, columns=5).rows, grid_layout(grid, rows=2, columns=5).columns) == want


@pytest.fixture
def reflect_root(tmp_path: Path) -> Path:
    """An imported set of 1-camera grids of 1280 x 720 frames with 10-px separators (no camera names)."""
    src = LlavaSource(tmp_path / "src")
    src.images.mkdir(parents=True)
    for i in range(4):
        name = f"ep{i}.png"
        Image.fromarray(reflect_grid(3, seed=i)).save(src.images / name, compress_level=1)
        answer = "Yes, it did." if i % 2 else "No, the gripper missed the handle."
        src.add(i, name, turns(f"Did the robot open the drawer in episode {i}?", answer))
    src.write()
    root = tmp_path / "reflect"
    import_llava(src.json_path, images=src.images, out=root, name="reflect")
    with Store.open(root / "store.duckdb", root=root) as st:
        assert st.ingest().ok
        create_split(st, "r", val_percent=0)
    return root


def test_the_baseline_trains_and_predicts_on_1280x720_cells(reflect_root: Path, tmp_path: Path) -> None:
    with Store.open(reflect_root / "store.duckdb", root=reflect_root) as st:
        items = load_items(st, SplitPart("r", "train"))
        assert len(items) == 4 and all(it.camera_order == () for it in items)
        feats = grid_features(items[0], cell_px=16)
        assert feats.shape == (12, 16, 16)  # one camera row: frames 0, k, k+1 and their difference
        report = train_baseline(items, tmp_path / "r.pt", settings=BaselineSettings(epochs=1, cell_px=16, width=4))
        predictor = BaselinePredictor(report.path, templates=dataset_templates(tmp_path))
        assert predictor.rows == 1
        outcome = predictor.predict(items)
    assert len(outcome.predictions) == 4 and all(p.label in ("yes", "no") for p in outcome.predictions)


def test_a_3_camera_checkpoint_refuses_1_camera_data(eval_store: Store, reflect_root: Path, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    train = load_items(eval_store, SplitPart("ev", "train"))[:32]
    ckpt = train_baseline(train, tmp_path / "three.pt", settings=BaselineSettings(epochs=1, cell_px=16, width=4)).path
    predictor = BaselinePredictor(ckpt, templates=dataset_templates(tmp_path))
    assert predictor.rows == 3 and predictor.cameras == train[0].camera_order
    one = replace(train[0], camera_order=("front",))  # a dataset that names one camera
    with pytest.raises(CameraCountError, match=r"reads grids of 3 camera row\(s\) \(front, overhead, wrist\); "
                                               r"QA \S+ has 1 \(front\)"):
        predictor.classify([one])
    # Imported grids name no camera: the rows read from the image are checked, through the CLI.
    assert main(["predict", str(reflect_root), "--predictor", f"baseline:{ckpt}", "--split", "r:train",
                 "--name", "b"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("failatlas: error: baseline checkpoint three.pt")
    assert "has 1 camera row(s); the model reads grids of 3" in err[0] and "internal error" not in err[0]
    assert "train-baseline" in err[0]
    with Store.open(reflect_root / "store.duckdb", root=reflect_root) as st:
        assert st.prediction_run("b") is None  # nothing stored
    assert json.loads((reflect_root / "dataset.json").read_text())["cameras"] == []
