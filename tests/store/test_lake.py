"""The Parquet lake: plain DuckDB and pyarrow read back the store's counts; atomic, refuses bad outputs."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import duckdb
import pyarrow.dataset as pads
import pytest

from annotations import corrections, splits
from store import Store
from store.lake import LakeError, LakeExistsError, write_lake
from tests.annotations.curation_factory import Dataset, make_dataset

# lake table -> the store query whose count it must match
STORE_COUNTS = {
    "episodes": "SELECT count(*) FROM episode",
    "keyframes": "SELECT count(*) FROM keyframe",
    "qa": "SELECT count(*) FROM qa",
    "current_labels": "SELECT count(*) FROM current_label",
    "annotation_events": "SELECT count(*) FROM annotation_event",
    "predictions": "SELECT count(*) FROM prediction",
    "prediction_runs": "SELECT count(*) FROM prediction_run",
    "split_assignments": "SELECT count(*) FROM split_assignment",
    "splits": "SELECT count(*) FROM split",
}
PARTITIONED = {"episodes", "keyframes", "qa", "current_labels", "annotation_events", "predictions", "split_assignments"}


@pytest.fixture
def curated(tmp_path: Path) -> Iterator[tuple[Dataset, Store]]:
    """The curation dataset with two label edits, an accept, a split and a prediction run."""
    data = make_dataset(tmp_path / "data")
    with Store.open(data.root / "store.duckdb", root=data.root) as st:
        assert st.ingest().ok
        qa = sorted(data.qa, key=lambda r: r.qa_id)
        corrections.edit(st, qa[0].qa_id, author="t", base_revision=0, label="no" if qa[0].label == "yes" else "yes")
        corrections.edit(st, qa[1].qa_id, author="t", base_revision=0, explanation="fixed text")
        corrections.accept(st, qa[2].qa_id, author="t", base_revision=0)
        splits.create_split(st, "main", heldout_tasks=["open_drawer"], val_percent=30, seed=0)
        with st.transaction() as cur:
            cur.execute("INSERT INTO prediction_run (run_id, name, model, created_at, settings) "
                        "VALUES ('run1', 'base', 'tiny', now(), '{}')")
            cur.executemany("INSERT INTO prediction (run_id, qa_id, text, label, correct) "
                            "VALUES ('run1', ?, 'Yes.', 'yes', ?)",
                            [(r.qa_id, r.label == "yes") for r in qa[:10]])
        yield data, st


def _store_counts(st: Store) -> dict[str, int]:
    with st.cursor() as cur:
        return {name: cur.execute(sql).fetchone()[0] for name, sql in STORE_COUNTS.items()}


def test_duckdb_and_pyarrow_read_the_store_counts(curated: tuple[Dataset, Store], tmp_path: Path) -> None:
    data, st = curated
    out = tmp_path / "lake"
    result = write_lake(st, out)
    expected = _store_counts(st)
    assert {k: v for k, v in result.counts.items() if k in expected} == expected
    assert set(result.absent) <= {"prediction_scores"}  # a table of the evaluation schema, where present
    assert expected["annotation_events"] == 3 and expected["predictions"] == 10 and expected["split_assignments"] > 0
    with st.cursor() as cur:
        per_task = dict(cur.execute("SELECT task, count(*) FROM qa GROUP BY task").fetchall())

    con = duckdb.connect()  # plain DuckDB, no FailAtlas code
    for name, n in expected.items():
        glob = str(out / name / "**" / "*.parquet")
        hive = ", hive_partitioning = true" if name in PARTITIONED else ""
        assert con.execute(f"SELECT count(*) FROM read_parquet('{glob}'{hive})").fetchone()[0] == n, name
    lake_per_task = dict(con.execute(
        f"SELECT task, count(*) FROM read_parquet('{out}/qa/**/*.parquet', hive_partitioning = true) GROUP BY task"
    ).fetchall())
    assert lake_per_task == per_task
    assert sorted(p.name for p in (out / "qa").iterdir()) == sorted(f"task={t}" for t in per_task)
    # a partition-pruned query reads only its folder and agrees with the store
    drawer = con.execute(f"SELECT count(*) FROM read_parquet('{out}/qa/*/*.parquet', hive_partitioning = true) "
                         "WHERE task = 'open_drawer'").fetchone()[0]
    assert drawer == per_task["open_drawer"]

    for name, n in expected.items():  # plain pyarrow, hive partitioning
        ds = pads.dataset(out / name, format="parquet", partitioning="hive" if name in PARTITIONED else None)
        table = ds.to_table()
        assert table.num_rows == n, name
        if name in PARTITIONED:
            assert "task" in table.column_names
    labels = pads.dataset(out / "current_labels", format="parquet", partitioning="hive").to_table().to_pylist()
    assert {r["status"] for r in labels} >= {"corrected", "accepted"}
    manifest = json.loads((out / "lake.json").read_text())
    assert manifest["tables"]["qa"]["rows"] == expected["qa"] and manifest["store_revision"] == 3


def test_lake_refuses_outputs_inside_the_root_or_foreign_and_replaces_only_with_force(
    curated: tuple[Dataset, Store], tmp_path: Path
) -> None:
    data, st = curated
    with pytest.raises(LakeError, match="inside the dataset root"):
        write_lake(st, data.root / "lake")
    assert not (data.root / "lake").exists()
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    with pytest.raises(LakeError, match="holds no FailAtlas lake"):
        write_lake(st, foreign)
    assert (foreign / "notes.txt").read_text() == "keep me"
    out = tmp_path / "lake"
    write_lake(st, out)
    with pytest.raises(LakeExistsError):
        write_lake(st, out)
    write_lake(st, out, force=True)
    assert (out / "lake.json").is_file()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".lake.")]  # no temporary left


def test_cli_lake_writes_and_refuses(curated: tuple[Dataset, Store], tmp_path: Path) -> None:
    data, st = curated
    st.close()  # the CLI opens the store as its owner
    out = tmp_path / "cli-lake"

    def lake(*extra: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "explorer", "lake", str(data.root), *extra],
                              capture_output=True, text=True, timeout=120)

    proc = lake("--out", str(out), "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["counts"]["qa"] == len(data.qa)
    proc = lake("--out", str(out))
    assert proc.returncode == 2 and "pass --force" in proc.stderr
    proc = lake("--out", str(data.root / "exports" / "lake"))
    assert proc.returncode == 2 and "inside the dataset root" in proc.stderr


def test_empty_store_gives_readable_empty_tables(tmp_path: Path) -> None:
    root = tmp_path / "empty"
    root.mkdir()
    with Store.open(root / "store.duckdb", root=root) as st:
        result = write_lake(st, tmp_path / "lake")
    assert set(result.counts.values()) == {0}
    con = duckdb.connect()
    n = con.execute(f"SELECT count(*) FROM read_parquet('{tmp_path}/lake/qa/**/*.parquet', hive_partitioning = true)")
    assert n.fetchone()[0] == 0
