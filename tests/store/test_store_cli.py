"""The ``ingest``, ``stats`` and ``sql`` verbs, run through the real CLI entry point."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

from explorer.cli import main

MakeRoot = Callable[..., Path]


def test_ingest_stats_sql(make_root: MakeRoot, capsys: pytest.CaptureFixture[str]) -> None:
    root = make_root(shards=2, episodes=5)
    assert main(["ingest", str(root)]) == 0
    out = capsys.readouterr().out
    assert "ingested 2 shards (40 QA rows" in out and (root / "store.duckdb").is_file()
    assert main(["ingest", str(root)]) == 0
    assert "skipped 2 already ingested" in capsys.readouterr().out

    assert main(["stats", str(root), "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["episodes"] == 10 and stats["qa"] == 40
    assert sum(stats["by_failure_type"].values()) == 40 and sum(stats["by_task"].values()) == 40
    assert stats["by_split"] == {}

    assert main(["sql", str(root), "SELECT count(*) AS n FROM qa", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == [{"n": 40}]
    assert main(["sql", str(root), "SELECT 'a' AS x, NULL AS y"]) == 0
    assert capsys.readouterr().out.splitlines() == ["x\ty", "a\tNULL"]


def test_sql_refuses_writes(make_root: MakeRoot, capsys: pytest.CaptureFixture[str]) -> None:
    root = make_root(shards=1, episodes=2)
    assert main(["ingest", str(root)]) == 0
    capsys.readouterr()
    assert main(["sql", str(root), "DELETE FROM qa"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("failatlas: error: ") and "read-only" in err and "Traceback" not in err
    assert main(["sql", str(root), "SELEC 1"]) == 2
    assert "failatlas: error: query failed" in capsys.readouterr().err
    assert main(["sql", str(root), "SELECT count(*) FROM qa"]) == 0
    assert capsys.readouterr().out.splitlines()[1] == "8"


def test_missing_store_tells_to_ingest(make_root: MakeRoot, capsys: pytest.CaptureFixture[str]) -> None:
    root = make_root(shards=1, episodes=2)
    for verb in (["stats", str(root), "--json"], ["sql", str(root), "SELECT 1"]):
        assert main(verb) == 2
        err = capsys.readouterr().err
        assert f"run `failatlas ingest {root}`" in err and "Traceback" not in err
    assert not (root / "store.duckdb").exists()


def test_failed_shard_exit_code_and_custom_store(
    make_root: MakeRoot, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    root = make_root(shards=2, episodes=3)
    bad = root / "shards" / "shard-001" / "episodes.parquet"
    bad.write_bytes(b"PAR1 not really")
    store = tmp_path / "other.duckdb"
    assert main(["ingest", str(root), "--store", str(store)]) == 1
    captured = capsys.readouterr()
    assert str(bad) in captured.err and "1 failed" in captured.out
    assert main(["stats", str(root), "--store", str(store), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["qa"] == 12
    assert main(["ingest", str(tmp_path / "missing")]) == 2
