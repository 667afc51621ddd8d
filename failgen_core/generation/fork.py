"""Run a function in a forked copy of this process and get its (picklable) result back.

The generator forks each failure variant from the nominal run as the variant's first perturbed
keyframe starts (:class:`failgen_core.episode.ResumePoint`): the copy holds the simulator's whole
memory, so the failure continues exactly as a re-simulation from the start would, without building
the scene and simulating the nominal prefix again. The parent waits for each copy (one core per
worker, as before).
"""

from __future__ import annotations

import os
import pickle
import sys
import threading
import traceback
from collections.abc import Callable
from typing import TypeVar

from failgen_core.errors import FailAtlasError

T = TypeVar("T")

__all__ = ["ForkError", "can_fork", "run_forked"]


class ForkError(FailAtlasError):
    """A forked copy died without a result (killed, out of memory)."""


def can_fork(renderer: str) -> bool:
    """Whether failures may be forked here: a POSIX process with one thread and a CPU renderer.

    A process with other threads (a Ray worker) is not forked: only the calling thread would live on
    in the copy, with whatever locks the others held. An EGL context is not shared across a fork.
    """
    if os.environ.get("FAILATLAS_NO_FORK"):  # the re-simulating path, for comparisons and debugging
        return False
    return hasattr(os, "fork") and sys.platform != "win32" and renderer == "tiny" and threading.active_count() == 1


def _profiled(fn: Callable[[], T]) -> T:
    """``fn()``, under cProfile when ``FAILATLAS_FORK_PROFILE_DIR`` names a folder (one stats file per copy)."""
    folder = os.environ.get("FAILATLAS_FORK_PROFILE_DIR")
    if not folder:
        return fn()
    import cProfile

    profile = cProfile.Profile()
    try:
        return profile.runcall(fn)
    finally:
        profile.dump_stats(os.path.join(folder, f"fork-{os.getpid()}.prof"))


def run_forked(fn: Callable[[], T]) -> T:
    """``fn()`` in a forked copy of this process; its return value (pickled) or its exception here.

    The copy leaves with ``os._exit`` so that it runs none of the parent's exit handlers and flushes
    none of its buffers.

    Raises:
        ForkError: the copy ended without sending a result (the message names its exit status).
        BaseException: whatever ``fn`` raised, re-raised here with the copy's traceback in a note.
    """
    read_fd, write_fd = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # the copy
        status = 0
        try:
            os.close(read_fd)
            try:
                payload = pickle.dumps(("ok", _profiled(fn), ""), protocol=pickle.HIGHEST_PROTOCOL)
            except BaseException as exc:  # noqa: BLE001 - sent to the parent, which raises it
                tail = "".join(traceback.format_exception(exc))
                try:
                    payload = pickle.dumps(("error", exc, tail), protocol=pickle.HIGHEST_PROTOCOL)
                except Exception:  # noqa: BLE001 - an exception that cannot be pickled
                    payload = pickle.dumps(("error", RuntimeError(f"{type(exc).__name__}: {exc}"), tail))
            with os.fdopen(write_fd, "wb") as out:
                out.write(payload)
        except BaseException:  # noqa: BLE001 - never return into the parent's code
            status = 1
        finally:
            os._exit(status)
    os.close(write_fd)
    with os.fdopen(read_fd, "rb") as src:
        data = src.read()
    _, wait_status = os.waitpid(pid, 0)
    if not data:
        raise ForkError(f"the forked copy {pid} ended with status {wait_status} and sent no result "
                        "(killed or out of memory?); set FAILATLAS_NO_FORK=1 to re-simulate instead")
    kind, value, tail = pickle.loads(data)
    if kind == "error":
        value.add_note(f"in the forked copy:\n{tail}")
        raise value
    return value
