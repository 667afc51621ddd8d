"""A generation run: check the inputs, plan, prepare the folder, map the shards, total the results."""

from __future__ import annotations

import shutil
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from failgen_core.executors import Executor, LocalExecutor
from failgen_core.generation.options import GenerationOptions, ShardSummary
from failgen_core.generation.plan import (
    check_options,
    clean_temporaries,
    load_task,
    plan_shards,
    prepare_root,
    refuse_stale_shards,
    select,
)
from failgen_core.generation.shard import generate_shard, shard_done


@dataclass
class RunSummary:
    """Totals of a generate run."""

    shards_planned: int = 0
    shards_skipped: int = 0
    shards_done: int = 0
    shards_failed: int = 0
    kept: int = 0
    discarded: int = 0
    errored: int = 0
    kept_by_type: Counter[str] = field(default_factory=Counter)
    seconds: float = 0.0
    failed_shards: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # inputs worth a word (tasks without a failure config)

    def add(self, shard_id: str, result: ShardSummary | None, error: Any) -> None:
        """Count one shard's outcome as an executor reported it (``error`` set when it raised)."""
        if error is not None or result is None:
            self.shards_failed += 1
            self.failed_shards.append(f"{shard_id}: {error.exception if error else 'no result'}")
        elif result.skipped:
            self.shards_skipped += 1
        else:
            self.shards_done += 1
            self.kept += result.kept
            self.discarded += result.discarded
            self.errored += result.errored
            self.kept_by_type.update(result.kept_by_type)

    def line(self) -> str:
        """The one-line summary printed at the end."""
        rate = self.kept / self.seconds if self.seconds > 0 else 0.0
        return (f"generated {self.kept} kept episodes ({self.discarded} discarded, {self.errored} errors) in "
                f"{self.shards_done} shards, {self.shards_skipped} already done, {self.shards_failed} failed; "
                f"{self.seconds:.1f} s, {rate:.2f} kept episodes/s")


def run_generation(
    options: GenerationOptions, *, progress: Callable[[ShardSummary | None, RunSummary], None] | None = None,
    executor: Executor | None = None,
) -> RunSummary:
    """Generate this process's share of the plan into ``options.root``.

    Every input is checked first (:func:`check_options`); a refused run leaves no new folder behind.
    ``executor`` maps the shard jobs (default: the local process pool with ``options.workers``).

    Raises:
        FailAtlasError: an input cannot be used (see :func:`check_options`), or the dataset
            folder holds data of other inputs.
    """
    t0 = time.perf_counter()
    notes = check_options(options)
    tasks = [load_task(n) for n in options.tasks]
    plan = plan_shards(options)
    refuse_stale_shards(options.root, plan)  # before anything in ROOT is touched
    jobs = select(plan, options.shard_index, options.num_shards)
    created = not options.root.exists()
    try:
        prepare_root(options, tasks)
    except BaseException:
        if created:  # a refused run leaves no new folder behind
            shutil.rmtree(options.root, ignore_errors=True)
        raise
    clean_temporaries(options.root)
    run = RunSummary(shards_planned=len(jobs), notes=notes)
    todo = []
    for job in jobs:
        if shard_done(options.root, job.shard_id):
            run.shards_skipped += 1
        else:
            todo.append(job)
    executor = executor or LocalExecutor(workers=options.workers)
    for job, result, error in executor.map(generate_shard, todo):
        run.add(job.shard_id, result, error)
        run.seconds = time.perf_counter() - t0
        if progress is not None:
            progress(result, run)
    for job in todo:  # what a worker killed mid-shard left (its retry wrote the shard under another name)
        for tmp in (options.root / "shards").glob(f".tmp-{job.shard_id}-*"):
            shutil.rmtree(tmp, ignore_errors=True)
    run.seconds = time.perf_counter() - t0
    return run

