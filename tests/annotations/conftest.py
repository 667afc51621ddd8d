"""Fixtures: a tiny dataset folder ingested into a real store."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

# With tests/conftest.py present, pytest puts tests/ first on sys.path, and the folder tests/store
# (no __init__.py) would be imported as a namespace package in place of the editable `store`
# package. Put the repository root first so the real packages win.
_REPO = str(Path(__file__).resolve().parents[2])
if sys.path[:1] != [_REPO]:
    sys.path.insert(0, _REPO)
if getattr(sys.modules.get("store"), "__file__", "") is None:
    del sys.modules["store"]
from curation_factory import Dataset, make_dataset  # noqa: E402

from store import Store  # noqa: E402


@pytest.fixture
def dataset(tmp_path: Path) -> Dataset:
    """3 tasks x 4 seeds x (nominal + grasp + slip), 3 sub-tasks each: 36 episodes, 108 QA pairs."""
    return make_dataset(tmp_path / "data")


@pytest.fixture
def store(dataset: Dataset) -> Iterator[Store]:
    """The dataset ingested into ROOT/store.duckdb, open as its owner."""
    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as st:
        report = st.ingest()
        assert report.ok and report.rows == len(dataset.qa)
        yield st
