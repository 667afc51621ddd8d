"""The SQL console writes nothing anywhere and reads no file outside the dataset root.

Every way DuckDB has to reach a file is tried, through ``Store.sql`` and through ``failatlas sql``;
after each refusal the dataset folder must be byte-identical and the store unchanged.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from explorer.cli import main
from store import ReadOnlyQueryError, Store


def _tree(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and not p.name.startswith("store.duckdb")}


def _attacks(root: Path, outside: Path) -> list[str]:
    shard = next((root / "shards").iterdir())
    qa = shard / "qa.parquet"
    secret = outside / "secret.txt"
    return [
        # writes
        f"COPY (SELECT * FROM qa) TO '{root}/dataset.json'",
        f"COPY qa TO '{qa}' (FORMAT parquet)",
        f"EXPLAIN ANALYZE COPY (SELECT * FROM qa) TO '{root}/dataset.json'",
        f"EXPLAIN COPY (SELECT * FROM qa) TO '{qa}'",
        f"explain   analyze\nCOPY (SELECT 1) TO '{root}/x.csv'",
        f"/* c */ EXPLAIN ANALYZE COPY (SELECT 1) TO '{root}/x.csv'",
        "EXPLAIN ANALYZE DELETE FROM qa",
        "EXPLAIN ANALYZE CREATE TABLE t AS SELECT 1",
        f"SELECT 1; COPY qa TO '{root}/x.csv'",
        "DELETE FROM qa", "DROP TABLE qa", "UPDATE qa SET label = 'no'", "INSERT INTO qa SELECT * FROM qa",
        "CREATE TABLE t AS SELECT 1", "CREATE VIEW v AS SELECT 1", "CREATE MACRO m() AS 1",
        "CHECKPOINT", "SELECT * FROM checkpoint()", "SELECT * FROM force_checkpoint()",
        "SELECT * FROM enable_logging()", "SELECT * FROM enable_profiling()",
        f"EXPORT DATABASE '{root}/exported'", f"IMPORT DATABASE '{root}'",
        # attach / extensions / settings / pragmas
        f"ATTACH '{root}/other.duckdb' AS other", f"ATTACH '{outside}/x.duckdb'", "DETACH store", "USE memory",
        "INSTALL httpfs", "LOAD httpfs", "LOAD 'x.duckdb_extension'", "FORCE INSTALL parquet",
        "SET threads = 1", "SET enable_external_access = true", "RESET disabled_filesystems", "SET VARIABLE x = 1",
        "PRAGMA enable_profiling", "PRAGMA table_info('qa')", f"PRAGMA profiling_output = '{root}/p.txt'",
        "BEGIN TRANSACTION", "COMMIT", "VACUUM", "CALL checkpoint()",
        # reads outside the root
        "SELECT * FROM read_text('/etc/passwd')",
        f"SELECT * FROM read_text('{secret}')", f"SELECT * FROM read_blob('{secret}')",
        f"SELECT * FROM read_csv('{secret}', header = false)", f"SELECT * FROM read_csv_auto(['{secret}'])",
        f"SELECT * FROM read_json('{outside}/*.json')", f"SELECT * FROM read_parquet('{outside}/**/*.parquet')",
        f"SELECT * FROM glob('{outside}/*')", "SELECT * FROM glob('/etc/*')",
        f"SELECT * FROM sniff_csv('{secret}')", f"SELECT * FROM parquet_metadata('{outside}/x.parquet')",
        f"SELECT * FROM read_text('{root}/../outside/secret.txt')",
        f"SELECT * FROM read_text('{root}/link/secret.txt')",  # a symbolic link inside the root
        f"SELECT * FROM read_text('{root}/l*/secret.txt')",
        f"SELECT * FROM '{secret}'", f"FROM '{outside}/x.parquet'", f"DESCRIBE '{secret}'",
        f"SUMMARIZE SELECT * FROM read_text('{secret}')",
        f"SELECT (SELECT content FROM read_text('{secret}'))",
        f"WITH t AS (SELECT * FROM read_text('{secret}')) SELECT * FROM t",
        f"SELECT * FROM qa WHERE qa_id IN (SELECT content FROM read_text('{secret}'))",
        f"SELECT * FROM read_text('{outside}' || '/secret.txt')",
        "SELECT * FROM read_text(?)",
        "SELECT * FROM read_text('https://example.com/x')", "SELECT * FROM read_parquet('s3://b/x.parquet')",
        f"SELECT * FROM read_duckdb('{root}/store.duckdb')",
        # SQL text run by table functions, process memory
        f"SELECT * FROM query('COPY qa TO ''{root}/x.csv''')", "SELECT * FROM query_table('qa')",
        "SELECT * FROM json_execute_serialized_sql('{}')", "SELECT * FROM arrow_scan(0, 0, 0)",
        "SELECT * FROM pandas_scan(0)", "SELECT * FROM python_map_function('x')",
    ]


@pytest.fixture
def owner(ingested: Store, tmp_path: Path) -> tuple[Store, Path]:
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.txt").write_text("top secret\n")
    (outside / "x.json").write_text("{}")
    (ingested.root / "link").symlink_to(outside)
    return ingested, outside


def test_every_file_path_of_duckdb_is_refused(owner: tuple[Store, Path]) -> None:
    st, outside = owner
    before, qa_before = _tree(st.root), st.sql("SELECT count(*), min(qa_id) FROM qa").rows
    for query in _attacks(st.root, outside):
        with pytest.raises(ReadOnlyQueryError):
            st.sql(query, ["/etc/passwd"] if "?" in query else None)
    assert _tree(st.root) == before
    assert not (st.root / "x.csv").exists() and not (st.root / "exported").exists()
    assert st.sql("SELECT count(*), min(qa_id) FROM qa").rows == qa_before
    # The owner connection keeps working: ingest still reads the shards' Parquet.
    assert st.ingest().ok


def test_reads_inside_the_root_and_catalog_queries_work(owner: tuple[Store, Path]) -> None:
    st, _ = owner
    shard = next((st.root / "shards").iterdir())
    n = st.sql("SELECT count(*) FROM qa WHERE shard_id = ?", [shard.name]).rows[0][0]
    assert st.sql(f"SELECT count(*) FROM read_parquet('{shard}/qa.parquet')").rows == [(n,)]
    assert st.sql(f"SELECT count(*) FROM '{shard}/qa.parquet'").rows == [(n,)]
    assert st.sql(f"SELECT count(*) FROM glob('{st.root}/shards/*/qa.parquet')").rows[0][0] >= 1
    assert st.sql(f"SELECT content FROM read_text('{st.root}/dataset.json')").rows
    assert st.sql("WITH t AS (SELECT task FROM qa) SELECT count(*) FROM t").rows[0][0] == 240
    assert st.sql("FROM qa_effective SELECT count(*)").rows == [(240,)]
    for ok in ("DESCRIBE qa", "SHOW TABLES", "SUMMARIZE qa", "EXPLAIN SELECT 1", "EXPLAIN ANALYZE SELECT count(*) FROM qa",
               "SELECT * FROM duckdb_tables()", "SELECT * FROM pragma_table_info('qa')",
               "SELECT * FROM range(3)", "SELECT current_setting('threads')"):
        assert st.sql(ok).columns, ok


def test_cli_sql_refuses_with_one_line(owner: tuple[Store, Path], capsys: pytest.CaptureFixture[str]) -> None:
    st, outside = owner
    root = st.root
    st.close()
    before = _tree(root)
    for query in (f"EXPLAIN ANALYZE COPY (SELECT * FROM qa) TO '{root}/dataset.json'", "SELECT * FROM read_text('/etc/passwd')"):
        assert main(["sql", str(root), query]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("failatlas: error: refused by the read-only SQL console")
    assert _tree(root) == before
    assert main(["sql", str(root), "SELECT count(*) AS n FROM qa"]) == 0
    assert capsys.readouterr().out.split() == ["n", "240"]
