"""Tests of ``failatlas tasks list|check``, run as real subprocesses of the console script."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from failgen_core.tasks.library import get_task, task_paths

REPO = Path(__file__).resolve().parents[2]


def failatlas_command() -> list[str]:
    """The installed console script next to this interpreter, on PATH, or ``python -m explorer``."""
    beside = Path(sys.executable).with_name("failatlas")
    if beside.exists():
        return [str(beside)]
    found = shutil.which("failatlas")
    return [found] if found else [sys.executable, "-m", "explorer"]


def run_cli(*args: str, timeout_s: float = 120.0) -> subprocess.CompletedProcess[str]:
    """Run ``failatlas <args>`` in the repository root and capture its output."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    return subprocess.run([*failatlas_command(), *args], cwd=REPO, capture_output=True, text=True,
                          timeout=timeout_s, env=env, check=False)


def test_tasks_list_json() -> None:
    result = run_cli("tasks", "list", "--json")
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)  # nothing but JSON on stdout
    assert isinstance(rows, list)
    assert [r["name"] for r in rows] == sorted(task_paths())
    for row in rows:
        assert {"name", "num_keyframes", "objects", "subtasks"} <= set(row)
        assert row["num_keyframes"] == len(row["subtasks"]) >= 1
        assert all(isinstance(p, list) and 1 <= len(p) <= 3 for p in row["subtasks"])
        assert row["objects"] and all(isinstance(o, str) for o in row["objects"])
        task = get_task(row["name"])  # the rows describe the library as loaded
        assert row["num_keyframes"] == len(task.keyframes)
        assert row["objects"] == task.body_names
        assert row["subtasks"] == [list(k.subtask) for k in task.keyframes]
        assert row["distractors"] == [o.name for o in task.objects if o.distractor]
        assert row["order_matters"] is task.order_matters


def test_tasks_list_text() -> None:
    result = run_cli("tasks", "list")
    assert result.returncode == 0, result.stderr
    assert result.stdout.rstrip().endswith(f"{len(task_paths())} tasks")
    assert "pick_and_lift" in result.stdout


@pytest.mark.parametrize("workers", [1, 2])
def test_tasks_check_json(workers: int) -> None:
    result = run_cli("tasks", "check", "--seeds", "1", "--tasks", "pick_and_lift,push_button", "--json",
                     "--workers", str(workers))
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert set(report) == {"pick_and_lift", "push_button"}
    for name, row in report.items():
        assert row["success_rate"] == 1.0, (name, row)
        assert 0.0 < row["seconds_per_episode"] < 30.0
        assert row["episodes"] == 1
        assert row["errors"] == 0
    assert "checked 2 tasks x 1 seeds" in result.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("tasks", "check", "--seeds", "1", "--tasks", "no_such_task", "--json"), "unknown task 'no_such_task'"),
        (("tasks", "check", "--seeds", "0", "--tasks", "pick_and_lift"), "--seeds must be at least 1"),
        (("tasks", "check", "--workers", "0", "--tasks", "pick_and_lift"), "--workers must be at least 1"),
    ],
)
def test_tasks_check_bad_input_exits_2_with_a_message(args: tuple[str, ...], message: str) -> None:
    result = run_cli(*args)
    assert result.returncode == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout.strip() == ""
