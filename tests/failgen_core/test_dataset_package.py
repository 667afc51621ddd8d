"""The dataset-format package and everything above the generator import no simulator."""

from __future__ import annotations

import subprocess
import sys

_PROBE = """
import sys
import failgen_core.dataset, failgen_core.dataset.replay, failgen_core.dataset.records, failgen_core.dataset.ids
import failgen_core.dataset.vocabulary, failgen_core.importers, failgen_core.importers.llava, failgen_core.importers.hf
import store, annotations.exports, annotations.checks, evaluation.metrics, evaluation.parsing
loaded = sorted(m for m in sys.modules if m == "pybullet" or m.startswith(("failgen_core.sim", "failgen_core.generation")))
print(",".join(loaded))
"""


def test_the_format_importers_store_and_evaluation_need_no_simulator() -> None:
    proc = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "", f"simulator modules imported: {proc.stdout.strip()}"
