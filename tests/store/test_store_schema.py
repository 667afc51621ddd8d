"""The DuckDB schema agrees with failgen_core.dataset.records; versions are refused or migrated."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import duckdb
import pytest

from failgen_core.dataset.records import arrow_schema
from store import SCHEMA_VERSION, QAFilter, Store, StoreVersionError
from store.connection import CONNECT_CONFIG
from store.schema import EXTRA_COLUMNS, RECORD_TABLES, duckdb_type, migrate

MakeRoot = Callable[..., Path]


def _columns(st: Store, table: str) -> list[tuple[str, str, bool]]:
    with st.cursor() as cur:
        rows = cur.execute(
            "SELECT column_name, data_type, is_nullable FROM information_schema.columns "
            "WHERE table_name = ? ORDER BY ordinal_position",
            [table],
        ).fetchall()
    return [(name, sql_type, nullable == "YES") for name, sql_type, nullable in rows]


@pytest.mark.parametrize("table", sorted(RECORD_TABLES))
def test_record_tables_match_records(tmp_path: Path, table: str) -> None:
    with Store.open(tmp_path / "s.duckdb") as st:
        found = _columns(st, table)
    schema = arrow_schema(RECORD_TABLES[table])
    expected = [(f.name, duckdb_type(f.type), f.nullable) for f in schema]
    expected += [(name, sql_type, True) for name, sql_type in EXTRA_COLUMNS[table]]
    assert found == expected


def test_type_mapping_of_vectors() -> None:
    import pyarrow as pa

    assert duckdb_type(pa.list_(pa.float32(), 3)) == "FLOAT[3]"
    assert duckdb_type(pa.list_(pa.float32(), 9)) == "FLOAT[9]"
    assert duckdb_type(pa.int16()) == "SMALLINT"
    assert duckdb_type(pa.string()) == "VARCHAR"


def test_annotation_tables_have_contract_columns(tmp_path: Path) -> None:
    contract = {
        "annotation_event": ["event_id", "qa_id", "author", "created_at", "base_revision", "action", "old_label",
                             "new_label", "old_failure_type", "new_failure_type", "old_explanation",
                             "new_explanation", "old_status", "new_status", "note"],
        "current_label": ["qa_id", "label", "failure_type", "explanation", "status", "revision", "updated_by",
                          "updated_at"],
        "split": ["name", "version", "created_at", "params"],
        "split_assignment": ["name", "version", "episode_id", "part"],
        "finding": ["check_run", "rule", "qa_id", "message", "created_at"],
        "prediction_run": ["run_id", "name", "model", "created_at", "settings"],
        "prediction": ["run_id", "qa_id", "text", "label", "correct"],
        "metric": ["run_id", "metric", "scope_kind", "scope_value", "value", "settings"],
    }
    with Store.open(tmp_path / "s.duckdb") as st:
        for table, cols in contract.items():
            assert [c[0] for c in _columns(st, table)][: len(cols)] == cols, table


def test_future_schema_version_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "s.duckdb"
    with Store.open(path) as st, st.cursor() as cur:
        cur.execute("INSERT INTO schema_version VALUES (?, now()::TIMESTAMP, 'from the future')", [SCHEMA_VERSION + 7])
    with pytest.raises(StoreVersionError) as info:
        Store.open(path)
    message = str(info.value)
    assert "newer FailAtlas" in message and str(SCHEMA_VERSION + 7) in message and str(path) in message
    # The refused open released the lock: the store's owner can still be taken after downgrading the row.
    conn = duckdb.connect(str(path), config=dict(CONNECT_CONFIG))
    conn.execute("DELETE FROM schema_version WHERE version > ?", [SCHEMA_VERSION])
    conn.close()
    with Store.open(path) as st:
        assert st.migrated_from == SCHEMA_VERSION


def test_older_store_is_migrated_and_keeps_its_rows(make_root: MakeRoot) -> None:
    root = make_root(shards=1, episodes=5)
    path = root / "store.duckdb"
    conn = duckdb.connect(str(path), config=dict(CONNECT_CONFIG))
    migrate(conn, path=str(path), target=1)  # a store written before the curation tables existed
    conn.execute("INSERT INTO dataset VALUES (?, NULL, now()::TIMESTAMP)", [str(root)])
    qa_file = str(root / "shards" / "shard-000" / "qa.parquet")
    conn.execute("INSERT INTO qa SELECT *, NULL FROM read_parquet(?)", [qa_file])  # v1 rows, no qa_key yet
    conn.close()
    with Store.open(path) as st:
        assert st.migrated_from == 1
        assert st.info()["schema_version"] == SCHEMA_VERSION
        assert st.revision() == 0  # annotation_event exists now
        with st.cursor() as cur:
            keys = cur.execute("SELECT qa_id, qa_key FROM qa").fetchall()
            cur.execute("DELETE FROM qa")  # make room for a normal ingest of the same shard
        assert len(keys) == 20 and all(key == int(qa_id, 16) for qa_id, key in keys)
        assert st.ingest().rows == 20
        migrated = _columns(st, "qa")
    with Store.open(path) as st:
        assert st.migrated_from == SCHEMA_VERSION and st.stats()["qa"] == 20
        assert st.sql("SELECT count(*), min(review_status) FROM qa_effective").rows == [(20, "unreviewed")]
    with Store.open(root / "fresh.duckdb") as fresh:
        assert _columns(fresh, "qa") == migrated  # a migrated store has the schema of a new one


def test_extensions_are_never_autoinstalled(tmp_path: Path) -> None:
    with Store.open(tmp_path / "s.duckdb") as st, st.cursor() as cur:
        row = cur.execute(
            "SELECT current_setting('autoinstall_known_extensions'), current_setting('autoload_known_extensions')"
        ).fetchone()
    assert row == (False, False)


def test_qa_key_is_exact_for_generator_ids_and_total_for_others() -> None:
    import hashlib

    from failgen_core.dataset.ids import qa_id
    from store.schema import qa_key_sql

    ids = [qa_id("e1", 0), "abc", "ZZZZZZZZZZZZZZZZ", "0123456789abcdef0"]
    conn = duckdb.connect()
    keys = [conn.execute(f"SELECT {qa_key_sql('x')} FROM (SELECT ?::VARCHAR AS x)", [i]).fetchone()[0] for i in ids]  # type: ignore[index]
    assert keys[0] == int(ids[0], 16)
    for text, key in zip(ids[1:], keys[1:], strict=True):
        assert key == int(hashlib.md5(text.encode()).hexdigest()[:16], 16)


def test_a_store_and_shards_from_before_measured_outcomes(make_root: MakeRoot) -> None:
    """A v3 store without the outcome and checksum columns gains them (v6, v9); shards without them ingest with NULLs."""
    import pyarrow.parquet as pq

    from store.schema import ADDED_RECORD_COLUMNS, TABLE_FILES

    root = make_root(shards=1, episodes=5)
    for table, column in ADDED_RECORD_COLUMNS:  # shards written before the columns existed
        path = root / "shards" / "shard-000" / TABLE_FILES[table]
        data = pq.read_table(path)
        pq.write_table(data.drop_columns([column]), path)
    path = root / "store.duckdb"
    conn = duckdb.connect(str(path), config=dict(CONNECT_CONFIG))
    migrate(conn, path=str(path), target=3)
    for table, column in ADDED_RECORD_COLUMNS:
        conn.execute(f"ALTER TABLE {table} DROP COLUMN {column}")
    conn.close()
    with Store.open(path, root=root) as st:
        assert st.migrated_from == 3
        assert st.ingest().ok
        with st.cursor() as cur:
            nulls = cur.execute("SELECT count(*) FROM episode WHERE slip_step IS NULL AND outcome IS NULL").fetchone()
            total = cur.execute("SELECT count(*) FROM episode").fetchone()
        assert nulls == total and total[0] == 5
        names = {c[0] for c in _columns(st, "keyframe")}
        assert st.sql("SELECT count(*), count(grid_sha256) FROM qa").rows == [(20, 0)]
    assert {"expected_pos", "expected_quat"} <= names


def test_store_of_the_previous_version_with_labels_migrates_to_identical_results(make_root: MakeRoot) -> None:
    """A store at migration 6 (current_label a table) keeps every effective value through migrations 7 and 8."""
    from annotations import corrections
    from store.schema import qa_key_sql

    root = make_root(shards=2, episodes=6)
    path = root / "store.duckdb"
    conn = duckdb.connect(str(path), config=dict(CONNECT_CONFIG))
    migrate(conn, path=str(path), target=6)
    conn.execute("INSERT INTO dataset VALUES (?, NULL, now()::TIMESTAMP)", [str(root)])
    for shard in ("shard-000", "shard-001"):  # rows as migration 6's ingest wrote them
        conn.execute("INSERT INTO qa SELECT *, NULL, NULL FROM read_parquet(?)", [str(root / "shards" / shard / "qa.parquet")])
    conn.execute(f"UPDATE qa SET qa_key = {qa_key_sql('qa_id')}")
    ids = [r[0] for r in conn.execute("SELECT qa_id FROM qa ORDER BY qa_id").fetchall()]
    assert len(ids) == 48
    rows = [  # (qa_id, label, failure_type, explanation, status, revision): as migration 6's writers left them
        (ids[0], "no", "slip", "No, it slipped.", "corrected", 3),
        (ids[1], None, None, None, "accepted", 4),  # a partial row: values fall back to the generator's
        (ids[2], "no", "grasp", "No, never closed.", "rejected", 5),
        (ids[3], None, None, None, "unreviewed", 6),  # undone back to unreviewed
        (ids[40], "yes", "none", "Yes.", "corrected", 7),
    ]
    for qa_id, *values in rows:
        conn.execute("INSERT INTO current_label VALUES (?, ?, ?, ?, ?, ?, 'old', now()::TIMESTAMP)", [qa_id, *values])
        conn.execute("INSERT INTO annotation_event (event_id, qa_id, author, created_at, base_revision, action, "
                     "new_label, new_failure_type, new_explanation, new_status) "
                     "VALUES (?, ?, 'old', now()::TIMESTAMP, 0, 'edit', ?, ?, ?, ?)", [values[4], qa_id, *values[:4]])
    view_before = conn.execute("SELECT * FROM qa_effective ORDER BY qa_id").fetchall()
    labels_before = conn.execute("SELECT * FROM current_label ORDER BY qa_id").fetchall()
    conn.close()
    with Store.open(path) as st:
        assert st.migrated_from == 6 and st.info()["schema_version"] == SCHEMA_VERSION == 11
        assert st.sql("SELECT * FROM qa_effective ORDER BY qa_id").rows == view_before
        assert st.sql("SELECT * FROM current_label ORDER BY qa_id").rows == labels_before
        assert st.sql("SELECT count(*) FROM duckdb_tables() WHERE table_name = 'current_label'").rows == [(0,)]
        effective = st.sql("SELECT * FROM qa_effective ORDER BY qa_id").dicts()
        paged = st.page(limit=100).rows
        states = corrections.get_labels(st, ids)
        assert [r["qa_id"] for r in paged] == ids
        for want, got in zip(effective, paged, strict=True):
            assert st.qa(want["qa_id"]) == got
            assert (got["label"], got["failure_type"], got["explanation"], got["failure_mode"], got["review_status"],
                    got["label_revision"]) == (want["label"], want["failure_type"], want["explanation"],
                                               want["failure_mode"], want["review_status"], want["revision"])
            state = states[want["qa_id"]]
            assert (*state.values, state.status, state.revision) == (
                want["label"], want["failure_type"], want["explanation"], want["review_status"], want["revision"])
        assert st.facets()["review_status"] == {"unreviewed": 44, "corrected": 2, "accepted": 1, "rejected": 1}
        # The migrated store keeps working: an edit lands in qa and in the current_label view.
        state = corrections.edit(st, ids[0], author="new", base_revision=3, explanation="No, it slid.")
        assert state.revision == 8
        assert st.sql("SELECT explanation, revision FROM current_label WHERE qa_id = ?", [ids[0]]).rows == [
            ("No, it slid.", 8)]
        # A corrected failure type brings its mode (stored by migration 8's column) to every reader.
        corrections.edit(st, ids[0], author="new", base_revision=8, failure_type="rotation_x")
        assert st.qa(ids[0])["failure_mode"] == "rotation"
        assert st.page(QAFilter(failure_mode="rotation", review_status="corrected")).rows[0]["qa_id"] == ids[0]
        assert st.sql("SELECT failure_mode FROM qa_effective WHERE qa_id = ?", [ids[0]]).rows == [("rotation",)]


def test_point_conditions_find_every_kind_of_id(tmp_path: Path) -> None:
    """The qa_key a point look-up computes in Python for generator ids equals qa_key_sql's; other ids go by qa_id."""
    from store.schema import point_condition, qa_key_sql

    ids = ["0123456789abcdef", "FFFFFFFFFFFFFFFF", "0000000000000000", "0123456789abcdeg", "+123456789abcdef",
           "0x23456789abcdef", "short", "ünïcode-id-16chr", "a" * 40, "1_23456789abcdef", " 123456789abcdef"]
    with Store.open(tmp_path / "s.duckdb") as st, st.cursor() as cur:
        cur.execute("CREATE TEMP TABLE t AS SELECT unnest(?::VARCHAR[]) AS qa_id", [ids])
        cur.execute("ALTER TABLE t ADD COLUMN qa_key UBIGINT")
        cur.execute(f"UPDATE t SET qa_key = {qa_key_sql('qa_id')}")
        for qa_id in ids:
            where, params = point_condition(qa_id, alias="t")
            assert cur.execute(f"SELECT qa_id FROM t WHERE {where}", params).fetchall() == [(qa_id,)], qa_id
