"""Run the nominal demo of tasks over seeds and report success rates and timings."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from failgen_core.parallel import map_unordered

_WORLD = None


def _world():  # one pybullet world per worker process, reused across episodes
    global _WORLD
    if _WORLD is None:
        from failgen_core.sim.world import World

        _WORLD = World()
    return _WORLD


@dataclass(frozen=True)
class NominalResult:
    """Outcome of one nominal episode."""

    task: str
    seed: int
    success: bool
    seconds: float
    num_steps: int


def run_nominal(item: tuple[str, int]) -> NominalResult:
    """Run the nominal demo of (task, seed) without rendering."""
    from failgen_core.episode import run_episode
    from failgen_core.tasks.library import get_task

    name, seed = item
    t0 = time.perf_counter()
    rollout = run_episode(_world(), get_task(name), seed)
    rollout.release()
    return NominalResult(name, seed, rollout.success, time.perf_counter() - t0, rollout.num_steps)


def check_tasks(
    names: list[str], *, seeds: int, workers: int = 1,
    progress: Callable[[NominalResult | None], None] | None = None,
) -> dict[str, dict[str, float]]:
    """``{task: {"success_rate", "seconds_per_episode", "episodes", "errors"}}`` for seeds 0..N-1."""
    items = [(n, s) for n in names for s in range(seeds)]
    ok: dict[str, int] = dict.fromkeys(names, 0)
    seconds: dict[str, float] = dict.fromkeys(names, 0.0)
    done: dict[str, int] = dict.fromkeys(names, 0)
    errors: dict[str, int] = dict.fromkeys(names, 0)
    for item, result, error in map_unordered(run_nominal, items, workers=workers):
        name = item[0]
        if error is not None or result is None:
            errors[name] += 1
        else:
            done[name] += 1
            ok[name] += int(result.success)
            seconds[name] += result.seconds
        if progress is not None:
            progress(result)
    out = {}
    for name in names:
        total = done[name] + errors[name]
        out[name] = {
            "success_rate": ok[name] / total if total else 0.0,
            "seconds_per_episode": seconds[name] / done[name] if done[name] else 0.0,
            "episodes": total,
            "errors": errors[name],
        }
    return out
