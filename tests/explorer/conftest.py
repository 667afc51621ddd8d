"""Fixtures of the explorer tests: one tiny generated dataset per session, copied per test module."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def generated_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real dataset (pybullet): pick_and_lift, seed 0, nominal + translation_x + grasp, 96 px images."""
    from failgen_core.generation import GenerationOptions, run_generation

    root = tmp_path_factory.mktemp("explorer_ds") / "ds"
    run = run_generation(GenerationOptions(root=root, tasks=("pick_and_lift",), seeds=1,
                                           types=("translation_x", "grasp"), image_size=96, workers=1))
    assert run.kept >= 2, run.line()
    return root


@pytest.fixture(scope="session")
def multi_task_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real dataset of three tasks with different bodies and keyframe counts (pick_and_lift,
    stack_two_blocks, open_drawer), seed 0, nominal + translation_x, 64 px images, ingested."""
    from failgen_core.generation import GenerationOptions, run_generation
    from store import Store

    root = tmp_path_factory.mktemp("explorer_tasks") / "ds"
    run = run_generation(GenerationOptions(root=root, tasks=("pick_and_lift", "stack_two_blocks", "open_drawer"),
                                           seeds=1, types=("translation_x",), image_size=64, workers=1))
    assert run.kept >= 4, run.line()
    with Store.open(root / "store.duckdb", root=root) as st:
        st.ingest()
    return root


@pytest.fixture(scope="module")
def multi_task_store(multi_task_root: Path) -> Iterator:
    """The three-task store, opened once per test module (the tests here only read it)."""
    from store import Store

    with Store.open(multi_task_root / "store.duckdb", root=multi_task_root, create=False) as st:
        yield st


@pytest.fixture
def dataset_copy(generated_root: Path, tmp_path: Path) -> Path:
    """A private copy of the generated dataset (tests write labels into its store)."""
    root = tmp_path / "ds"
    shutil.copytree(generated_root, root, ignore=shutil.ignore_patterns("store.duckdb*"))
    return root


@pytest.fixture
def store(dataset_copy: Path) -> Iterator:
    """An ingested store over the private copy."""
    from store import Store

    with Store.open(dataset_copy / "store.duckdb", root=dataset_copy) as st:
        st.ingest()
        yield st


@pytest.fixture
def server() -> Iterator:
    """A real viser server on a free loopback port."""
    import viser

    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield srv
    srv.stop()
