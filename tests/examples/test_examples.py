"""Every numbered example runs (smoke test) and prints what it promises."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run(name: str, *args: str) -> str:
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_examples_are_numbered_and_documented() -> None:
    scripts = sorted(EXAMPLES.glob("[0-9][0-9]_*.py"))
    assert len(scripts) >= 2
    for script in scripts:
        assert script.read_text().lstrip().startswith('"""'), script


def test_01_run_a_task() -> None:
    out = run("01_run_a_task.py", "--task", "pick_and_lift", "--seed", "0")
    assert "nominal success=True" in out and "success=False" in out
    assert "measured: sub-task 1 failed: the fingers stayed open and did not hold the red bar" in out


def test_02_generate_and_inspect(tmp_path: Path) -> None:
    out = run("02_generate_and_inspect.py", "--out", str(tmp_path / "ds"), "--image-size", "32")
    assert "kept episodes" in out and "yes:" in out and " no:" in out


def test_03_evaluate_predictions(tmp_path: Path) -> None:
    out = run("03_evaluate_predictions.py", "--out", str(tmp_path / "ds"), "--image-size", "32", "--epochs", "1")
    assert "baseline: {" in out and '"binary"' in out and "always-yes: imported" in out
    assert "binary" in out.splitlines()[-1] or "rouge_l" in out
