"""The ray backend: same plan, same files as local; a worker killed mid-run is retried; the CLI joins a cluster.

One local Ray session (2 CPUs) serves the whole module; the executors reuse it.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from failgen_core.executors import LocalExecutor, RayExecutor, make_executor
from failgen_core.generation import GenerationOptions, RunSummary, run_generation

ray = pytest.importorskip("ray")

PLAN = {"tasks": ("pick_and_lift",), "seeds": 2, "types": ("grasp", "slip"), "cameras": ("front", "wrist"),
        "image_size": 64}


def _options(root: Path) -> GenerationOptions:
    return GenerationOptions(root=root, renderer="tiny", workers=2, **PLAN)


def _rows(root: Path, name: str) -> list[dict]:
    rows: list[dict] = []
    for shard in sorted((root / "shards").iterdir()):
        rows += pq.read_table(shard / name).to_pylist()
    return sorted(rows, key=lambda r: r.get("qa_id") or r["episode_id"])


def _files(root: Path) -> list[str]:
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file() and p.name != "dataset.json")


def _episode_ids(root: Path) -> list[str]:
    return [r["episode_id"] for r in _rows(root, "episodes.parquet")]


@pytest.fixture(scope="module")
def ray_address() -> Iterator[str]:
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ctx = ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR",
                   _node_ip_address="127.0.0.1")
    yield ctx.address_info["address"]
    ray.shutdown()


@pytest.fixture(scope="module")
def local_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("local") / "ds"
    run = run_generation(_options(root), executor=LocalExecutor(workers=2))
    assert run.shards_done == 2 and run.shards_failed == 0 and run.kept > 2
    return root


def test_ray_gives_the_same_ids_qa_rows_and_files_as_local(ray_address: str, local_root: Path, tmp_path: Path) -> None:
    root = tmp_path / "ds"
    run = run_generation(_options(root), executor=RayExecutor(workers=2))
    assert run.shards_done == 2 and run.shards_failed == 0
    assert _episode_ids(root) == _episode_ids(local_root)
    assert _rows(root, "qa.parquet") == _rows(local_root, "qa.parquet")
    assert _files(root) == _files(local_root)
    for shard in (root / "shards").iterdir():  # deterministic bytes, not only equal rows
        assert (shard / "qa.parquet").read_bytes() == (local_root / "shards" / shard.name / "qa.parquet").read_bytes()
    again = run_generation(_options(root), executor=RayExecutor(workers=2))  # resume: nothing left to do
    assert again.shards_skipped == 2 and again.shards_done == 0


def _ray_task_pids() -> list[int]:
    pids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                cmdline = Path(f"/proc/{entry}/cmdline").read_bytes()
            except OSError:
                continue
            if cmdline.startswith(b"ray::_ray_task"):  # a worker while it runs a shard
                pids.append(int(entry))
    return pids


def test_a_worker_killed_mid_run_is_retried_nothing_missing_or_duplicated(
    ray_address: str, local_root: Path, tmp_path: Path
) -> None:
    root = tmp_path / "ds"
    killed: list[int] = []
    done = threading.Event()

    def killer() -> None:
        while not done.is_set() and not killed:
            busy = _ray_task_pids()
            if busy and (root / "shards").is_dir():
                time.sleep(0.5)  # into the shard: the world is built and episodes are running
                if _ray_task_pids():
                    pid = _ray_task_pids()[0]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
            time.sleep(0.05)

    thread = threading.Thread(target=killer, daemon=True)
    thread.start()
    try:
        run: RunSummary = run_generation(_options(root), executor=RayExecutor(workers=2, max_retries=3))
    finally:
        done.set()
        thread.join()
    assert killed, "no Ray worker was seen running a shard"
    assert run.shards_failed == 0 and run.shards_done == 2, run.failed_shards
    ids = _episode_ids(root)
    assert len(ids) == len(set(ids))  # nothing duplicated
    assert ids == _episode_ids(local_root)  # nothing missing
    assert _rows(root, "qa.parquet") == _rows(local_root, "qa.parquet")
    assert not list((root / "shards").glob(".tmp-*"))  # the killed worker's temporary folder is gone
    assert _files(root) == _files(local_root)


def test_cli_ray_backend_joins_a_cluster_and_matches_local(ray_address: str, local_root: Path, tmp_path: Path) -> None:
    root = tmp_path / "ds"
    proc = subprocess.run(
        [sys.executable, "-m", "explorer", "generate", "--out", str(root), "--tasks", "pick_and_lift",
         "--types", "grasp,slip", "--seeds", "2", "--workers", "2", "--image-size", "64", "--cameras", "front,wrist",
         "--renderer", "tiny", "--backend", "ray", "--address", ray_address],
        capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "2 shards" in proc.stdout
    assert _episode_ids(root) == _episode_ids(local_root)


def test_backend_choice_errors_are_clear() -> None:
    with pytest.raises(ValueError, match="unknown backend 'spark'"):
        make_executor("spark")
    with pytest.raises(ValueError, match="only meaningful for the ray backend"):
        make_executor("local", address="127.0.0.1:6379")
    proc = subprocess.run([sys.executable, "-m", "explorer", "generate", "--out", "/tmp/unused-fa", "--tasks",
                           "pick_and_lift", "--address", "127.0.0.1:1"], capture_output=True, text=True, timeout=60)
    assert proc.returncode != 0 and "--address needs --backend ray" in proc.stderr


def test_importing_failgen_core_does_not_import_ray() -> None:
    code = ("import sys, failgen_core, failgen_core.generation, failgen_core.executors; "
            "assert 'ray' not in sys.modules, 'ray imported'")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_ray_writes_to_an_fsspec_url_with_the_same_files(ray_address: str, local_root: Path, tmp_path: Path) -> None:
    pytest.importorskip("fsspec")
    from failgen_core.remote import run_generation_to_url

    root = tmp_path / "remote"
    url = f"file://{root}"
    run = run_generation_to_url(_options(tmp_path / "unused"), url, executor=RayExecutor(workers=2))
    assert run.shards_done == 2 and run.shards_failed == 0, run.failed_shards
    assert not (tmp_path / "unused").exists()
    assert _files(root) == _files(local_root)
    assert _rows(root, "qa.parquet") == _rows(local_root, "qa.parquet")
    again = run_generation_to_url(_options(tmp_path / "unused"), url, executor=RayExecutor(workers=2))
    assert again.shards_skipped == 2 and again.shards_done == 0
