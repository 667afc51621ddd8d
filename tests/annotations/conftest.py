"""Fixtures: a tiny dataset folder ingested into a real store."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from store import Store
from tests.annotations.curation_factory import Dataset, make_dataset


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
