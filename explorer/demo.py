"""``failatlas demo``: the whole pipeline on a small dataset, ending where a user starts (the explorer).

generate (several tasks, all 11 failure types) → ingest → check → split with a held-out task →
train the baseline briefly → predict the test part → evaluate → (the CLI then serves the UI).
Each step prints one line with its time. On 2 cores the steps before the server take a few minutes.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from failgen_core.errors import FailAtlasError
from failgen_core.failures.types import FAILURE_TYPES

# pick_and_lift and open_drawer at 2 seeds break in every one of the 11 failure types (the packaged
# failure configs); stack_two_blocks is held out: its episodes form the test part.
DEMO_TASKS = ("pick_and_lift", "open_drawer", "stack_two_blocks")
HELDOUT_TASKS = ("stack_two_blocks",)
DEMO_SEEDS = 2
DEMO_IMAGE_SIZE = 128
SPLIT_NAME = "demo"
TRAIN_EPOCHS = 2


class DemoError(FailAtlasError, RuntimeError):
    """A step of the demo failed (the message names the step)."""


@dataclass
class DemoResult:
    """What the demo made, with the seconds of each step."""

    root: Path
    episodes: int = 0
    qa: int = 0
    failure_types: tuple[str, ...] = ()
    findings: int = 0
    split_counts: dict[str, int] = field(default_factory=dict)
    run_name: str | None = None
    metrics: dict[str, float] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def summary(self) -> str:
        """One line for the end of the demo."""
        total = sum(self.seconds.values())
        evaluated = (f"; run {self.run_name}: " + ", ".join(f"{k} {v:.3f}" for k, v in self.metrics.items())
                     if self.run_name else "; no evaluation")
        return (f"demo ready in {total:.0f} s: {self.episodes} episodes, {self.qa} QA pairs, "
                f"{len(self.failure_types)} failure types, {self.findings} check findings{evaluated}; dataset {self.root}")


def _timed(result: DemoResult, name: str, log: Callable[[str], None], fn: Callable[[], Any]) -> Any:
    start = time.perf_counter()
    try:
        value = fn()
    except DemoError:
        raise
    except Exception as exc:
        raise DemoError(f"demo step {name!r} failed: {type(exc).__name__}: {exc}") from exc
    result.seconds[name] = time.perf_counter() - start
    log(f"[demo] {name}: {result.seconds[name]:.1f} s")
    return value


def run_demo(root: Path, *, workers: int = 2, log: Callable[[str], None] = print,
             tasks: tuple[str, ...] = DEMO_TASKS, seeds: int = DEMO_SEEDS, epochs: int = TRAIN_EPOCHS) -> DemoResult:
    """Run every step but the server over dataset folder ``root`` (resumable: finished shards are kept).

    Raises:
        DemoError: a step failed; the message names it.
    """
    from annotations.checks import run_checks
    from annotations.splits import create_split
    from failgen_core.generation import GenerationOptions, run_generation
    from store import Store, default_store_path

    result = DemoResult(root=root)
    options = GenerationOptions(root=root, tasks=tasks, seeds=seeds, types=FAILURE_TYPES,
                                image_size=DEMO_IMAGE_SIZE, workers=workers)
    run = _timed(result, "generate", log, lambda: run_generation(options))
    log(f"[demo] {run.line()}")
    if run.shards_failed:
        raise DemoError(f"demo step 'generate' failed: {run.shards_failed} shard(s) failed: {run.failed_shards}")
    with Store.open(default_store_path(root), root=root) as st:
        report = _timed(result, "ingest", log, st.ingest)
        if not report.ok:
            raise DemoError(f"demo step 'ingest' failed: {[f.error for f in report.failed]}")
        stats = st.stats()
        result.episodes, result.qa = stats["episodes"], stats["qa"]
        result.failure_types = tuple(sorted(t for t in stats["episodes_by_failure_type"] if t != "none"))
        missing = sorted(set(FAILURE_TYPES) - set(result.failure_types))
        if missing:
            result.notes.append(f"failure types that did not occur: {', '.join(missing)}")
        log(f"[demo] {result.episodes} episodes, {result.qa} QA pairs, {len(result.failure_types)} failure types")
        checks = _timed(result, "check", log, lambda: run_checks(st, workers=2))
        result.findings = len(checks.findings)
        held = tuple(t for t in HELDOUT_TASKS if t in tasks)
        split = _timed(result, "split", log, lambda: create_split(st, SPLIT_NAME, heldout_tasks=held, val_percent=10))
        result.split_counts = {part: t["qa_pairs"] for part, t in split.totals().items()}
        log(f"[demo] split {SPLIT_NAME}: " + ", ".join(f"{p} {n} QA pairs" for p, n in result.split_counts.items()))
        _evaluate(st, result, log, epochs=epochs)
    return result


def _evaluate(st: Any, result: DemoResult, log: Callable[[str], None], *, epochs: int) -> None:
    """Train the baseline on the train part, predict and score the test part (train when there is none)."""
    try:
        from evaluation.pipeline import train_predict_eval
    except ImportError as exc:
        result.notes.append(f"no evaluation: {exc}")
        log(f"[demo] train/predict/evaluate skipped: the evaluation pipeline is not available ({exc})")
        return
    import importlib.util

    if importlib.util.find_spec("torch") is None:  # the "models" extra is not installed
        result.notes.append("no evaluation: torch is not installed (pip install 'failatlas[models]')")
        log("[demo] train/predict/evaluate skipped: torch is not installed (pip install 'failatlas[models]')")
        return
    test_part = "test" if result.split_counts.get("test") else "train"
    if test_part != "test":
        result.notes.append("no held-out task among the demo's tasks: the baseline is scored on its train part")
    out = _timed(result, "train, predict, evaluate", log,
                 lambda: train_predict_eval(st, split=SPLIT_NAME, test_part=test_part, epochs=epochs,
                                            run_name="demo-baseline", cosine=True))
    result.run_name = "demo-baseline"
    rows = getattr(getattr(out, "evaluation", None), "rows", []) or []
    for r in rows:
        if getattr(r, "scope_kind", None) in ("overall", "all"):
            result.metrics[r.metric] = float(r.value)
