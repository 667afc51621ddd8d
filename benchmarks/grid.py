"""Benchmark of the grid renderer and PNG writer: prints one JSON line per measurement.

Budget (issue 3): <= 20 ms per grid, 3 cameras x 8 frames at 256 px, PNG encoding included.

Frames are real pybullet TinyRenderer images of a Panda over a table with three cubes (the arm
moves between frames), so compression sees what generation sees; ``--synthetic`` uses smooth
numpy images instead (no pybullet needed). Each line names the image size and the measurement;
``ratio_vs_pil`` compares our numpy-filtered PNG encoder with PIL's at the same zlib level.

Run: ``python benchmarks/grid.py [--repeats 5] [--synthetic]``
"""

from __future__ import annotations

import argparse
import io
import json
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from PIL import Image

from failgen_core.grid import encode_png, render_episode_grids, render_grid, save_episode_grids

CAMERAS = ("front", "overhead", "wrist")
NUM_FRAMES = 8  # K = 7 sub-tasks


def pybullet_frames(size: int) -> dict[str, list[np.ndarray]]:
    """Render NUM_FRAMES frames per camera of a simple tabletop scene with the Panda moving."""
    import pybullet as p
    import pybullet_data

    client = p.connect(p.DIRECT)
    try:
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        p.loadURDF("plane.urdf", physicsClientId=client)
        p.loadURDF("table/table.urdf", [0.5, 0, 0], useFixedBase=True, physicsClientId=client)
        robot = p.loadURDF(
            "franka_panda/panda.urdf", [0, 0, 0.625], useFixedBase=True, physicsClientId=client
        )
        for i, rgba in enumerate(([0.9, 0.1, 0.1, 1], [0.1, 0.8, 0.1, 1], [0.1, 0.2, 0.9, 1])):
            cube = p.loadURDF(
                "cube_small.urdf", [0.5 + 0.04 * i, 0.12 * i - 0.12, 0.65], physicsClientId=client
            )
            p.changeVisualShape(cube, -1, rgbaColor=rgba, physicsClientId=client)
        views = {
            "front": ([1.3, 0, 1.2], [0.4, 0, 0.65], [0, 0, 1]),
            "overhead": ([0.45, 0, 1.9], [0.45, 0, 0.62], [1, 0, 0]),
            "wrist": ([0.7, 0.35, 1.0], [0.5, 0, 0.62], [0, 0, 1]),
        }
        projection = p.computeProjectionMatrixFOV(60, 1, 0.01, 5)
        frames: dict[str, list[np.ndarray]] = {c: [] for c in CAMERAS}
        for f in range(NUM_FRAMES):
            for j in range(7):
                p.resetJointState(robot, j, 0.15 * f * (-1) ** j, physicsClientId=client)
            for camera in CAMERAS:
                eye, target, up = views[camera]
                _, _, rgba, _, _ = p.getCameraImage(
                    size,
                    size,
                    p.computeViewMatrix(eye, target, up),
                    projection,
                    renderer=p.ER_TINY_RENDERER,
                    physicsClientId=client,
                )
                frames[camera].append(
                    np.ascontiguousarray(np.asarray(rgba, np.uint8).reshape(size, size, 4)[..., :3])
                )
        return frames
    finally:
        p.disconnect(client)


def synthetic_frames(size: int) -> dict[str, list[np.ndarray]]:
    """Smooth gradients with a moving block: compressible like a rendered scene."""
    y, x = np.mgrid[0:size, 0:size]
    frames: dict[str, list[np.ndarray]] = {c: [] for c in CAMERAS}
    for c_index, camera in enumerate(CAMERAS):
        for f in range(NUM_FRAMES):
            image = np.empty((size, size, 3), dtype=np.uint8)
            image[..., 0] = x * 200 // size
            image[..., 1] = y * 200 // size
            image[..., 2] = 60 + 40 * c_index
            s = size // 8
            image[s * 3 : s * 4, s * (1 + f % 6) : s * (2 + f % 6)] = (200, 30, 30)
            frames[camera].append(image)
    return frames


def best_ms(fn: Callable[[], object], repeats: int) -> float:
    """Best of ``repeats`` timings in milliseconds (the least disturbed by other processes)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times) * 1000


def pil_png(image: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG", compress_level=1)
    return buffer.getvalue()


def emit(**fields: object) -> None:
    print(json.dumps(fields), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--synthetic", action="store_true", help="numpy images instead of pybullet renders")
    args = parser.parse_args()
    source = "synthetic" if args.synthetic else "pybullet"
    grids_per_episode = NUM_FRAMES - 1
    for size in (128, 256):
        frames = synthetic_frames(size) if args.synthetic else pybullet_frames(size)
        common = {"size_px": size, "cameras": len(CAMERAS), "frames": NUM_FRAMES, "source": source}
        kw = {"camera_order": CAMERAS, "num_frames": NUM_FRAMES}

        ms = best_ms(lambda: render_grid(frames, subtask=grids_per_episode - 1, **kw), args.repeats)  # noqa: B023
        emit(name="render_grid_full_ms", value=round(ms, 3), **common)

        ms = best_ms(lambda: render_episode_grids(frames, **kw), args.repeats) / grids_per_episode  # noqa: B023
        emit(name="render_episode_grids_ms_per_grid", value=round(ms, 3), **common)

        full = render_grid(frames, subtask=grids_per_episode - 1, **kw)
        ours = best_ms(lambda: encode_png(full), args.repeats)  # noqa: B023
        pil = best_ms(lambda: pil_png(full), args.repeats)  # noqa: B023
        emit(
            name="png_encode_full_grid_ms",
            value=round(ours, 3),
            pil_ms=round(pil, 3),
            ratio_vs_pil=round(ours / pil, 3),
            bytes=len(encode_png(full)),
            pil_bytes=len(pil_png(full)),
            **common,
        )

        with tempfile.TemporaryDirectory() as tmp:
            ms = best_ms(lambda: save_episode_grids(frames, out_dir=Path(tmp), **kw), args.repeats)  # noqa: B023
            sizes = [p.stat().st_size for p in Path(tmp).glob("*.png")]
        emit(
            name="save_episode_grids_ms_per_grid",
            value=round(ms / grids_per_episode, 3),
            budget_ms=20,
            mean_png_bytes=int(np.mean(sizes)),
            **common,
        )


if __name__ == "__main__":
    main()
