"""The store's schema: derived from :mod:`failgen_core.dataset.records` in one place, plus forward migrations.

The ``episode``, ``keyframe`` and ``qa`` tables take their columns from the record dataclasses
(through :func:`failgen_core.dataset.records.arrow_schema` and :func:`duckdb_type`); the store adds a few
columns of its own (:data:`EXTRA_COLUMNS`). Every schema change is a new entry of
:data:`MIGRATIONS`; the ``schema_version`` table records which have run. A store whose version
is newer than :data:`SCHEMA_VERSION` is refused; an older one is migrated forward, one
transaction and one CHECKPOINT per step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import duckdb
import pyarrow as pa

from failgen_core.dataset.records import EpisodeRecord, KeyframeRecord, QARecord, arrow_schema
from failgen_core.dataset.vocabulary import FAILURE_MODES, NOMINAL, UNKNOWN
from store.effective import (
    LABEL_COLUMNS,
    MODE_COLUMN,
    current_label_view_sql,
    failure_mode_case_sql,
    set_labels_sql,
    view_sql,
)
from store.errors import StoreVersionError

# Tables that hold rows of a record type, keyed by table name.
RECORD_TABLES: dict[str, type] = {"episode": EpisodeRecord, "keyframe": KeyframeRecord, "qa": QARecord}

# The shard file each record table is ingested from.
TABLE_FILES: dict[str, str] = {"episode": "episodes.parquet", "keyframe": "keyframes.parquet", "qa": "qa.parquet"}

# Columns the store adds to record tables: (name, DuckDB type); ingest fills them.
# qa.failure_keyframe is denormalised from the episode so that keyframe filters need no join;
# qa.qa_key is an integer image of qa_id (see qa_key_sql) for fast joins and point look-ups;
# the cl_* columns hold the pair's current label (store.effective.LABEL_COLUMNS, migration 7) and
# the mode of its failure type (store.effective.MODE_COLUMN, migration 8).
EXTRA_COLUMNS: dict[str, list[tuple[str, str]]] = {
    "episode": [],
    "keyframe": [],
    "qa": [("failure_keyframe", "BIGINT"), ("qa_key", "UBIGINT"), *((c, t) for c, _, t in LABEL_COLUMNS),
           (MODE_COLUMN, "VARCHAR")],
}
# The extra columns as migration 1 created them (later ones are added by their migrations).
_V1_EXTRA_COLUMNS: dict[str, list[tuple[str, str]]] = {
    "episode": [],
    "keyframe": [],
    "qa": [("failure_keyframe", "BIGINT")],
}


def qa_key_sql(column: str) -> str:
    """SQL for the integer key of a qa_id column.

    A 16-hex-digit id (the generator's format, :func:`failgen_core.dataset.ids.qa_id`) maps exactly to its
    value; any other id to the first 64 bits of its md5. Joins on the key are exact for generator
    ids; for other ids a collision would need two ids with equal 64-bit md5 prefixes.
    """
    return (
        f"coalesce(CASE WHEN length({column}) = 16 THEN TRY_CAST('0x' || {column} AS UBIGINT) END, "
        f"('0x' || left(md5({column}), 16))::UBIGINT)"
    )


_HEX_DIGITS = frozenset("0123456789abcdefABCDEF")


def point_condition(qa_id: str, alias: str = "q") -> tuple[str, list[object]]:
    """A condition selecting one qa row, and its parameters.

    For a generator id (16 hex digits) the condition also names ``qa_key``, whose value is then
    known here exactly (:func:`qa_key_sql`): an integer comparison the scan evaluates first.

    Args:
        qa_id: the pair.
        alias: the alias of ``qa`` in the statement ("" for none).
    """
    prefix = f"{alias}." if alias else ""
    if len(qa_id) == 16 and set(qa_id) <= _HEX_DIGITS:
        return f"{prefix}qa_key = ? AND {prefix}qa_id = ?", [int(qa_id, 16), qa_id]
    return f"{prefix}qa_id = ?", [qa_id]


def duckdb_type(arrow: pa.DataType) -> str:
    """The DuckDB column type of an Arrow type used by the record schemas.

    Args:
        arrow: an Arrow type (string, int16/32/64, float32/64, bool, fixed-size or plain lists).

    Returns:
        A DuckDB type name such as ``VARCHAR``, ``BIGINT`` or ``FLOAT[3]``.

    Raises:
        TypeError: the type has no mapping here.
    """
    if pa.types.is_string(arrow) or pa.types.is_large_string(arrow):
        return "VARCHAR"
    if pa.types.is_boolean(arrow):
        return "BOOLEAN"
    integers = {8: "TINYINT", 16: "SMALLINT", 32: "INTEGER", 64: "BIGINT"}
    if pa.types.is_signed_integer(arrow):
        return integers[arrow.bit_width]
    if pa.types.is_float32(arrow):
        return "FLOAT"
    if pa.types.is_float64(arrow):
        return "DOUBLE"
    if pa.types.is_fixed_size_list(arrow):
        return f"{duckdb_type(arrow.value_type)}[{arrow.list_size}]"
    if pa.types.is_list(arrow):
        return f"{duckdb_type(arrow.value_type)}[]"
    raise TypeError(f"no DuckDB type for Arrow type {arrow}")


@dataclass(frozen=True)
class Column:
    """A column of a store table."""

    name: str  # column name
    sql_type: str  # DuckDB type
    not_null: bool  # NOT NULL constraint
    from_record: bool  # True when the column comes from the record dataclass


def record_columns(table: str, *, extra: dict[str, list[tuple[str, str]]] | None = None) -> list[Column]:
    """The columns of a record table: the record's fields in order, then the store's extras."""
    schema = arrow_schema(RECORD_TABLES[table])
    cols = [Column(f.name, duckdb_type(f.type), not f.nullable, True) for f in schema]
    cols += [Column(name, sql_type, False, False) for name, sql_type in (extra or EXTRA_COLUMNS)[table]]
    return cols


def record_table_ddl(table: str, *, name: str | None = None, extra: dict[str, list[tuple[str, str]]] | None = None) -> str:
    """``CREATE TABLE`` for a record table (optionally under another ``name``)."""
    body = ",\n  ".join(
        f"{c.name} {c.sql_type}{' NOT NULL' if c.not_null else ''}" for c in record_columns(table, extra=extra)
    )
    return f"CREATE TABLE {name or table} (\n  {body}\n)"


_V1_CORE = [
    """CREATE TABLE dataset (
  root VARCHAR NOT NULL,           -- absolute dataset root at the last ingest
  dataset_json VARCHAR,            -- content of dataset.json (JSON text), NULL when absent
  updated_at TIMESTAMP NOT NULL
)""",
    """CREATE TABLE shard (
  shard_id VARCHAR PRIMARY KEY,    -- the shard folder name
  path VARCHAR NOT NULL,           -- relative to the dataset root, e.g. shards/<shard_id>
  ingested_at TIMESTAMP NOT NULL,
  rows BIGINT NOT NULL,            -- QA rows ingested
  episodes BIGINT NOT NULL,
  keyframes BIGINT NOT NULL,
  manifest VARCHAR                 -- content of shard.json (JSON text)
)""",
    # Internal counters of the store (e.g. qa rows appended since the last clustering by qa_id).
    "CREATE TABLE store_state (key VARCHAR PRIMARY KEY, value BIGINT NOT NULL)",
]

_V2_ANNOTATIONS = [
    """CREATE TABLE annotation_event (
  event_id BIGINT PRIMARY KEY,
  qa_id VARCHAR NOT NULL,
  author VARCHAR NOT NULL,
  created_at TIMESTAMP NOT NULL,
  base_revision BIGINT NOT NULL,
  action VARCHAR NOT NULL,         -- 'edit', 'accept', 'reject', 'undo', 'import'
  old_label VARCHAR, new_label VARCHAR,
  old_failure_type VARCHAR, new_failure_type VARCHAR,
  old_explanation VARCHAR, new_explanation VARCHAR,
  old_status VARCHAR, new_status VARCHAR,
  note VARCHAR
)""",
    """CREATE TABLE current_label (
  qa_id VARCHAR PRIMARY KEY,
  label VARCHAR,
  failure_type VARCHAR,
  explanation VARCHAR,
  status VARCHAR NOT NULL,         -- 'unreviewed', 'accepted', 'corrected', 'rejected'
  revision BIGINT NOT NULL,        -- event_id of the last event
  updated_by VARCHAR,
  updated_at TIMESTAMP
)""",
    """CREATE TABLE split (
  name VARCHAR, version INTEGER, created_at TIMESTAMP,
  params VARCHAR,                  -- JSON
  PRIMARY KEY (name, version)
)""",
    """CREATE TABLE split_assignment (
  name VARCHAR, version INTEGER, episode_id VARCHAR,
  part VARCHAR,                    -- 'train', 'val', 'test'
  PRIMARY KEY (name, version, episode_id)
)""",
    "CREATE TABLE finding (check_run BIGINT, rule VARCHAR, qa_id VARCHAR, message VARCHAR, created_at TIMESTAMP)",
    """CREATE TABLE prediction_run (
  run_id VARCHAR PRIMARY KEY, name VARCHAR, model VARCHAR, created_at TIMESTAMP,
  settings VARCHAR                 -- JSON
)""",
    """CREATE TABLE prediction (
  run_id VARCHAR, qa_id VARCHAR, text VARCHAR, label VARCHAR, correct BOOLEAN,
  PRIMARY KEY (run_id, qa_id)
)""",
    """CREATE TABLE metric (
  run_id VARCHAR, metric VARCHAR, scope_kind VARCHAR, scope_value VARCHAR,
  value DOUBLE, settings VARCHAR
)""",
]


def _v1(cur: duckdb.DuckDBPyConnection) -> None:
    """Dataset tables: dataset, shard, store_state, episode, keyframe, qa."""
    for ddl in _V1_CORE:
        cur.execute(ddl)
    for table in RECORD_TABLES:
        cur.execute(record_table_ddl(table, extra=_V1_EXTRA_COLUMNS))


def _v2(cur: duckdb.DuckDBPyConnection) -> None:
    """Curation and evaluation tables: annotations, current labels, splits, findings, predictions, metrics."""
    for ddl in _V2_ANNOTATIONS:
        cur.execute(ddl)


def _v3(cur: duckdb.DuckDBPyConnection) -> None:
    """qa.qa_key: an integer image of qa_id for fast joins of qa with small tables."""
    cur.execute("ALTER TABLE qa ADD COLUMN qa_key UBIGINT")
    cur.execute(f"UPDATE qa SET qa_key = {qa_key_sql('qa_id')}")


def _v4_view_sql() -> str:
    """qa_effective as migration 4 made it (over the current_label table); migration 7 replaces it."""
    modes = " ".join(f"WHEN '{t}' THEN '{m}'" for t, m in {NOMINAL: NOMINAL, **FAILURE_MODES, UNKNOWN: UNKNOWN}.items())
    status = "coalesce(cl.status, 'unreviewed')"
    return f"""CREATE OR REPLACE VIEW qa_effective AS
SELECT q.qa_id, q.episode_id, q.task, q.seed, q.subtask, q.question,
  coalesce(cl.label, q.label) AS label, coalesce(cl.failure_type, q.failure_type) AS failure_type,
  coalesce(cl.explanation, q.explanation) AS explanation,
  {status} AS review_status, coalesce(cl.revision, 0) AS revision, {status} <> 'rejected' AS included,
  CASE WHEN cl.failure_type IS NULL THEN q.failure_mode
  ELSE coalesce(CASE cl.failure_type {modes} END, q.failure_mode) END AS failure_mode,
  q.failure_keyframe, q.grid_path, q.shard_id,
  q.label AS original_label, q.failure_type AS original_failure_type, q.explanation AS original_explanation,
  q.failure_mode AS original_failure_mode,
  cl.updated_by, cl.updated_at
FROM qa q LEFT JOIN current_label cl ON cl.qa_id = q.qa_id"""


def _v4(cur: duckdb.DuckDBPyConnection) -> None:
    """qa_effective: a view of every QA pair with its effective (curated) values and review status."""
    cur.execute(_v4_view_sql())


def _v5_predictions(cur: duckdb.DuckDBPyConnection) -> None:
    """Prediction write side: run predictor spec, parsed failure type, per-item scores, metric counts."""
    cur.execute("ALTER TABLE prediction_run ADD COLUMN predictor VARCHAR")  # e.g. 'jsonl:answers.jsonl'
    cur.execute("ALTER TABLE prediction ADD COLUMN failure_type VARCHAR")  # parsed from text; NULL if none
    cur.execute("ALTER TABLE metric ADD COLUMN n BIGINT")  # items the aggregate is over
    cur.execute(
        "CREATE TABLE prediction_score (run_id VARCHAR, qa_id VARCHAR, metric VARCHAR, value DOUBLE, "
        "PRIMARY KEY (run_id, qa_id, metric))"
    )


# Record columns added after migration 1 created the record tables: (table, column), in record order.
# A store created earlier gets them from _v6; a shard written before they existed is ingested with NULLs.
_V6_COLUMNS: tuple[tuple[str, str], ...] = (
    ("episode", "slip_step"), ("episode", "outcome"), ("keyframe", "expected_pos"), ("keyframe", "expected_quat"),
)
_V9_COLUMNS: tuple[tuple[str, str], ...] = (("qa", "grid_sha256"),)
ADDED_RECORD_COLUMNS: tuple[tuple[str, str], ...] = _V6_COLUMNS + _V9_COLUMNS


def _add_record_columns(cur: duckdb.DuckDBPyConnection, added: tuple[tuple[str, str], ...]) -> None:
    # IF NOT EXISTS: migration 1 creates the record tables from the current records, columns included.
    types = {(t, c.name): c.sql_type for t in RECORD_TABLES for c in record_columns(t)}
    for table, column in added:
        cur.execute(f"ALTER TABLE {table} ADD COLUMN IF NOT EXISTS {column} {types[table, column]}")


def _v6(cur: duckdb.DuckDBPyConnection) -> None:
    """Measured outcomes: episode.slip_step, episode.outcome, keyframe.expected_pos / expected_quat."""
    _add_record_columns(cur, _V6_COLUMNS)


def _v7_labels_in_qa(cur: duckdb.DuckDBPyConnection) -> None:
    """Current labels stored in qa (cl_* columns); current_label becomes a view of them."""
    # The rule and the storage are store.effective's: a change of either needs a new migration
    # that recreates the views (a test compares the stored views with store.effective's SQL).
    for column, _, sql_type in LABEL_COLUMNS:
        cur.execute(f"ALTER TABLE qa ADD COLUMN {column} {sql_type}")
    cur.execute(set_labels_sql("current_label", stored_mode=False))
    cur.execute(view_sql(stored_mode=False))  # no longer reads the current_label table
    cur.execute("DROP TABLE current_label")
    cur.execute(current_label_view_sql())


def _v8_stored_mode(cur: duckdb.DuckDBPyConnection) -> None:
    """qa.cl_failure_mode: the mode of the stored failure type, so that browse queries read it instead of mapping it."""
    cur.execute(f"ALTER TABLE qa ADD COLUMN {MODE_COLUMN} VARCHAR")
    cur.execute(f"UPDATE qa SET {MODE_COLUMN} = {failure_mode_case_sql('cl_failure_type')} "
                "WHERE cl_failure_type IS NOT NULL")
    cur.execute(view_sql())


def _v9_grid_checksums(cur: duckdb.DuckDBPyConnection) -> None:
    """qa.grid_sha256: the checksum of the grid file recorded by its writer (NULL for rows ingested before)."""
    _add_record_columns(cur, _V9_COLUMNS)


_V10_TEAM = [
    # Who may sign in to the explorer: the token itself is never stored, only its SHA-256 (hex).
    """CREATE TABLE users (
  name VARCHAR PRIMARY KEY,
  role VARCHAR NOT NULL,           -- 'viewer', 'annotator', 'reviewer', 'admin'
  token_sha256 VARCHAR NOT NULL UNIQUE,
  created_at TIMESTAMP NOT NULL,
  created_by VARCHAR
)""",
    """CREATE TABLE assignment_batch (
  name VARCHAR PRIMARY KEY,
  where_sql VARCHAR NOT NULL,      -- the filter over qa_effective that chose the pairs
  users VARCHAR NOT NULL,          -- JSON list of the annotators, in the order given
  overlap INTEGER NOT NULL,        -- annotators per pair
  max_pairs BIGINT,                -- --limit (NULL: every matching pair)
  after_event BIGINT NOT NULL,     -- the last annotation event before the batch: later events count for it
  created_at TIMESTAMP NOT NULL,
  created_by VARCHAR
)""",
    """CREATE TABLE assignment (
  batch VARCHAR NOT NULL,
  user_name VARCHAR NOT NULL,
  position INTEGER NOT NULL,       -- order of the pair in the user's queue (0-based)
  qa_id VARCHAR NOT NULL,
  PRIMARY KEY (batch, user_name, qa_id)
)""",
]


def _v10_team(cur: duckdb.DuckDBPyConnection) -> None:
    """Team curation: users (roles, token digests), assignment batches and per-user queues."""
    for ddl in _V10_TEAM:
        cur.execute(ddl)


# Suspect labels (evaluation.suspects): a run per (folds, seed) or name, each pair's combined score,
# rank, per-signal scores and reasons; the embeddings "find similar" searches (grid: the baseline's
# encoder, 64 floats; text: all-MiniLM-L6-v2, 384 floats, one row per distinct explanation).
GRID_EMBEDDING_DIM = 64
TEXT_EMBEDDING_DIM = 384
# A search scans short sketches (the leading principal components of the vectors) for candidates
# and re-ranks those with the full vectors: a fraction of the floats read per row.
GRID_SKETCH_DIM = 16
TEXT_SKETCH_DIM = 32
_V11_SUSPECTS = [
    """CREATE TABLE suspect_run (
  run_id VARCHAR PRIMARY KEY,      -- md5 of the name (store.suspects.suspect_run_id)
  name VARCHAR NOT NULL UNIQUE,
  folds INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  created_at TIMESTAMP NOT NULL,
  pairs BIGINT NOT NULL,           -- QA pairs scored
  seconds DOUBLE,                  -- wall time of the run
  settings VARCHAR                 -- JSON: signal weights, training settings, thresholds
)""",
    """CREATE TABLE suspect_score (
  run_id VARCHAR NOT NULL,
  qa_id VARCHAR NOT NULL,
  rank INTEGER NOT NULL,           -- 1 = most suspect
  score DOUBLE NOT NULL,           -- combined score in [0, 1]
  signals VARCHAR NOT NULL,        -- JSON {signal: score}
  reasons VARCHAR NOT NULL,        -- JSON list of "signal: why"
  PRIMARY KEY (run_id, qa_id)
)""",
    f"""CREATE TABLE grid_embedding (
  qa_id VARCHAR PRIMARY KEY,
  rid BIGINT NOT NULL,             -- the pair's qa rowid when embedded (checked against qa_id on read)
  text_key VARCHAR,                -- md5 of the explanation embedded for this pair (text_embedding)
  question_key VARCHAR,            -- md5 of the question
  vec FLOAT[{GRID_EMBEDDING_DIM}] NOT NULL,
  sketch FLOAT[{GRID_SKETCH_DIM}] NOT NULL
)""",
    # One row per distinct explanation (template answers repeat), with the pairs that carry it.
    f"""CREATE TABLE text_embedding (
  text_key VARCHAR PRIMARY KEY,    -- md5 of the text
  vec FLOAT[{TEXT_EMBEDDING_DIM}] NOT NULL,
  sketch FLOAT[{TEXT_SKETCH_DIM}] NOT NULL,
  qa_ids VARCHAR[] NOT NULL,
  rids BIGINT[] NOT NULL,          -- the pairs' qa rowids
  grid_rows BIGINT[] NOT NULL,     -- the pairs' grid_embedding rowids
  question_keys VARCHAR[] NOT NULL
)""",
    # settings: JSON with the sketch basis (the principal components a query is projected on)
    "CREATE TABLE embedding_info (kind VARCHAR PRIMARY KEY, model VARCHAR, created_at TIMESTAMP, settings VARCHAR)",
]


def _v11_suspects(cur: duckdb.DuckDBPyConnection) -> None:
    """Suspect labels: suspect runs and scores; grid and text embeddings for "find similar"."""
    for ddl in _V11_SUSPECTS:
        cur.execute(ddl)


# MIGRATIONS[i] takes a store from version i to version i + 1.
MIGRATIONS: list[Callable[[duckdb.DuckDBPyConnection], None]] = [
    _v1, _v2, _v3, _v4, _v5_predictions, _v6, _v7_labels_in_qa, _v8_stored_mode, _v9_grid_checksums,
    _v10_team, _v11_suspects,
]
SCHEMA_VERSION = len(MIGRATIONS)


def current_version(cur: duckdb.DuckDBPyConnection) -> int:
    """The schema version recorded in a store (0 for a new, empty database)."""
    exists = cur.execute(
        "SELECT count(*) FROM duckdb_tables() WHERE database_name = current_database() "
        "AND schema_name = 'main' AND table_name = 'schema_version'"
    ).fetchone()
    if not exists or not exists[0]:
        return 0
    row = cur.execute("SELECT max(version) FROM schema_version").fetchone()
    return int(row[0]) if row and row[0] is not None else 0


def migrate(cur: duckdb.DuckDBPyConnection, *, path: str, target: int = SCHEMA_VERSION) -> int:
    """Bring a store to ``target``: refuse a newer store, run the missing forward migrations.

    Args:
        cur: a cursor (or connection) whose default database is the store.
        path: the store file, for messages.
        target: the version to reach (tests use a lower one to build an old store).

    Returns:
        The version the store had before migrating.

    Raises:
        StoreVersionError: the store's version is newer than this FailAtlas knows.
    """
    found = current_version(cur)
    if found > SCHEMA_VERSION:
        raise StoreVersionError(
            f"store {path} has schema version {found}, written by a newer FailAtlas; this version "
            f"reads schema versions up to {SCHEMA_VERSION}. Upgrade failatlas to open it."
        )
    for version in range(found, target):
        cur.execute("BEGIN TRANSACTION")
        try:
            if version == 0:
                cur.execute(
                    "CREATE TABLE schema_version (version INTEGER PRIMARY KEY, "
                    "applied_at TIMESTAMP NOT NULL, note VARCHAR)"
                )
            step = MIGRATIONS[version]
            step(cur)
            cur.execute(
                "INSERT INTO schema_version VALUES (?, now()::TIMESTAMP, ?)",
                [version + 1, (step.__doc__ or "").strip()],
            )
            cur.execute("COMMIT")
        except BaseException:
            cur.execute("ROLLBACK")
            raise
        cur.execute("CHECKPOINT")
    return found
