"""The SQL console's guard: a query may read the store, and files inside the dataset root; nothing else.

:meth:`store.Store.sql` runs a query only after :func:`check_query` accepted it:

1. Exactly one statement, of DuckDB's SELECT kind (``SELECT``, ``WITH``, ``FROM``, ``DESCRIBE``,
   ``SHOW``, ``SUMMARIZE``), or ``EXPLAIN [ANALYZE]`` of one. Everything else (``COPY``,
   ``ATTACH``, ``INSTALL`` / ``LOAD``, ``SET``, ``PRAGMA``, ``CHECKPOINT``, DDL and DML, several
   statements, ``EXPLAIN`` of anything but a SELECT) is refused before it reaches the engine.
2. The parsed statement (DuckDB's own parser, ``json_serialize_sql``) is walked:

   * a table function must be on :data:`READ_FUNCTIONS` (file readers: their file arguments
     are checked, see below) or :data:`SAFE_TABLE_FUNCTIONS` (generators and catalog listings).
     Functions that run SQL text (``query``, ``query_table``), write (``checkpoint``, logging and
     profiling switches), or scan process memory (``arrow_scan``, ``pandas_scan``) are refused;
   * a table reference that is neither a table / view of the store or catalog nor a CTE is a file
     read (DuckDB's replacement scan: ``FROM 'x.csv'``) and is checked as a file argument.
3. A file argument must be a string literal (or a list of them): no expressions, no parameters.
   No URLs, no ``..``; the path (relative paths resolve from the process's working folder, as
   DuckDB does) must resolve inside the dataset root, and a glob must match only files whose
   real path is inside it.
4. The query runs in a ``READ ONLY`` transaction that is rolled back.

What this cannot promise: a file that changes between the check and the read (a symbolic link
swapped in the dataset root in that window) is read as it is then.
"""

from __future__ import annotations

import glob
import json
import os
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import duckdb

from store.errors import ReadOnlyQueryError

# Table functions that read files; their first argument is checked as file path(s).
READ_FUNCTIONS = frozenset({
    "read_parquet", "parquet_scan", "read_csv", "read_csv_auto", "read_json", "read_json_auto",
    "read_json_objects", "read_json_objects_auto", "read_ndjson", "read_ndjson_auto", "read_ndjson_objects",
    "read_text", "read_blob", "glob", "parquet_metadata", "parquet_schema", "parquet_file_metadata",
    "parquet_kv_metadata", "parquet_full_metadata", "parquet_bloom_probe", "parquet_page_index", "sniff_csv",
})
# Table functions that read no file and change nothing.
SAFE_TABLE_FUNCTIONS = frozenset({
    "range", "generate_series", "unnest", "repeat", "repeat_row", "json_each", "json_tree", "summary",
    "duckdb_columns", "duckdb_constraints", "duckdb_databases", "duckdb_dependencies", "duckdb_functions",
    "duckdb_indexes", "duckdb_keywords", "duckdb_schemas", "duckdb_sequences", "duckdb_settings",
    "duckdb_tables", "duckdb_types", "duckdb_views", "duckdb_optimizers", "duckdb_memory",
    "pragma_table_info", "pragma_show", "pragma_storage_info", "pragma_database_size", "pragma_version",
    "pragma_platform", "pragma_collations", "pragma_metadata_info", "icu_calendar_names", "pg_timezone_names",
    "test_all_types",
})
_EXPLAIN = re.compile(r"^\s*explain(?:\s+analyze)?\s+(?P<inner>.+)$", re.IGNORECASE | re.DOTALL)
_GLOB_CHARS = re.compile(r"[*?\[]")


def _refuse(message: str) -> ReadOnlyQueryError:
    return ReadOnlyQueryError(f"refused by the read-only SQL console: {message}")


def _statement(query: str) -> tuple[str, str]:
    """(kind, SELECT text to analyse): one SELECT, or EXPLAIN [ANALYZE] of one."""
    statements = duckdb.extract_statements(query)  # a syntax error raises duckdb.ParserException
    if len(statements) != 1:
        raise _refuse(f"expected exactly one SQL statement, got {len(statements)}")
    kind = statements[0].type
    if kind == duckdb.StatementType.SELECT:
        return "select", query
    if kind == duckdb.StatementType.EXPLAIN:
        match = _EXPLAIN.match(query)
        inner = match.group("inner") if match else ""
        try:
            inner_statements = duckdb.extract_statements(inner) if inner else []
        except duckdb.Error:
            inner_statements = []
        if len(inner_statements) == 1 and inner_statements[0].type == duckdb.StatementType.SELECT:
            return "explain", inner
        raise _refuse("EXPLAIN is allowed only as EXPLAIN [ANALYZE] SELECT ...")
    raise _refuse(f"only read-only queries are allowed (SELECT, WITH, FROM, DESCRIBE, SHOW, SUMMARIZE, "
                  f"EXPLAIN SELECT); got {kind.name}")


