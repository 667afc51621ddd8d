"""Planning a run: the shard jobs of tasks x seeds, this process's share, the dataset folder, the checks."""

from __future__ import annotations

import json
import os
import shutil
from datetime import UTC, datetime
from pathlib import Path

from failgen_core.dataset import ids
from failgen_core.dataset.records import (
    GENERATOR_VERSION,
)
from failgen_core.errors import GenerationError, InputFileError
from failgen_core.failures.config import (
    dump_config,
    failure_config_for,
)
from failgen_core.failures.types import FAILURE_TYPES
from failgen_core.generation.options import GenerationOptions, ShardJob
from failgen_core.generation.resources import templates_for
from failgen_core.tasks.schema import TaskSpec


def load_task(name: str) -> TaskSpec:
    from failgen_core.tasks.library import get_task

    return get_task(name)


def _file_hash(path: Path | None) -> str | None:
    if path is None or not path.exists():
        return None
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def _task_file(name: str) -> Path:
    from failgen_core.tasks.library import task_paths

    path = Path(name)
    return path if path.suffix in (".yaml", ".yml") else task_paths()[name]


def _config_file(task: TaskSpec, options: GenerationOptions) -> Path | None:
    from failgen_core.failures.config import LIBRARY_DIR, config_path_for

    path = config_path_for(task.name, Path(options.failures_dir) if options.failures_dir else LIBRARY_DIR)
    return path if path.exists() else None


def plan_shards(options: GenerationOptions) -> list[ShardJob]:
    """Every shard of the plan (all of them; ``select`` picks this process's share)."""
    jobs = []
    templates_hash = _file_hash(Path(options.templates)) if options.templates else "default"
    for name in options.tasks:
        task = load_task(name)
        inputs = {
            "task_file": _file_hash(_task_file(name)),
            "failure_config": _file_hash(_config_file(task, options)),
            "types": sorted(options.types),
            "cameras": list(options.cameras),
            "image_size": options.image_size,
            "templates": templates_hash,
            "renderer": options.renderer,
            "robot_visual": options.robot_visual,
        }
        for seed in range(options.seeds):
            digest = ids.stable_hash("shard", task.name, seed, inputs, GENERATOR_VERSION, length=10)
            jobs.append(ShardJob(f"{task.name}-s{seed:04d}-{digest}", task.name, seed, options, task_ref=name))
    return jobs


def select(jobs: list[ShardJob], shard_index: int, num_shards: int) -> list[ShardJob]:
    """This array job's share: shards whose position in the sorted plan is ``index mod num_shards``."""
    if num_shards < 1 or not 0 <= shard_index < num_shards:
        raise GenerationError(f"shard_index must be in 0..{num_shards - 1} (num_shards {num_shards}), "
                              f"got {shard_index}")
    ordered = sorted(jobs, key=lambda j: j.shard_id)
    return [j for i, j in enumerate(ordered) if i % num_shards == shard_index]


