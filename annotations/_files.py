"""File-system helpers of checks and exports: a batched thread-pool map (the path resolver is store.paths)."""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

from store.paths import PathResolver

__all__ = ["PathResolver", "parallel_map"]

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