def _walk(node: Any) -> Iterator[dict[str, Any]]:
    if isinstance(node, dict):
        yield node
        for value in node.values():
            yield from _walk(value)
    elif isinstance(node, list):
        for value in node:
            yield from _walk(value)


def _literal_paths(expression: dict[str, Any] | None, function: str) -> list[str]:
    """The string literal(s) of a file argument; anything else is refused."""
    if expression is None:
        raise _refuse(f"{function}() needs a file argument")
    if expression.get("class") == "CONSTANT":
        literal = expression.get("literal") or {}
        if literal.get("kind") == "STRING":
            return [str(literal.get("text"))]
    if expression.get("class") == "FUNCTION" and expression.get("function_name") == "list_value":
        return [p for arg in expression.get("arguments") or [] for p in _literal_paths(arg.get("expression"), function)]
    raise _refuse(f"the file argument of {function}() must be a string literal (or a list of them)")


def _inside(path: str, root: Path) -> bool:
    real = os.path.realpath(path)
    base = os.path.realpath(root)
    return real == base or real.startswith(base.rstrip(os.sep) + os.sep)


def check_path(path: str, root: Path) -> None:
    """Refuse a file path (or glob) that is a URL, has ``..``, or resolves outside ``root``."""
    if "://" in path or path.startswith(("s3:", "gs:", "gcs:", "az:", "http:", "https:", "hf:")):
        raise _refuse(f"{path!r}: only local files inside the dataset root {root} can be read")
    if "\x00" in path or ".." in Path(path).parts:
        raise _refuse(f"{path!r}: '..' is not allowed in a file path")
    absolute = os.path.abspath(os.path.expanduser(path))
    if _GLOB_CHARS.search(path):
        prefix = _GLOB_CHARS.split(absolute, maxsplit=1)[0]
        folder = prefix if prefix.endswith(os.sep) else os.path.dirname(prefix)
        if not _inside(folder or os.sep, root):
            raise _refuse(f"{path!r} is outside the dataset root {root}")
        outside = [m for m in glob.glob(absolute, recursive=True) if not _inside(m, root)]
        if outside:
            raise _refuse(f"{path!r} matches {outside[0]}, outside the dataset root {root}")
    elif not _inside(absolute, root):
        raise _refuse(f"{path!r} is outside the dataset root {root}")


def _known_relations(cur: duckdb.DuckDBPyConnection) -> set[str]:
    rows = cur.execute(
        "SELECT lower(table_name) FROM duckdb_tables() UNION SELECT lower(view_name) FROM duckdb_views()"
    ).fetchall()
    return {r[0] for r in rows}


def check_query(cur: duckdb.DuckDBPyConnection, query: str, *, root: Path) -> None:
    """Refuse a query that could write anything or read a file outside ``root`` (see the module doc).

    Args:
        cur: a store cursor (the catalog tells tables from file reads).
        query: the SQL text.
        root: the dataset root: the only folder whose files a query may read.

    Raises:
        ReadOnlyQueryError: the query is refused; the message says why.
    """
    _, select = _statement(query)
    row = cur.execute("SELECT json_serialize_sql(?)", [select]).fetchall()[0][0]
    tree = json.loads(row)
    if tree.get("error"):
        raise _refuse(f"cannot analyse the query: {tree.get('error_message')}")
    nodes = list(_walk(tree.get("statements")))
    ctes = {str(entry.get("key", "")).lower() for n in nodes if isinstance(n.get("cte_map"), dict)
            for entry in n["cte_map"].get("map") or []}
    known: set[str] | None = None
    for node in nodes:
        kind = node.get("type")
        if kind == "TABLE_FUNCTION":
            function = node.get("function") or {}
            name = str(function.get("function_name", "")).lower()
            if name in READ_FUNCTIONS:
                args = [a for a in function.get("arguments") or [] if not a.get("name")]
                first = args[0].get("expression") if args else None
                for path in _literal_paths(first, name):
                    check_path(path, root)
            elif name not in SAFE_TABLE_FUNCTIONS:
                raise _refuse(f"table function {name}() is not allowed")
        elif kind in ("BASE_TABLE", "SHOW_REF"):
            name = str(node.get("table_name") or "")
            if not name or (kind == "SHOW_REF" and node.get("show_type") == "SHOW_SPECIAL"):
                continue
            if known is None:
                known = _known_relations(cur)
            bare = name.strip('"').lower()
            if bare in ctes or bare in known:
                continue
            if any(ch in name for ch in "/.*?[") or name.startswith("~"):
                check_path(name, root)  # a replacement scan: FROM 'file.parquet'
            # else: an unknown table; DuckDB reports it (Python-variable scans are off, see CONNECT_CONFIG)
