"""Generation into an fsspec URL (``s3://bucket/ds``, ``gs://...``, ``file:///shared/ds``): write then commit.

Object stores have no atomic folder rename, so a shard is *committed* by its manifest: each worker
generates the shard into a private local temporary folder (with the usual write-then-rename), then
uploads its images, grids and Parquet files, and ``shards/<id>/shard.json`` last. A shard counts as
done (skipped on rerun, ingestable) only when ``shard.json`` exists, exactly as on a local disk; a
worker killed mid-upload leaves a folder without it, which the retry overwrites with the same bytes.

Needs ``fsspec`` and the filesystem's package (``s3fs``, ``gcsfs``, ...); both are imported only here.
"""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from failgen_core.errors import FailAtlasError
from failgen_core.executors import Executor, LocalExecutor
from failgen_core.generation import (
    GenerationOptions,
    RunSummary,
    ShardJob,
    ShardSummary,
    generate_shard,
    load_task,
    plan_shards,
    prepare_root,
    select,
)


class RemoteError(FailAtlasError, ValueError):
    """The URL cannot be written (no fsspec, unknown protocol, or a dataset of other settings)."""


def is_url(text: str) -> bool:
    """Whether ``text`` names an fsspec URL rather than a local path."""
    return "://" in text


def _fs(url: str) -> tuple[Any, str]:
    try:
        import fsspec
    except ImportError:
        raise RemoteError(f"writing to {url} needs fsspec (pip install fsspec and the filesystem's package)") from None
    try:
        return fsspec.core.url_to_fs(url)
    except (ImportError, ValueError) as exc:
        raise RemoteError(f"cannot open {url}: {exc}") from None


def _upload_tree(fs: Any, local: Path, base: str, *, last: str | None = None) -> None:
    """Upload every file under ``local`` to ``base``; the file named ``last`` (relative) goes last."""
    files = sorted(p for p in local.rglob("*") if p.is_file())
    final = [p for p in files if p.relative_to(local).as_posix() == last]
    for path in [p for p in files if p not in final] + final:
        target = f"{base}/{path.relative_to(local).as_posix()}"
        fs.makedirs(target.rsplit("/", 1)[0], exist_ok=True)
        fs.put_file(str(path), target)


@dataclass(frozen=True)
class UploadShard:
    """A picklable shard function: generate locally, upload, commit with ``shard.json``."""

    url: str

    def __call__(self, job: ShardJob) -> ShardSummary:
        """Generate ``job`` into a temporary folder and upload it under the URL."""
        fs, base = _fs(self.url)
        if fs.exists(f"{base}/shards/{job.shard_id}/shard.json"):
            return ShardSummary(job.shard_id, job.task, job.seed, skipped=True)
        with tempfile.TemporaryDirectory(prefix="failatlas-shard-") as tmp:
            local = Path(tmp)
            summary = generate_shard(replace(job, options=replace(job.options, root=local)))
            for sub in ("images", "grids"):
                if (local / sub).is_dir():
                    _upload_tree(fs, local / sub, f"{base}/{sub}")
            _upload_tree(fs, local / "shards" / job.shard_id, f"{base}/shards/{job.shard_id}", last="shard.json")
        return summary


def run_generation_to_url(
    options: GenerationOptions, url: str, *, executor: Executor | None = None,
    progress: Callable[[ShardSummary | None, RunSummary], None] | None = None,
) -> RunSummary:
    """Generate this process's share of the plan under ``url`` (``options.root`` is ignored).

    Raises:
        RemoteError: fsspec or the filesystem package is missing, or the URL holds a dataset made
            with other cameras or image size.
    """
    t0 = time.perf_counter()
    fs, base = _fs(url)
    tasks = [load_task(n) for n in options.tasks]
    with tempfile.TemporaryDirectory(prefix="failatlas-root-") as tmp:
        local = replace(options, root=Path(tmp))
        prepare_root(local, tasks)
        meta = json.loads((Path(tmp) / "dataset.json").read_text())
        if fs.exists(f"{base}/dataset.json"):
            old = json.loads(fs.cat_file(f"{base}/dataset.json"))
            for key in ("cameras", "image_size"):
                if old.get(key) != meta[key]:
                    raise RemoteError(f"{url}/dataset.json: {key} is {old.get(key)} but this run asks for {meta[key]}")
        else:
            _upload_tree(fs, Path(tmp), base)
    jobs = select(plan_shards(options), options.shard_index, options.num_shards)
    run = RunSummary(shards_planned=len(jobs))
    todo = []
    for job in jobs:
        if fs.exists(f"{base}/shards/{job.shard_id}/shard.json"):
            run.shards_skipped += 1
        else:
            todo.append(job)
    executor = executor or LocalExecutor(workers=options.workers)
    for job, result, error in executor.map(UploadShard(url), todo):
        run.add(job.shard_id, result, error)
        run.seconds = time.perf_counter() - t0
        if progress is not None:
            progress(result, run)
    run.seconds = time.perf_counter() - t0
    return run
