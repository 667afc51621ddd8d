"""One mapper interface for parallel work: a process pool that survives dying workers.

``map_unordered(fn, items, workers=W)`` yields ``(item, result, error)`` as items finish. An item
whose function raised yields its exception text; an item whose worker process died (segfault,
``kill -9``) is rerun alone in a fresh pool (to find the culprit), and reported as an error if it kills
that one too; the run goes on.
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
    ctx = multiprocessing.get_context("spawn")
    waiting = list(pending)
    suspects: list[T] = []  # items in flight when a worker died: rerun one at a time to find the culprit
    while waiting:
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures: dict[Future[Any], T] = {}
            broken = False
            while (waiting and not broken) or futures:
                while waiting and not broken and len(futures) < workers * 2:
                    item = waiting.pop(0)
                    futures[pool.submit(_call, fn, item)] = item
                done, _ = wait(list(futures), return_when=FIRST_COMPLETED)
                for fut in done:
                    item = futures.pop(fut)
                    try:
                        result, error = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        suspects.append(item)
                        continue
                    yield item, result, error
    for item in suspects:
        outcome: tuple[Any, ItemError | None] | None = None
        for _ in range(retries_on_crash + 1):
            with ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
                try:
                    outcome = pool.submit(_call, fn, item).result()
                    break
                except BrokenProcessPool:
                    outcome = None
        if outcome is None:
            yield item, None, ItemError("worker process died", "")
        else:
            yield item, outcome[0], outcome[1]
