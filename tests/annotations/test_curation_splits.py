"""Splits: per (task, seed) group, held-out tasks in test, versioned, and no group crosses parts."""

from __future__ import annotations

import json
import random
from pathlib import Path

import duckdb
import pytest

from annotations.splits import SplitError, assign_part, create_split, get_split, group_key, parse_split_ref
from explorer.cli import main
from failgen_core.dataset.ids import split_bucket
from store import QAFilter, Store
from tests.annotations.curation_factory import make_dataset


def test_sql_bucket_equals_the_python_split_bucket() -> None:
    rng = random.Random(7)
    keys = [f"{rng.choice(['pick', 'stack', 'ünïcode'])}:{rng.randint(-5, 10**9)}" for _ in range(2000)]
    con = duckdb.connect()
    got = con.execute(
        "SELECT k, ('0x' || left(md5(k), 8))::UBIGINT % 100 FROM unnest(?::VARCHAR[]) t(k)", [keys]
    ).fetchall()
    assert {k: int(b) for k, b in got} == {k: split_bucket(k) for k in keys}


@pytest.fixture
def big_store(tmp_path: Path):
    tasks = tuple(f"task_{i}" for i in range(6))
    ds = make_dataset(tmp_path / "big", tasks=tasks, seeds=range(40), failures=("grasp", "slip", "translation_x"),
                      keyframes=2)
    with Store.open(ds.root / "store.duckdb", root=ds.root) as st:
        st.ingest()
        yield st, ds


def _assignment(store: Store, name: str, version: int) -> dict[str, str]:
    with store.cursor() as cur:
        rows = cur.execute("SELECT episode_id, part FROM split_assignment WHERE name = ? AND version = ?",
                           [name, version]).fetchall()
    return dict(rows)


@pytest.mark.parametrize(("val_percent", "seed"), [(10, None), (30, None), (50, 3), (0, None), (100, 11)])
def test_no_group_crosses_splits(big_store, val_percent: int, seed: int | None) -> None:
    store, ds = big_store
    info = create_split(store, "s", heldout_tasks=["task_5"], val_percent=val_percent, seed=seed)
    part_of = _assignment(store, "s", info.version)
    assert set(part_of) == {e.episode_id for e in ds.episodes}  # every episode assigned once
    groups: dict[tuple[str, int], set[str]] = {}
    for e in ds.episodes:
        groups.setdefault((e.task, e.seed), set()).add(part_of[e.episode_id])
        if e.source_episode_id is not None:  # a perturbation shares its nominal's part
            assert part_of[e.episode_id] == part_of[e.source_episode_id]
        expected = assign_part(e.task, e.seed, heldout_tasks=["task_5"], val_percent=val_percent, salt=seed)
        assert part_of[e.episode_id] == expected  # SQL agrees with Python
    assert all(len(parts) == 1 for parts in groups.values())
    test_tasks = {e.task for e in ds.episodes if part_of[e.episode_id] == "test"}
    assert test_tasks == {"task_5"}
    # ... and every held-out episode is in test (not only: test holds only held-out tasks).
    heldout = [e.episode_id for e in ds.episodes if e.task == "task_5"]
    assert heldout and all(part_of[eid] == "test" for eid in heldout)
    val_groups = sum(1 for (t, _), p in groups.items() if t != "task_5" and p == {"val"})
    if val_percent == 0:
        assert val_groups == 0
    elif val_percent == 100:
        assert val_groups == 200
    else:
        assert 0 < val_groups < 200


def test_splits_are_versioned_with_params_and_counts(big_store) -> None:
    store, ds = big_store
    first = create_split(store, "main", heldout_tasks=["task_0"], val_percent=20)
    second = create_split(store, "main", val_percent=20, seed=5)
    assert (first.version, second.version) == (1, 2)
    assert get_split(store, "main").version == 2
    assert get_split(store, "main", 1).params == {"heldout_tasks": ["task_0"], "val_percent": 20, "seed": None,
                                                   "key": "md5(task:seed)"}
    totals = first.totals()
    assert sum(t["episodes"] for t in totals.values()) == len(ds.episodes)
    assert sum(t["qa_pairs"] for t in totals.values()) == len(ds.qa)
    assert totals["test"]["qa_pairs"] == sum(1 for q in ds.qa if q.task == "task_0")
    assert {c.failure_type for c in first.counts} == {"none", "grasp", "slip", "translation_x"}
    # A salt draws another split of the same groups; the same salt draws the same one again.
    assert _assignment(store, "main", 2) != _assignment(store, "main", 1)
    third = create_split(store, "main", val_percent=20, seed=5)
    assert _assignment(store, "main", third.version) == _assignment(store, "main", 2)
    # The store's browse filter sees the split.
    facets = store.facets(QAFilter(split="main"))
    assert sum(facets["split"]["main"].values()) == len(ds.qa)
    assert store.stats()["by_split"]["main"] == facets["split"]["main"]


def test_bad_split_requests_are_refused(big_store) -> None:
    store, _ = big_store
    with pytest.raises(SplitError, match="unknown held-out task.*nope"):
        create_split(store, "x", heldout_tasks=["nope"])
    with pytest.raises(SplitError, match="0 to 100"):
        create_split(store, "x", val_percent=101)
    with pytest.raises(SplitError, match="bad split name"):
        create_split(store, "has space")
    with pytest.raises(SplitError, match="no split named"):
        get_split(store, "never")
    assert parse_split_ref("main@2:val").__dict__ == {"name": "main", "version": 2, "part": "val"}
    with pytest.raises(SplitError, match="unknown split part"):
        parse_split_ref("main:dev")
    assert group_key("t", 3) == "t:3" and group_key("t", 3, salt=9) == "9:t:3"


def test_cli_split(big_store, capsys) -> None:
    store, ds = big_store
    store.close()
    root = str(ds.root)
    assert main(["split", root, "--name", "aha", "--heldout-tasks", "task_1,task_2", "--val-percent", "15",
                 "--seed", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["version"] == 1 and out["params"]["heldout_tasks"] == ["task_1", "task_2"]
    assert out["totals"]["test"]["episodes"] == sum(1 for e in ds.episodes if e.task in ("task_1", "task_2"))
    assert main(["split", root, "--name", "aha"]) == 0
    text = capsys.readouterr().out
    assert "split aha version 2" in text and "QA pairs per failure type" in text
    assert main(["split", root, "--name", "aha", "--heldout-tasks", "zzz"]) == 2
    assert "failatlas: error: unknown held-out task" in capsys.readouterr().err
