"""File-system helpers of checks and exports: a batched thread-pool map and a fast path resolver."""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


def parallel_map(fn: Callable[[str], T], items: list[str], *, workers: int = 8, chunk: int = 512) -> list[T]:
    """``[fn(x) for x in items]`` on a thread pool, in batches of ``chunk`` (one task per batch).

    One task per item costs more in pool overhead than a hard link or a stat, hence the batches.
    """
    if len(items) <= chunk or workers <= 1:
        return [fn(x) for x in items]
    batches = [items[i:i + chunk] for i in range(0, len(items), chunk)]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return [y for batch in pool.map(lambda b: [fn(x) for x in b], batches) for y in batch]


class PathResolver:
    """Resolve dataset-relative paths inside the root, as ``store.resolve_path`` does, but faster.

    ``store.resolve_path`` resolves every component of every path (about 50 us each); grids share
    folders, so this resolves each folder once, from its cached parent (one ``lstat``; a link is
    resolved and checked to stay inside the root), and then only checks that the file itself is
    not a symbolic link. Anything unusual (``..``, absolute paths, back-slashes,
    links) goes through ``store.resolve_path``, which raises ``PathEscapeError`` (a ValueError).
    """

    def __init__(self, store: Any) -> None:
        self._store = store
        self._root_text = os.path.realpath(store.root)
        self._root_prefix = self._root_text.rstrip(os.sep) + os.sep
        self._dirs: dict[str, str] = {}

    def __call__(self, rel: str) -> Path:
        """The absolute path of ``rel``; raises ValueError when it escapes the root."""
        parts = rel.split("/") if rel else []
        if not parts or "\x00" in rel or "\\" in rel or rel.startswith("/") or ".." in parts or "" in parts:
            return Path(self._store.resolve_path(rel))
        base = self._folder("/".join(parts[:-1]))
        if base is None:
            return Path(self._store.resolve_path(rel))  # raises: the folder escapes the root
        path = os.path.join(base, parts[-1])
        if os.path.islink(path):
            return Path(self._store.resolve_path(rel))
        return Path(path)

    def _folder(self, folder: str) -> str | None:
        """The real path of a folder inside the root (one lstat per new folder), None if it escapes."""
        if not folder:
            return self._root_text
        known = self._dirs.get(folder)
        if known is not None:
            return known
        parent, _, name = folder.rpartition("/")
        base = self._folder(parent)
        if base is None:
            return None
        real = os.path.join(base, name)
        if os.path.islink(real):
            real = os.path.realpath(real)
            if real != self._root_text and not real.startswith(self._root_prefix):
                return None
        self._dirs[folder] = real
        return real
