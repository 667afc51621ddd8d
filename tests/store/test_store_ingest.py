"""Ingest: idempotent, incremental, shard-atomic; broken shards are reported by path and skipped."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import pyarrow.parquet as pq

from store import Store
from store.synthetic import write_synthetic_shard

MakeRoot = Callable[..., Path]


def _counts(st: Store) -> tuple[int, int, int, int]:
    with st.cursor() as cur:
        row = cur.execute(
            "SELECT (SELECT count(*) FROM episode), (SELECT count(*) FROM keyframe), (SELECT count(*) FROM qa), "
            "(SELECT count(DISTINCT qa_id) FROM qa)"
        ).fetchone()
    assert row is not None
    return row


def test_ingest_twice_adds_no_duplicates(make_root: MakeRoot) -> None:
    root = make_root(shards=3, episodes=10)
    with Store.open(root / "store.duckdb") as st:
        first = st.ingest()
        assert [s.shard_id for s in first.ingested] == ["shard-000", "shard-001", "shard-002"]
        assert first.rows == 120 and first.ok
        second = st.ingest()
        assert second.ingested == [] and second.skipped == ["shard-000", "shard-001", "shard-002"]
        assert _counts(st) == (30, 120, 120, 120)
    with Store.open(root / "store.duckdb") as st:  # and across processes' lifetimes
        assert st.ingest().rows == 0
        assert _counts(st) == (30, 120, 120, 120)


def test_ingest_is_incremental(make_root: MakeRoot) -> None:
    root = make_root(shards=1, episodes=10)
    with Store.open(root / "store.duckdb") as st:
        assert st.ingest().rows == 40
        write_synthetic_shard(root, "shard-new", n_episodes=5, seed=99)
        report = st.ingest()
        assert [s.shard_id for s in report.ingested] == ["shard-new"] and report.rows == 20
        assert report.skipped == ["shard-000"]
        assert _counts(st)[2] == 60


def test_truncated_shard_is_skipped_and_named(make_root: MakeRoot) -> None:
    root = make_root(shards=3, episodes=10)
    bad = root / "shards" / "shard-001" / "qa.parquet"
    bad.write_bytes(bad.read_bytes()[: bad.stat().st_size // 2])
    with Store.open(root / "store.duckdb") as st:
        report = st.ingest()
        assert [s.shard_id for s in report.ingested] == ["shard-000", "shard-002"]
        assert len(report.failed) == 1
        assert report.failed[0].path == str(root / "shards" / "shard-001")
        assert str(bad) in report.failed[0].error
        assert _counts(st) == (20, 80, 80, 80)  # nothing of the broken shard was written
        assert not report.ok and "1 failed" in report.summary()
        # Once repaired, the shard ingests on the next run.
        write_synthetic_shard(root, "shard-001", n_episodes=10, seed=1)
        assert [s.shard_id for s in st.ingest().ingested] == ["shard-001"]
        assert _counts(st) == (30, 120, 120, 120)


def test_corrupt_data_pages_roll_the_shard_back(make_root: MakeRoot) -> None:
    root = make_root(shards=2, episodes=10)
    path = root / "shards" / "shard-000" / "keyframes.parquet"
    data = bytearray(path.read_bytes())
    for i in range(8, len(data) // 2):  # garble the column chunks, keep the footer
        data[i] = (data[i] * 7 + 13) % 256
    path.write_bytes(bytes(data))
    with Store.open(root / "store.duckdb") as st:
        report = st.ingest()
        assert [f.path for f in report.failed] == [str(root / "shards" / "shard-000")]
        assert [s.shard_id for s in report.ingested] == ["shard-001"]
        assert _counts(st) == (10, 40, 40, 40)  # the episodes inserted before the failure were rolled back


def test_missing_column_and_missing_file_are_reported(make_root: MakeRoot) -> None:
    root = make_root(shards=3, episodes=4)
    qa = root / "shards" / "shard-000" / "qa.parquet"
    pq.write_table(pq.read_table(qa).drop(["explanation"]), qa)
    (root / "shards" / "shard-001" / "steps.parquet").unlink()
    with Store.open(root / "store.duckdb") as st:
        report = st.ingest()
    errors = {f.path: f.error for f in report.failed}
    assert "missing columns ['explanation']" in errors[str(root / "shards" / "shard-000")]
    assert "steps.parquet: missing" in errors[str(root / "shards" / "shard-001")]
    assert [s.shard_id for s in report.ingested] == ["shard-002"]


def test_temp_and_unfinished_shards_are_ignored(make_root: MakeRoot) -> None:
    root = make_root(shards=1, episodes=4)
    shutil.copytree(root / "shards" / "shard-000", root / "shards" / ".tmp-shard-001")
    write_synthetic_shard(root, "shard-002.tmp", n_episodes=3, seed=5)
    write_synthetic_shard(root, "shard-003", n_episodes=3, seed=6)
    (root / "shards" / "shard-003" / "shard.json").unlink()  # not finished
    with Store.open(root / "store.duckdb") as st:
        report = st.ingest()
        assert [s.shard_id for s in report.ingested] == ["shard-000"]
        assert sorted(Path(p).name for p in report.incomplete) == [".tmp-shard-001", "shard-002.tmp", "shard-003"]
        assert report.ok


def test_duplicate_episodes_in_another_shard_fail_that_shard(make_root: MakeRoot) -> None:
    root = make_root(shards=1, episodes=4)
    shutil.copytree(root / "shards" / "shard-000", root / "shards" / "shard-copy")
    with Store.open(root / "store.duckdb") as st:
        report = st.ingest()
        assert [s.shard_id for s in report.ingested] == ["shard-000"]
        assert "already in the store (shard shard-000)" in report.failed[0].error
        assert _counts(st)[0] == 4


def test_recluster_keeps_rows_and_orders_by_qa_id(make_root: MakeRoot) -> None:
    root = make_root(shards=2, episodes=10)
    with Store.open(root / "store.duckdb") as st:
        report = st.ingest(recluster_min_rows=0)
        assert report.reclustered
        with st.cursor() as cur:
            ids = [r[0] for r in cur.execute("SELECT qa_id FROM qa").fetchall()]
            not_null = cur.execute(
                "SELECT is_nullable FROM information_schema.columns WHERE table_name='qa' AND column_name='qa_id'"
            ).fetchone()
        assert ids == sorted(ids) and len(ids) == 80
        assert not_null == ("NO",)  # the rebuilt table kept its constraints
        write_synthetic_shard(root, "shard-x", n_episodes=1, seed=42)
        assert not st.ingest().reclustered  # a small tail stays where it is
        assert _counts(st)[2] == 84


def test_dataset_row_records_root_and_dataset_json(make_root: MakeRoot) -> None:
    root = make_root(shards=1, episodes=2)
    with Store.open(root / "store.duckdb") as st:
        st.ingest()
        with st.cursor() as cur:
            row = cur.execute("SELECT root, dataset_json FROM dataset").fetchall()
    assert len(row) == 1 and row[0][0] == str(root.resolve()) and '"cameras"' in row[0][1]


def test_store_elsewhere_keeps_the_dataset_root(make_root: MakeRoot, tmp_path: Path) -> None:
    root = make_root(shards=1, episodes=2)
    path = tmp_path / "elsewhere" / "index.duckdb"
    path.parent.mkdir()
    with Store.open(path, root=root) as st:
        assert st.ingest().rows == 8
    with Store.open(path) as st:  # the recorded root is used when none is given
        assert st.root == root.resolve()
        assert st.episode_detail(st.page(limit=1).rows[0]["episode_id"]) is not None
