"""The single-owner rule: an OS lock held for the connection's lifetime.

DuckDB 2.0.1 lost acknowledged commits when several processes each opened, wrote and closed one
file, so exactly one process owns a store at a time. The owner holds ``fcntl.flock(LOCK_EX)`` on
``<store>.lock`` and writes its pid and command line into that file, so that a refused second
opener can say who holds it. ``flock`` locks belong to the open file description: a second
:class:`OwnerLock` on the same file in the same process is refused as well.
"""

from __future__ import annotations

import fcntl
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

from store.errors import StoreLockedError


def lock_path_for(store_path: Path) -> Path:
    """The lock file of a store file: ``<store>.lock`` beside it."""
    return store_path.with_name(store_path.name + ".lock")


class OwnerLock:
    """An exclusive, non-blocking ``flock`` on a store's lock file, naming its owner.

    Use :meth:`acquire` to take it (fails at once when held) and :meth:`release` to drop it.
    """

    def __init__(self, store_path: Path) -> None:
        self.store_path = Path(store_path)
        self.path = lock_path_for(self.store_path)
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        """Whether this object currently holds the lock."""
        return self._fd is not None

    def acquire(self) -> None:
        """Take the lock or fail at once.

        Raises:
            StoreLockedError: another process (or another OwnerLock) holds it; the message names
                the owner's pid and command line.
        """
        if self._fd is not None:
            return
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            owner = self._read_owner()
            pid = owner.get("pid")
            command = owner.get("command")
            who = f"pid {pid} (command {command})" if pid is not None else "another process"
            raise StoreLockedError(
                f"store {self.store_path} is in use by {who}; close that process first "
                f"(only one process may open a store at a time)",
                path=str(self.store_path),
                pid=pid,
                command=command,
            ) from None
        owner = {"pid": os.getpid(), "command": " ".join(sys.argv) or sys.executable, "since": time.time()}
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(owner).encode(), 0)
        self._fd = fd

    def release(self) -> None:
        """Drop the lock (idempotent). The owner record is cleared first."""
        fd, self._fd = self._fd, None
        if fd is None:
            return
        try:
            os.ftruncate(fd, 0)
            fcntl.flock(fd, fcntl.LOCK_UN)
        finally:
            os.close(fd)

    def _read_owner(self) -> dict[str, Any]:
        # The owner writes its record right after locking; retry briefly if we raced it.
        for _ in range(20):
            try:
                text = self.path.read_text()
            except OSError:
                return {}
            if text:
                try:
                    data = json.loads(text)
                except ValueError:
                    return {}
                return data if isinstance(data, dict) else {}
            time.sleep(0.005)
        return {}
