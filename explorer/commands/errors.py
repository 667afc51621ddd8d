"""Shared helpers for CLI verbs: opening a dataset's store, and user-facing errors.

Every verb that reads or writes a store opens it with :func:`open_store`, and reports a problem
by raising a :class:`failgen_core.errors.FailAtlasError` (or returning :func:`fail`): the one
wrapper in :func:`explorer.cli.main` prints it as ``failatlas: error: ...`` and exits with status 2.
"""

from __future__ import annotations

import argparse
import getpass
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from failgen_core.errors import FailAtlasError

if TYPE_CHECKING:
    from store import Store


class UserError(FailAtlasError):
    """An error caused by the user's command line; printed without a traceback."""


def fail(message: str, *, code: int = 2) -> int:
    """Print ``message`` to stderr as ``failatlas: error: ...`` and return ``code``."""
    print(f"failatlas: error: {message}", file=sys.stderr)
    return code


def store_path(root: Path, store: Path | None) -> Path:
    """The store file of a verb: ``--store`` when given, else ``ROOT/store.duckdb``."""
    from store import default_store_path

    return Path(store) if store is not None else default_store_path(root)


def open_store(root: Path, store: Path | None = None, *, create: bool = False) -> Store:
    """Open the store of dataset ``root`` as its single owner (use it as a context manager).

    Args:
        root: the dataset folder.
        store: the store file (``--store``); ``ROOT/store.duckdb`` when None.
        create: make a new store when there is none (``ingest``); else a missing one is an error.

    Raises:
        UserError: ``root`` is not a folder, or there is no store and ``create`` is false.
        store.StoreError: the store is in use, of a newer version, or unreadable.
    """
    from store import Store

    root = Path(root)
    if not root.is_dir():
        raise UserError(f"dataset folder {root} does not exist")
    path = store_path(root, store)
    if not create and not path.exists():
        raise UserError(f"no store at {path}; run `failatlas ingest {root}` first")
    return Store.open(path, root=root, create=create)


def default_author() -> str:
    """Who a CLI write is by when it names no one: ``$FAILATLAS_AUTHOR``, else the operating-system user."""
    try:
        return os.environ.get("FAILATLAS_AUTHOR") or getpass.getuser()
    except (KeyError, OSError):  # no user database entry (containers)
        return "unknown"


def open_verb_store(args: argparse.Namespace) -> Store:
    """:func:`open_store` for a verb with the usual ``ROOT`` and ``--store`` arguments."""
    return open_store(Path(args.root), Path(args.store) if args.store else None)