def check_options(options: GenerationOptions) -> list[str]:
    """Validate every input of a run before anything is written; returns notes worth printing.

    Checks the numbers (seeds, workers, image size, shards), the cameras and failure types, that
    every task file, the template file and the failure-config folder can be read, and every
    failure config validates.

    Returns:
        One note per task that has no config in ``failures_dir`` (it gets the default: every
        failure type at every keyframe where it applies).

    Raises:
        GenerationError: a parameter is out of range or names something unknown.
        InputFileError: ``failures_dir`` is not a folder.
        TaskFileError / TemplateError: a task, failure config or template file cannot be used.
    """
    from failgen_core.failures.config import LIBRARY_DIR, config_path_for
    from failgen_core.sim.camera import CAMERAS, MAX_IMAGE_SIZE, MIN_IMAGE_SIZE

    if options.seeds < 1:
        raise GenerationError(f"seeds must be >= 1, got {options.seeds}")
    if options.workers < 1:
        raise GenerationError(f"workers must be >= 1, got {options.workers}")
    if not MIN_IMAGE_SIZE <= options.image_size <= MAX_IMAGE_SIZE:
        raise GenerationError(f"image_size must be within {MIN_IMAGE_SIZE}..{MAX_IMAGE_SIZE} pixels, "
                              f"got {options.image_size}")
    if options.num_shards < 1 or not 0 <= options.shard_index < options.num_shards:
        raise GenerationError(f"shard_index must be in 0..{options.num_shards - 1} (num_shards "
                              f"{options.num_shards}), got {options.shard_index}")
    bad = [c for c in options.cameras if c not in CAMERAS]
    if bad or not options.cameras or len(set(options.cameras)) != len(options.cameras):
        raise GenerationError(f"cameras: expected distinct names from {', '.join(CAMERAS)}, "
                              f"got {', '.join(options.cameras) or 'none'}")
    unknown = [t for t in options.types if t not in FAILURE_TYPES]
    if unknown or not options.types:
        raise GenerationError(f"types: unknown failure type(s) {', '.join(unknown) or '(none given)'}; "
                              f"known: {', '.join(FAILURE_TYPES)}")
    if not options.tasks:
        raise GenerationError("tasks: no task given")
    directory = Path(options.failures_dir) if options.failures_dir else None
    if directory is not None and not directory.is_dir():
        what = "does not exist" if not directory.exists() else "is not a folder"
        raise InputFileError(f"failure config folder {directory} {what}")
    tasks = [load_task(n) for n in options.tasks]
    templates_for(options.templates)  # raises TemplateError naming the file
    notes = []
    for task in tasks:
        if directory is not None and not config_path_for(task.name, directory).exists():
            packaged = config_path_for(task.name, LIBRARY_DIR).exists()
            notes.append(f"task {task.name}: no failure config {task.name}.yaml in {directory}; using the default "
                         "(every failure type at every keyframe where it applies)"
                         + (", not the packaged config" if packaged else ""))
        failure_config_for(task, directory)  # a broken config is refused now, not in a worker
    return notes


def prepare_root(options: GenerationOptions, tasks: list[TaskSpec]) -> None:
    """Create the dataset folder: dataset.json (kept on rerun), task recipes and failure configs."""
    root = options.root
    for sub in ("tasks", "failures", "shards", "images", "grids"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    meta_path = root / "dataset.json"
    templates = templates_for(options.templates)
    meta = {
        "generator_version": GENERATOR_VERSION,
        "created_at": datetime.now(UTC).isoformat(timespec="seconds"),
        "cameras": list(options.cameras),
        "image_size": [options.image_size, options.image_size],
        "renderer": options.renderer,
        "robot_visual": options.robot_visual,
        "template_set": {"name": templates.name, "source": str(templates.source)},
        "types": list(options.types),
    }
    if meta_path.exists():
        old = json.loads(meta_path.read_text())
        meta["created_at"] = old.get("created_at", meta["created_at"])
        for key in ("cameras", "image_size"):
            if old.get(key) != meta[key]:
                raise GenerationError(f"{meta_path}: {key} is {old.get(key)} but this run asks for {meta[key]}; "
                                      "use another dataset folder")
    _atomic_write(meta_path, json.dumps(meta, indent=2, sort_keys=True))
    for task, name in zip(tasks, options.tasks, strict=True):
        src = _task_file(name)
        _atomic_write(root / "tasks" / f"{task.name}.yaml", src.read_text())
        config = failure_config_for(task, Path(options.failures_dir) if options.failures_dir else None)
        _atomic_write(root / "failures" / f"{task.name}.yaml", dump_config(config))


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def clean_temporaries(root: Path) -> int:
    """Remove leftovers of interrupted shards; returns how many were removed."""
    count = 0
    for tmp in (root / "shards").glob(".tmp-*"):
        shutil.rmtree(tmp, ignore_errors=True)
        count += 1
    return count


def refuse_stale_shards(root: Path, jobs: list[ShardJob]) -> None:
    """Refuse to mix shards of the same (task, seed) made from other inputs (task file, config, options).

    Their episodes would share ids with the new ones, and the store refuses duplicate episode ids.
    """
    if not (root / "shards").is_dir():
        return
    planned = {j.shard_id for j in jobs}
    prefixes = {f"{j.task}-s{j.seed:04d}-" for j in jobs}
    stale = sorted(p.name for p in (root / "shards").iterdir()
                   if not p.name.startswith(".") and p.name not in planned
                   and any(p.name.startswith(prefix) for prefix in prefixes))
    if stale:
        raise GenerationError(
            f"{root / 'shards'} already holds {len(stale)} shard(s) of the same tasks and seeds made from other "
            f"inputs (task file, failure config or options changed), e.g. {stale[0]}; write to a new dataset "
            "folder or remove those shards")

