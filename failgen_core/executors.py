"""Executors: how the generation runner maps shard jobs over workers.

An :class:`Executor` applies a picklable function to every item and yields ``(item, result,
error)`` in completion order, reporting a failed item as an :class:`~failgen_core.parallel.ItemError`
instead of raising. Two backends:

* ``local`` (:class:`LocalExecutor`): the process pool of :mod:`failgen_core.parallel` (items whose
  worker died are rerun alone to find the culprit).
* ``ray`` (:class:`RayExecutor`): one Ray task per item (``num_cpus=1``), retried by Ray when its
  worker process dies (``max_retries``). Without an address it starts a local Ray on the loopback
  interface with ``workers`` CPUs and no dashboard, and shuts it down afterwards; with an address it
  joins that cluster. Ray is an optional dependency (``pip install 'failatlas[ray]'``) and is
  imported only when a Ray executor runs, so importing :mod:`failgen_core` never imports it.

Items must be idempotent (a retried shard writes the same files); the generator's shard jobs are:
each writes into a temporary folder renamed when complete, so a worker killed mid-shard leaves only
a ``.tmp-*`` folder that a rerun or the runner removes.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from failgen_core.errors import FailAtlasError
from failgen_core.parallel import ItemError, _call, map_unordered

T = TypeVar("T")
R = TypeVar("R")

BACKENDS = ("local", "ray")


class ExecutorError(FailAtlasError, ValueError):
    """An executor cannot be created or started (unknown backend, Ray missing or unreachable)."""


class Executor(Protocol):
    """Maps a function over items; failed items are reported, not raised."""

    name: str

    def map(self, fn: Callable[[T], R], items: Iterable[T]) -> Iterator[tuple[T, R | None, ItemError | None]]:
        """Yield ``(item, result, error)`` for every item in completion order (exactly once each)."""
        ...


@dataclass(frozen=True)
class LocalExecutor:
    """The local process pool (``workers <= 1``: in this process)."""

    workers: int = 1
    name: str = "local"

    def map(self, fn: Callable[[T], R], items: Iterable[T]) -> Iterator[tuple[T, R | None, ItemError | None]]:
        """See :class:`Executor`."""
        yield from map_unordered(fn, items, workers=self.workers)


def _ray_task(fn: Callable[[Any], Any], item: Any) -> tuple[Any, ItemError | None]:
    """The body of one Ray task (its process title reads ``ray::_ray_task`` while it runs)."""
    return _call(fn, item)


@dataclass(frozen=True)
class RayExecutor:
    """One Ray task per item, retried on worker loss.

    Attributes:
        workers: CPUs of the local Ray started when ``address`` is None (ignored with an address).
        address: a Ray cluster address (``ray://host:10001``, ``host:6379`` or ``auto``); None
            starts a local Ray, or reuses the one already initialised in this process.
        max_retries: how many times Ray reruns a task whose worker process died.
        max_in_flight: tasks submitted ahead of completion (0: all at once).
    """

    workers: int = 1
    address: str | None = None
    max_retries: int = 3
    max_in_flight: int = 0
    name: str = "ray"

    def _init(self) -> tuple[Any, bool]:
        try:
            import ray
        except ImportError:
            raise ExecutorError("the ray backend needs Ray: pip install 'failatlas[ray]'") from None
        if ray.is_initialized():
            return ray, False
        common: dict[str, Any] = {"log_to_driver": False, "logging_level": "ERROR", "configure_logging": True}
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage report over the network
        try:
            if self.address is not None:
                ray.init(address=self.address, **common)
            else:
                ray.init(num_cpus=max(1, self.workers), include_dashboard=False, _node_ip_address="127.0.0.1",
                         **common)
        except Exception as exc:  # noqa: BLE001 - Ray raises many types (ConnectionError, RuntimeError, ...)
            where = f"the Ray cluster at {self.address}" if self.address else "a local Ray"
            raise ExecutorError(f"cannot start {where}: {type(exc).__name__}: {exc}") from None
        return ray, True

    def map(self, fn: Callable[[T], R], items: Iterable[T]) -> Iterator[tuple[T, R | None, ItemError | None]]:
        """See :class:`Executor`; a task whose worker died more than ``max_retries`` times is an error."""
        pending = list(items)
        if not pending:
            return
        ray, started = self._init()
        try:
            from ray.exceptions import RayError

            task = ray.remote(num_cpus=1, max_retries=self.max_retries, retry_exceptions=False)(_ray_task)
            fn_ref = ray.put(fn)
            limit = self.max_in_flight or len(pending)
            refs: dict[Any, T] = {}
            while pending or refs:
                while pending and len(refs) < limit:
                    item = pending.pop(0)
                    refs[task.remote(fn_ref, item)] = item
                ready, _ = ray.wait(list(refs), num_returns=1)
                for ref in ready:
                    item = refs.pop(ref)
                    try:
                        result, error = ray.get(ref)
                    except RayError as exc:  # worker died past max_retries, node lost, ...
                        yield item, None, ItemError(f"ray task failed: {type(exc).__name__}", str(exc)[-4000:])
                        continue
                    yield item, result, error
        finally:
            if started:
                ray.shutdown()


def make_executor(backend: str, *, workers: int = 1, address: str | None = None) -> Executor:
    """The executor of a backend name.

    Args:
        backend: ``local`` or ``ray``.
        workers: worker processes (local) or CPUs of a locally started Ray.
        address: Ray cluster address (``ray`` only).

    Raises:
        ExecutorError: unknown backend, or an address given for the local backend.
    """
    if backend == "local":
        if address is not None:
            raise ExecutorError("an address is only meaningful for the ray backend")
        return LocalExecutor(workers=workers)
    if backend == "ray":
        import importlib.util

        if importlib.util.find_spec("ray") is None:
            raise ExecutorError("the ray backend needs Ray: pip install 'failatlas[ray]'")
        return RayExecutor(workers=workers, address=address)
    raise ExecutorError(f"unknown backend {backend!r}; known: {', '.join(BACKENDS)}")
