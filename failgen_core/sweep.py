"""The sweeper: try every failure type at every keyframe and measure how often the task breaks.

For each seed the nominal episode runs first; each variant of the full default config (every
type at every keyframe where it applies, every adjacent swap, every same-kind alternative) then
runs without rendering. The break rate of a variant is the share of seeds (with a successful
nominal) whose rollout ends with the task predicate false. ``--write-config`` turns the variants
that break often enough into the task's failure config.
"""

from __future__ import annotations

import json
import os
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from failgen_core.failures.config import (
    FailureConfig,
    FailureVariant,
    default_config,
    dump_config,
    enumerate_variants,
    failure_config_for,
    parse_config,
    sample_params,
)
from failgen_core.failures.spec import spec_of
from failgen_core.failures.types import make_injection
from failgen_core.parallel import map_unordered

_WORLD: list[Any] = []


def _world() -> Any:
    if not _WORLD:
        from failgen_core.sim.world import World

        _WORLD.append(World())
    return _WORLD[0]


def _candidates(task: Any, from_config: bool) -> FailureConfig:
    """What a sweep tries: every type everywhere, or only the task's packaged (e.g. composed) config."""
    return failure_config_for(task) if from_config else default_config(task)


def _run_item(item: tuple[str, int, int | None] | tuple[str, int, int | None, bool]) -> bool:
    """Success of (task, seed, variant index or None for nominal[, sweep the packaged config])."""
    from failgen_core.episode import run_episode
    from failgen_core.tasks.library import get_task

    name, seed, index = item[:3]
    from_config = bool(item[3]) if len(item) > 3 else False
    task = get_task(name)
    injection = None
    if index is not None:
        variant = enumerate_variants(_candidates(task, from_config), task)[index]
        injection = make_injection(variant.failure_type, variant.keyframe, sample_params(variant, task, seed))
    rollout = run_episode(_world(), task, seed, injection)
    rollout.release()
    return rollout.success


@dataclass
class SweepResult:
    """Break rates of every variant of one task."""

    task: str
    seeds: int
    nominal_success: list[int] = field(default_factory=list)  # seeds whose nominal succeeded
    rows: list[dict[str, Any]] = field(default_factory=list)
    path: Path | None = None
    config_path: Path | None = None

    def line(self) -> str:
        """One-line summary."""
        breaking = sum(1 for r in self.rows if r["break_rate"] > 0)
        extra = f"; config {self.config_path}" if self.config_path else ""
        return (f"swept {self.task}: {len(self.rows)} variants x {self.seeds} seeds, {breaking} break the task "
                f"at least once; nominal ok on {len(self.nominal_success)}/{self.seeds} seeds; wrote {self.path}{extra}")


def _config_of(task: Any, variants: list[FailureVariant], rows: list[dict[str, Any]], min_rate: float) -> FailureConfig:
    """The config of the variants that break often enough: one entry per type (per original object
    for an alternatives-site type), listing its sites in the way its spec says."""
    by_type: dict[str, dict[str, Any]] = {}
    keep = [v for v, r in zip(variants, rows, strict=True) if r["break_rate"] >= min_rate and r["trials"] > 0]
    for v in keep:
        site = spec_of(v.failure_type).site
        if site == "pairs":
            entry = by_type.setdefault(v.failure_type, {"type": v.failure_type, "pairs": []})
            entry["pairs"].append(list(v.pair or ()))
        elif site == "alternatives":
            entry = by_type.setdefault(f"{v.failure_type}:{v.entry.original}", {
                "type": v.failure_type, "original": v.entry.original, "alternatives": []})
            entry["alternatives"].append(v.alternative)
        else:
            entry = by_type.setdefault(v.failure_type, {"type": v.failure_type, "keyframes": []})
            entry["keyframes"].append(v.keyframe)
    return parse_config({"task": task.name, "failures": list(by_type.values())})


def run_sweep(
    task_name: str, *, seeds: int, root: Path, workers: int = 1, write_config: str | None = None,
    min_break_rate: float = 0.34, from_config: bool = False,
) -> SweepResult:
    """Sweep one task; writes ``root/sweeps/<task>.json`` (and a config when asked).

    ``from_config`` sweeps only the variants of the task's packaged failure config (one the composer
    proposed from its recipes) instead of every type at every keyframe.
    """
    from failgen_core.tasks.library import get_task

    task = get_task(task_name)
    variants = enumerate_variants(_candidates(task, from_config), task)
    result = SweepResult(task.name, seeds)
    nominal = {s: ok for (_, s, _), ok, err in map_unordered(_run_item, [(task_name, s, None) for s in range(seeds)],
                                                             workers=workers) if err is None for ok in [ok]}
    result.nominal_success = sorted(s for s, ok in nominal.items() if ok)
    items = [(task_name, s, i, from_config) for i in range(len(variants)) for s in result.nominal_success]
    broke: dict[int, int] = defaultdict(int)
    trials: dict[int, int] = defaultdict(int)
    errors: dict[int, int] = defaultdict(int)
    for (_, _, index, _), ok, err in map_unordered(_run_item, items, workers=workers):
        assert index is not None
        if err is not None:
            errors[index] += 1
            continue
        trials[index] += 1
        broke[index] += int(not ok)
    for i, v in enumerate(variants):
        n = trials[i]
        result.rows.append({**v.key(), "trials": n, "broke": broke[i], "errors": errors[i],
                            "break_rate": round(broke[i] / n, 4) if n else 0.0})
    out = root / "sweeps"
    out.mkdir(parents=True, exist_ok=True)
    result.path = out / f"{task.name}.json"
    payload = {"task": task.name, "seeds": seeds, "nominal_success_seeds": result.nominal_success,
               "variants": result.rows}
    tmp = result.path.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps(payload, indent=2))
    os.replace(tmp, result.path)
    if write_config is not None:
        config = _config_of(task, variants, result.rows, min_break_rate)
        # Not ROOT/failures/: that folder records the configs a generate run used, and is rewritten by it.
        path = Path(write_config) if write_config else root / "sweeps" / f"{task.name}.failures.yaml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(f"# written by `failatlas sweep --task {task.name} --seeds {seeds}` "
                        f"(break rate >= {min_break_rate})\n" + dump_config(config))
        result.config_path = path
    return result
