"""A git revision of this repository checked out in a temporary worktree (for ``--baseline-rev``)."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


@contextmanager
def revision_tree(rev: str) -> Iterator[Path]:
    """Check out ``rev`` in a temporary detached worktree; removed again on exit.

    Raises:
        SystemExit: the revision cannot be checked out (the message says why).
    """
    tmp = Path(tempfile.mkdtemp(prefix="failatlas-baseline-"))
    tree = tmp / "tree"
    added = subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), rev],
                           capture_output=True, text=True)
    if added.returncode != 0:
        shutil.rmtree(tmp, ignore_errors=True)
        raise SystemExit(f"cannot check out revision {rev!r}: {added.stderr.strip()}")
    try:
        yield tree
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
