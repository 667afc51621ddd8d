"""The stored failure mode (migration 8) agrees with the vocabulary for every failure type."""

from __future__ import annotations

import duckdb

from failgen_core.dataset.vocabulary import FAILURE_MODES, FAILURE_TYPES, NOMINAL, UNKNOWN
from store.effective import failure_mode_case_sql, failure_mode_of


def test_python_and_sql_modes_agree_for_every_type() -> None:
    """failure_mode_of (the save path) and failure_mode_case_sql (bulk writes, migration) give the same mode."""
    conn = duckdb.connect()
    for failure_type in (*FAILURE_TYPES, NOMINAL, UNKNOWN, "not_a_type", None):
        sql = conn.execute(f"SELECT {failure_mode_case_sql('?::VARCHAR')}", [failure_type]).fetchall()[0][0]
        assert sql == failure_mode_of(failure_type)
    assert failure_mode_of("translation_y") == FAILURE_MODES["translation_y"] == "translation"
    assert failure_mode_of(NOMINAL) == NOMINAL and failure_mode_of(None) is None
