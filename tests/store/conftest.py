"""Fixtures of the store tests: tiny dataset folders of synthetic shards in tmp_path."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from store import Store
from store.synthetic import write_synthetic_dataset_json, write_synthetic_shard

MakeRoot = Callable[..., Path]


@pytest.fixture
def make_root(tmp_path: Path) -> MakeRoot:
    """Factory: ``make_root(shards=3, episodes=20)`` writes a dataset folder and returns its path."""
    counter = iter(range(1000))

    def make(shards: int = 3, episodes: int = 20, name: str | None = None) -> Path:
        root = tmp_path / (name or f"ds{next(counter)}")
        write_synthetic_dataset_json(root)
        for i in range(shards):
            write_synthetic_shard(root, f"shard-{i:03d}", n_episodes=episodes, seed=i)
        return root

    return make


@pytest.fixture
def ingested(make_root: MakeRoot) -> Iterator[Store]:
    """An open store over 3 shards x 20 episodes x 4 QA pairs (240 QA rows)."""
    root = make_root()
    with Store.open(root / "store.duckdb") as st:
        report = st.ingest()
        assert report.ok and report.rows == 240
        yield st


def put_label(cur: object, qa_id: str, *, label: str | None, failure_type: str | None, explanation: str | None,
              status: str, revision: int, updated_by: str = "tester") -> None:
    """Store a current label as given (no event), through store.effective's writer: a test shortcut."""
    from store.effective import set_labels_sql

    source = ("(SELECT ?::VARCHAR AS qa_id, ?::VARCHAR AS label, ?::VARCHAR AS failure_type, "
              "?::VARCHAR AS explanation, ?::VARCHAR AS status, ?::BIGINT AS revision, ?::VARCHAR AS updated_by, "
              "now()::TIMESTAMP AS updated_at)")
    cur.execute(set_labels_sql(source), [qa_id, label, failure_type, explanation, status, revision, updated_by])  # type: ignore[attr-defined]
