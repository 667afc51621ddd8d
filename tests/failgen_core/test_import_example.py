"""examples/04_import_llava.py runs and prints what it promises."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "04_import_llava.py"


def test_04_import_llava(tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, str(EXAMPLE), "--out", str(tmp_path / "ex")], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "item 2 (id 'lab-003'): error: image 'ep1_2.png' not found" in out
    assert "imported 2 of 3 items" in out and "3D replay recorded: False" in out
    assert "sub-task 1 [ no    slip] Did the robot successfully lift the mug?" in out
    assert "exported lab-001: Yes, the gripper closed around the mug's handle." in out
