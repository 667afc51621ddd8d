"""Errors raised by the store; each message names the file or path it is about."""

from __future__ import annotations

from failgen_core.errors import FailAtlasError


class StoreError(FailAtlasError):
    """Base class of the store's errors (all are user-facing: print the message, no traceback)."""


class StoreLockedError(StoreError):
    """The store is owned by another process (or another open Store in this process).

    Attributes:
        path: the store file.
        pid: the owner's process id, or ``None`` when the lock file could not be read.
        command: the owner's command line, or ``None``.
    """

    def __init__(self, message: str, *, path: str, pid: int | None, command: str | None) -> None:
        super().__init__(message)
        self.path = path
        self.pid = pid
        self.command = command


class StoreVersionError(StoreError):
    """The store was written by a newer FailAtlas (its schema version is unknown here)."""


class StoreNotFoundError(StoreError):
    """The store file does not exist (and the caller asked not to create it)."""


class PathEscapeError(StoreError, ValueError):
    """A dataset-relative path is absolute or resolves outside the dataset root."""


class ReadOnlyQueryError(StoreError, ValueError):
    """A query given to :meth:`store.Store.sql` is not a single read-only statement."""


class FilterError(StoreError, ValueError):
    """A :class:`store.QAFilter` (or item selection) whose fields do not fit together."""
