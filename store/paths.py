"""Dataset-relative paths: resolved inside the dataset root, never outside it (DESIGN.md section 3)."""

from __future__ import annotations

from pathlib import Path, PurePosixPath, PureWindowsPath

from store.errors import PathEscapeError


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
