"""One mapper interface for parallel work: a process pool that survives dying workers.

``map_unordered(fn, items, workers=W)`` yields ``(item, result, error)`` as items finish. An item
whose function raised yields its exception text; an item whose worker process died (segfault,
``kill -9``) is retried once in a fresh pool and then reported as an error; the run goes on.
With ``workers <= 1`` items run in this process (no pickling, easy debugging).
"""

from __future__ import annotations

import multiprocessing
import traceback
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, TypeVar

T = TypeVar("T")
R = TypeVar("R")


@dataclass(frozen=True)
class ItemError:
    """Why an item produced no result."""

    exception: str  # "ValueError: ..." or "worker process died"
    traceback_tail: str


def _call(fn: Callable[[Any], Any], item: Any) -> tuple[Any, ItemError | None]:
    try:
        return fn(item), None
    except Exception as exc:  # noqa: BLE001 - a failing item is data, not a crash
        tail = "".join(traceback.format_exception(exc)[-6:])
        return None, ItemError(f"{type(exc).__name__}: {exc}", tail[-4000:])


def map_unordered(
    fn: Callable[[T], R], items: Iterable[T], *, workers: int = 1, retries_on_crash: int = 1
) -> Iterator[tuple[T, R | None, ItemError | None]]:
    """Apply ``fn`` to every item, yielding ``(item, result, error)`` in completion order."""
    pending = list(items)
    if workers <= 1:
        for item in pending:
            result, error = _call(fn, item)
            yield item, result, error
        return
    crashes: dict[int, int] = {}
    queue = list(enumerate(pending))
    ctx = multiprocessing.get_context("spawn")
    while queue:
        broken = False
        waiting = list(queue)
        queue = []
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures: dict[Future[Any], tuple[int, T]] = {}
            while waiting or futures:
                while waiting and not broken and len(futures) < workers * 2:
                    idx, item = waiting.pop(0)
                    futures[pool.submit(_call, fn, item)] = (idx, item)
                if not futures:
                    break
                done, _ = wait(list(futures), return_when=FIRST_COMPLETED)
                for fut in done:
                    idx, item = futures.pop(fut)
                    try:
                        result, error = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        crashes[idx] = crashes.get(idx, 0) + 1
                        if crashes[idx] <= retries_on_crash:
                            queue.append((idx, item))
                        else:
                            yield item, None, ItemError("worker process died", "")
                        continue
                    yield item, result, error
        queue.extend(waiting)
