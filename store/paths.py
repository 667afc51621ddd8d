"""Dataset-relative paths: resolved inside the dataset root, never outside it."""

from __future__ import annotations

import os
from pathlib import Path, PurePosixPath, PureWindowsPath

from failgen_core.grid import composed_grid_file
from store.errors import PathEscapeError


def grid_or_composed(root: Path, rel: str, path: Path) -> Path:
    """``path`` (``rel`` resolved in ``root``), or the composed grid when ``rel`` is a grid that is not on disk.

    Datasets generated without grid files record ``grids/<task>/<episode>/<k>.png`` and keep the
    frames it is made of; :func:`failgen_core.grid.composed_grid_file` composes it (the same bytes
    as a written grid) into a small cache. Anything else, or a grid whose frames are not there
    either, is returned unchanged (and reads as missing).
    """
    if rel.startswith("grids/") and not path.exists():
        composed = composed_grid_file(root, rel)
        if composed is not None:
            return composed
    return path


def resolve_inside(root: Path, rel: str | PurePosixPath) -> Path:
    """Resolve a dataset-relative path inside ``root``.

    Symlinks are followed, so a link inside the root that points outside it is refused too.

    Args:
        root: the dataset root folder.
        rel: a path relative to ``root`` with POSIX separators, as stored in the Parquet files.

    Returns:
        The absolute, resolved path (it need not exist).

    Raises:
        PathEscapeError: ``rel`` is empty, absolute, contains a NUL byte, or resolves outside ``root``.
    """
    text = str(rel)
    if not text or "\x00" in text:
        raise PathEscapeError(f"path {text!r} is not a valid dataset-relative path")
    if PurePosixPath(text).is_absolute() or PureWindowsPath(text).is_absolute() or PureWindowsPath(text).drive:
        raise PathEscapeError(f"path {text!r} is absolute; dataset paths must be relative to {root}")
    base = Path(root).resolve()
    target = (base / text).resolve()
    if target != base and base not in target.parents:
        raise PathEscapeError(f"path {text!r} escapes the dataset root {base}")
    return target


class PathResolver:
    """Resolve dataset-relative paths inside the root, as :func:`resolve_inside` does, but faster.

    :func:`resolve_inside` resolves every component of every path (about 50 us each); grids share
    folders, so this resolves each folder once, from its cached parent (one ``lstat``; a link is
    resolved and checked to stay inside the root), and then only checks that the file itself is
    not a symbolic link. Anything unusual (``..``, absolute paths, back-slashes,
    links) goes through :func:`resolve_inside`, which raises ``PathEscapeError`` (a ValueError).
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self._root = Path(root)
        self._root_text = os.path.realpath(root)
        self._root_prefix = self._root_text.rstrip(os.sep) + os.sep
        self._dirs: dict[str, str] = {}
        self._grid_folder_missing: dict[str, bool] = {}  # grids/<task>/<episode> -> not on disk

    def __call__(self, rel: str) -> Path:
        """The absolute path of ``rel``; raises ValueError when it escapes the root.

        A grid of a dataset written without grid files resolves to its composed file
        (:func:`grid_or_composed`); the check costs one ``stat`` per episode folder.
        """
        parts = rel.split("/") if rel else []
        if not parts or "\x00" in rel or "\\" in rel or rel.startswith("/") or ".." in parts or "" in parts:
            return Path(resolve_inside(self._root, rel))
        base = self._folder("/".join(parts[:-1]))
        if base is None:
            return Path(resolve_inside(self._root, rel))  # raises: the folder escapes the root
        path = os.path.join(base, parts[-1])
        if os.path.islink(path):
            return Path(resolve_inside(self._root, rel))
        if parts[0] == "grids" and len(parts) == 4:
            folder = "/".join(parts[:-1])
            missing = self._grid_folder_missing.get(folder)
            if missing is None:
                missing = self._grid_folder_missing[folder] = not os.path.isdir(base)
            if missing:
                return grid_or_composed(self._root, rel, Path(path))
        return Path(path)

    def folder_inside(self, rel: str) -> bool:
        """Whether ``rel`` is a plain relative path whose folder resolves inside the root.

        The cheap check for paths that are passed on, not opened: no ``..``, not absolute, and
        its folder (resolved once per folder, links followed) inside the root. A link at the file
        itself is not looked at (opening the file would: use ``__call__`` for that).
        """
        parts = rel.split("/") if rel else []
        if not parts or "\x00" in rel or "\\" in rel or rel.startswith("/") or ".." in parts or "" in parts:
            try:
                resolve_inside(self._root, rel)
            except ValueError:
                return False
            return True
        return self._folder("/".join(parts[:-1])) is not None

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
