"""What the store's collaborators need from it: a small typed protocol instead of ``store: Any``.

``annotations`` (corrections, checks, splits, exports) and :mod:`store.ingest` are typed against
:class:`StoreLike`, so they depend on these few members only (and :mod:`store.ingest` needs no
import of :mod:`store.store`: no import cycle).
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from pathlib import Path
from typing import Protocol, runtime_checkable

import duckdb


@runtime_checkable
class StoreLike(Protocol):
    """An open store: a dataset root, per-request cursors, transactions, path checks and the revision."""

    @property
    def root(self) -> Path:
        """The dataset root folder (absolute)."""
        ...

    @property
    def path(self) -> Path:
        """The store file."""
        ...

    def cursor(self) -> AbstractContextManager[duckdb.DuckDBPyConnection]:
        """A fresh cursor for one request, held under the store's lock."""
        ...

    def transaction(self) -> AbstractContextManager[duckdb.DuckDBPyConnection]:
        """A cursor inside BEGIN, committed on normal exit and rolled back on an exception."""
        ...

    def checkpoint(self, *, attempts: int = 20, wait_s: float = 0.05) -> bool:
        """Fold the WAL into the database file; whether it ran."""
        ...

    def revision(self) -> int:
        """The store's annotation revision (largest event id, 0 when none)."""
        ...

    def resolve_path(self, rel: str) -> Path:
        """A dataset-relative path resolved inside the root (raises PathEscapeError otherwise)."""
        ...
