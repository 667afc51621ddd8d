"""Fixtures of the evaluation tests: a tiny ingested dataset with real grid PNGs and a split."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from annotations.splits import create_split
from failgen_core.grid import save_grid_png
from store import Store
from store.synthetic import write_synthetic_dataset_json, write_synthetic_shard

CELL = 16  # grid cell size in pixels
GAP = 2


def _class_colour(label: str, failure_type: str, first: bool) -> tuple[int, int, int]:
    if label == "yes":
        return (40, 200, 40)
    if not first:
        return (200, 40, 40)
    return (40, 40 + 15 * (hash_type(failure_type) % 12), 220)


def hash_type(failure_type: str) -> int:
    """A stable small integer per failure type (for grid colours)."""
    return sum(map(ord, failure_type))


def write_grids(st: Store) -> int:
    """Paint a 3 x (K+1) grid per QA pair whose result cell's colour encodes its class."""
    rows = st.sql(
        "SELECT q.grid_path, q.subtask, q.label, q.failure_type, e.failed_subtask, e.num_keyframes "
        "FROM qa q JOIN episode e USING (episode_id)"
    ).rows
    for grid_path, k, label, ftype, failed, num_k in rows:
        cols = int(num_k) + 1
        grid = np.full((3 * CELL + 2 * GAP, cols * CELL + (cols - 1) * GAP, 3), 255, dtype=np.uint8)
        colour = _class_colour(label, ftype, failed is not None and k == failed)
        for r in range(3):
            for f in range(k + 2):
                y, x = r * (CELL + GAP), f * (CELL + GAP)
                grid[y : y + CELL, x : x + CELL] = colour if f == k + 1 else (120, 120, 120)
        save_grid_png(grid, st.resolve_path(grid_path))
    return len(rows)


def build_eval_root(root: Path) -> Path:
    """Write, ingest and split a tiny dataset at ``root`` (2 shards, 48 episodes, 192 QA pairs); store closed."""
    write_synthetic_dataset_json(root)
    for i in range(2):
        write_synthetic_shard(root, f"shard-{i:03d}", n_episodes=24, seed=i)
    with Store.open(root / "store.duckdb") as st:
        assert st.ingest().ok
        write_grids(st)
        create_split(st, "ev", heldout_tasks=["pick_cube", "open_drawer"], val_percent=0)
    return root


@pytest.fixture
def eval_root(tmp_path: Path) -> Path:
    """A closed dataset folder with its store (see :func:`build_eval_root`)."""
    return build_eval_root(tmp_path / "ds")


@pytest.fixture
def eval_store(eval_root: Path) -> Iterator[Store]:
    """An open store over :func:`build_eval_root`'s dataset (split 'ev': train and test parts)."""
    with Store.open(eval_root / "store.duckdb") as st:
        yield st
