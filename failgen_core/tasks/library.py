"""The packaged task library: YAML recipes under ``failgen_core/tasks/library/``."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from failgen_core.tasks.schema import TaskFileError, TaskSpec, load_task

LIBRARY_DIR = Path(__file__).with_name("library")


def task_paths(directory: Path = LIBRARY_DIR) -> dict[str, Path]:
    """Task name -> file, sorted by name."""
    return {p.stem: p for p in sorted(directory.glob("*.yaml"))}


@cache
def _load_cached(path: str, mtime_ns: int) -> TaskSpec:
    return load_task(path)


def get_task(name_or_path: str) -> TaskSpec:
    """A task by library name, or from a YAML path.

    Raises:
        TaskFileError: unknown name, or a file that does not validate.
    """
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        paths = task_paths()
        if name_or_path not in paths:
            raise TaskFileError(f"unknown task {name_or_path!r}; known: {', '.join(paths)}")
        path = paths[name_or_path]
    try:
        mtime_ns = path.stat().st_mtime_ns
    except FileNotFoundError:
        raise TaskFileError(f"{path}: no such task file") from None
    except OSError as exc:
        raise TaskFileError(f"{path}: cannot read task file ({exc.strerror or exc})") from None
    if not path.is_file():
        raise TaskFileError(f"{path}: not a task file (a folder?)")
    return _load_cached(str(path), mtime_ns)


def all_tasks() -> list[TaskSpec]:
    """Every task of the library, by name."""
    return [get_task(name) for name in task_paths()]


def select_tasks(spec: str | None) -> list[TaskSpec]:
    """Tasks named by a comma list (``a,b``), ``all`` or None (= all)."""
    if spec is None or spec.strip() in ("", "all"):
        return all_tasks()
    return [get_task(name.strip()) for name in spec.split(",") if name.strip()]


def default_heldout_tasks() -> list[str]:
    """Names of the tasks marked ``heldout`` (their families or objects never appear in training)."""
    return [t.name for t in all_tasks() if t.heldout]


def sampled_task_names() -> list[str]:
    """The hand-written tasks and the first composed task of each family (tests that run episodes)."""
    out, families = [], set()
    for task in all_tasks():
        composed = task_paths()[task.name].read_text().startswith("# composed")
        if not composed or task.family not in families:
            out.append(task.name)
            families.add(task.family)
    return out
