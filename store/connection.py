"""The DuckDB connection of a store: its settings, the attached file, and per-request cursors."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import duckdb

STORE_FILENAME = "store.duckdb"

# Extensions are never downloaded: parquet, json and icu are built in (without this, a query that needs a missing extension stalls trying to download it).
# Python variables are never scanned by name (a console query "FROM secrets" must not read one).
# Index scans are off: the optimizer otherwise probes current_label's primary-key index for the
# key range of every joined page window, which made a first page 1.6x slower (benchmarks/store.py);
# the tables it would help are small or clustered by qa_id, whose zonemaps prune row groups.
CONNECT_CONFIG = {"autoinstall_known_extensions": False, "autoload_known_extensions": False,
                  "python_enable_replacements": False, "index_scan_max_count": 0, "index_scan_percentage": 0.0}

# The store file is attached under this name and made every cursor's default database.
DATABASE_ALIAS = "store"

# Rows per row group. DuckDB's default (122,880) makes every keyset page and point lookup
# decompress a large slice of the clustered qa table; 16k rows made pages about 2x faster and
# full-table facets no slower at 1M rows (benchmarks/store.py). ATTACH is the only way to set it.
ROW_GROUP_SIZE = 16_384


def connect(path: Path) -> duckdb.DuckDBPyConnection:
    """An in-memory DuckDB instance with the store file attached as the default database."""
    conn = duckdb.connect(":memory:", config=dict(CONNECT_CONFIG))
    try:
        quoted = str(path).replace("'", "''")
        conn.execute(f"ATTACH '{quoted}' AS {DATABASE_ALIAS} (ROW_GROUP_SIZE {ROW_GROUP_SIZE})")
        conn.execute(f"USE {DATABASE_ALIAS}")
    except BaseException:
        conn.close()
        raise
    return conn


def request_cursor(conn: duckdb.DuckDBPyConnection) -> duckdb.DuckDBPyConnection:
    cur = conn.cursor()
    cur.execute(f"USE {DATABASE_ALIAS}")  # a cursor starts in the in-memory database
    return cur


@dataclass(frozen=True)
class SqlResult:
    """Rows of a read-only query."""

    columns: list[str]
    rows: list[tuple[Any, ...]]

    def dicts(self) -> list[dict[str, Any]]:
        """The rows as dicts keyed by column name."""
        return [dict(zip(self.columns, row, strict=True)) for row in self.rows]


def default_store_path(root: Path) -> Path:
    """The default store file of a dataset root: ``ROOT/store.duckdb``."""
    return Path(root) / STORE_FILENAME
