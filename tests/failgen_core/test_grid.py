"""Tests of the grid renderer and its PNG writer."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from failgen_core.grid import (
    LABEL_BOX_COLOR,
    WHITE,
    encode_png,
    frame_label_box,
    grid_shape,
    render_episode_grids,
    render_grid,
    save_episode_grids,
    save_grid_png,
)

CAMERAS = ("front", "overhead", "wrist")


def make_frames(
    cameras: tuple[str, ...] = CAMERAS, num_frames: int = 4, size: tuple[int, int] = (48, 64), seed: int = 0
) -> dict[str, list[np.ndarray]]:
    """Distinct images per camera and frame; values stay below 250 so no pixel looks like white."""
    rng = np.random.default_rng(seed)
    return {c: [rng.integers(0, 250, (*size, 3), dtype=np.uint8) for _ in range(num_frames)] for c in cameras}


def cell(grid: np.ndarray, row: int, col: int, size: tuple[int, int], gap: int = 2) -> np.ndarray:
    h, w = size
    return grid[row * (h + gap) : row * (h + gap) + h, col * (w + gap) : col * (w + gap) + w]


def outside_box(image: np.ndarray, box: tuple[int, int]) -> np.ndarray:
    """Mask of the pixels of a cell not covered by the top-left label box."""
    mask = np.ones(image.shape[:2], dtype=bool)
    mask[: box[0], : box[1]] = False
    return mask


def test_shape_matches_grid_shape() -> None:
    frames = make_frames(num_frames=5, size=(48, 64))
    grid = render_grid(frames, camera_order=CAMERAS, subtask=1, num_frames=5)
    assert grid.dtype == np.uint8
    assert (
        grid.shape
        == grid_shape(rows=3, columns=5, cell_height=48, cell_width=64)
        == (3 * 48 + 4, 5 * 64 + 8, 3)
    )


@pytest.mark.parametrize("subtask", [0, 1, 2])
def test_future_columns_white_and_real_columns_equal_input(subtask: int) -> None:
    size = (48, 64)
    frames = make_frames(num_frames=4, size=size)
    grid = render_grid(frames, camera_order=CAMERAS, subtask=subtask, num_frames=4)
    for row, camera in enumerate(CAMERAS):
        for f in range(4):
            got = cell(grid, row, f, size)
            if f <= subtask + 1:
                box = frame_label_box(size[0], f)
                keep = outside_box(got, box)
                assert np.array_equal(got[keep], frames[camera][f][keep]), (camera, f)
            else:
                assert (got == WHITE).all(), (camera, f)
    # Everything right of the last real column, gaps included, is white.
    first_white_x = (subtask + 2) * (size[1] + 2) - 2
    assert (grid[:, first_white_x:] == WHITE).all()


def test_separators_are_white() -> None:
    size = (32, 32)
    grid = render_grid(make_frames(num_frames=3, size=size), camera_order=CAMERAS, subtask=1, num_frames=3)
    assert (grid[size[0] : size[0] + 2] == WHITE).all()
    assert (grid[:, size[1] : size[1] + 2] == WHITE).all()


def test_frame_number_boxes_drawn_and_differ_per_frame() -> None:
    size = (64, 64)
    frames = {"front": [np.full((*size, 3), 128, dtype=np.uint8) for _ in range(4)]}
    grid = render_grid(frames, camera_order=["front"], subtask=2, num_frames=4)
    boxes = []
    for f in range(4):
        h, w = frame_label_box(size[0], f)
        box = cell(grid, 0, f, size)[:h, :w]
        dark = (box == LABEL_BOX_COLOR).all(axis=2)
        lit = (box == WHITE).all(axis=2)
        assert dark.any() and lit.any(), f"frame {f}: no visible number"
        assert (dark | lit).all(), f"frame {f}: box holds other colours"
        boxes.append(lit)
        # Just outside the box the scene is untouched.
        assert (cell(grid, 0, f, size)[h:, :][:, :w] == 128).all()
    assert len({b.tobytes() for b in boxes}) == 4, "the digits 0..3 must look different"


def test_two_digit_frame_numbers_get_a_wider_box() -> None:
    assert frame_label_box(256, 12)[1] > frame_label_box(256, 3)[1]
    assert frame_label_box(256, 3)[0] == frame_label_box(256, 12)[0]
    frames = make_frames(cameras=("front",), num_frames=13, size=(40, 40))
    grid = render_grid(frames, camera_order=["front"], subtask=11, num_frames=13)
    h, w = frame_label_box(40, 12)
    assert (cell(grid, 0, 12, (40, 40))[:h, :w] == WHITE).all(axis=2).any()


def test_label_scales_with_cell_size() -> None:
    assert frame_label_box(256, 0)[0] > frame_label_box(128, 0)[0] > frame_label_box(32, 0)[0]


def test_no_labels_copies_images_exactly() -> None:
    size = (24, 24)
    frames = make_frames(num_frames=3, size=size)
    grid = render_grid(frames, camera_order=CAMERAS, subtask=1, num_frames=3, label_frames=False)
    for row, camera in enumerate(CAMERAS):
        for f in range(3):
            assert np.array_equal(cell(grid, row, f, size), frames[camera][f])


def test_rows_follow_camera_order() -> None:
    size = (16, 16)
    frames = {
        name: [np.full((*size, 3), value, dtype=np.uint8) for _ in range(3)]
        for name, value in (("front", 10), ("overhead", 20), ("wrist", 30))
    }
    order = ["wrist", "front", "overhead"]
    grid = render_grid(frames, camera_order=order, subtask=1, num_frames=3, label_frames=False)
    for row, value in enumerate((30, 10, 20)):
        assert (cell(grid, row, 0, size) == value).all()


def test_extra_cameras_and_missing_future_frames_are_fine() -> None:
    frames = make_frames(cameras=("front", "wrist", "left"), num_frames=4)
    frames["front"] = frames["front"][:2]
    frames["wrist"] = frames["wrist"][:2]
    grid = render_grid(frames, camera_order=["front", "wrist"], subtask=0, num_frames=4)
    assert grid.shape[0] == 2 * 48 + 2


def test_gap_width_configurable() -> None:
    frames = make_frames(num_frames=3, size=(10, 10))
    grid = render_grid(frames, camera_order=CAMERAS, subtask=0, num_frames=3, cell_gap_px=0)
    assert grid.shape == (30, 30, 3)


def test_tiny_cells_smaller_than_the_label_box() -> None:
    frames = make_frames(num_frames=3, size=(4, 4))
    grid = render_grid(frames, camera_order=CAMERAS, subtask=1, num_frames=3)
    assert grid.shape == grid_shape(rows=3, columns=3, cell_height=4, cell_width=4)


def test_error_missing_camera_names_it() -> None:
    frames = make_frames(cameras=("front", "wrist"))
    with pytest.raises(ValueError, match="'overhead'"):
        render_grid(frames, camera_order=CAMERAS, subtask=0, num_frames=4)


def test_error_inconsistent_size_names_camera_and_frame() -> None:
    frames = make_frames()
    frames["wrist"][1] = np.zeros((32, 64, 3), dtype=np.uint8)
    with pytest.raises(ValueError, match=r"camera 'wrist', frame 1: image size 32x64 differs"):
        render_grid(frames, camera_order=CAMERAS, subtask=0, num_frames=4)


def test_error_wrong_dtype_names_camera_and_frame() -> None:
    frames = make_frames()
    frames["overhead"][0] = frames["overhead"][0].astype(np.float32)
    with pytest.raises(ValueError, match=r"camera 'overhead', frame 0: expected dtype uint8, got float32"):
        render_grid(frames, camera_order=CAMERAS, subtask=0, num_frames=4)


def test_error_rgba_names_camera_and_frame() -> None:
    frames = make_frames()
    frames["front"][2] = np.zeros((48, 64, 4), dtype=np.uint8)
    with pytest.raises(ValueError, match=r"camera 'front', frame 2: expected an HxWx3 RGB image"):
        render_grid(frames, camera_order=CAMERAS, subtask=1, num_frames=4)


def test_error_missing_frame_names_camera_and_frame() -> None:
    frames = make_frames()
    frames["wrist"] = frames["wrist"][:2]
    with pytest.raises(ValueError, match=r"camera 'wrist', frame 2: missing"):
        render_grid(frames, camera_order=CAMERAS, subtask=1, num_frames=4)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"subtask": 3, "num_frames": 4}, "subtask must be in 0..2"),
        ({"subtask": -1, "num_frames": 4}, "subtask must be in 0..2"),
        ({"subtask": 0, "num_frames": 4, "camera_order": []}, "camera_order is empty"),
        ({"subtask": 0, "num_frames": 4, "camera_order": ["front", "front"]}, "duplicate"),
        ({"subtask": 0, "num_frames": 4, "camera_order": "front"}, "got the string"),
        ({"subtask": 0, "num_frames": 3}, "more than num_frames=3"),
    ],
)
def test_argument_errors(kwargs: dict, message: str) -> None:
    args = {"camera_order": CAMERAS, **kwargs}
    with pytest.raises(ValueError, match=message):
        render_grid(make_frames(), **args)


def test_episode_grids_equal_single_renders() -> None:
    frames = make_frames(num_frames=5)
    grids = render_episode_grids(frames, camera_order=CAMERAS, num_frames=5)
    assert len(grids) == 4
    for k, grid in enumerate(grids):
        assert np.array_equal(grid, render_grid(frames, camera_order=CAMERAS, subtask=k, num_frames=5)), k


def test_save_episode_grids_writes_decodable_pngs(tmp_path: Path) -> None:
    frames = make_frames(num_frames=4)
    out_dir = tmp_path / "grids" / "task" / "episode"
    paths = save_episode_grids(frames, camera_order=CAMERAS, num_frames=4, out_dir=out_dir)
    assert paths == [out_dir / f"{k}.png" for k in range(3)]
    for k, path in enumerate(paths):
        with Image.open(path) as image:
            assert image.format == "PNG" and image.mode == "RGB"
            decoded = np.asarray(image)
        assert np.array_equal(decoded, render_grid(frames, camera_order=CAMERAS, subtask=k, num_frames=4)), k


@pytest.mark.parametrize("shape", [(1, 1, 3), (7, 13, 3), (50, 33, 3)])
@pytest.mark.parametrize("level", [0, 1, 6])
def test_encode_png_round_trips(shape: tuple[int, int, int], level: int) -> None:
    image = np.random.default_rng(1).integers(0, 256, shape, dtype=np.uint8)
    with Image.open(io.BytesIO(encode_png(image, compress_level=level))) as decoded:
        assert np.array_equal(np.asarray(decoded), image)


def test_encode_png_accepts_non_contiguous_views() -> None:
    rgba = np.random.default_rng(2).integers(0, 256, (9, 11, 4), dtype=np.uint8)
    with Image.open(io.BytesIO(encode_png(rgba[..., :3]))) as decoded:
        assert np.array_equal(np.asarray(decoded), rgba[..., :3])


def test_save_grid_png_creates_parent_and_rejects_bad_input(tmp_path: Path) -> None:
    image = np.zeros((5, 6, 3), dtype=np.uint8)
    path = save_grid_png(image, tmp_path / "a" / "b.png")
    assert path.exists()
    with pytest.raises(ValueError, match=r"bad\.png.*uint8"):
        save_grid_png(np.zeros((5, 6, 3), dtype=np.float64), tmp_path / "bad.png")
    assert not (tmp_path / "bad.png").exists()
