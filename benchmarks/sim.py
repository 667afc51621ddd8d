"""Benchmark of the simulation core; prints one JSON line per measurement.

Measures, in one pybullet DIRECT world:

* sim steps/s of an empty world (no bodies), of the table with the Panda (motors on), and of the
  Panda with objects and articulated fixtures; each as a ratio to the empty world,
* ``World.reset`` seconds (table + Panda rebuilt),
* renders/s per camera (front, overhead, wrist) at each image size, with the ratio to the first size,
* seconds per nominal episode (no rendering) per task over seeds 0..N-1, its success rate, and the
  seconds to render that episode's frames (all cameras, seed 0, largest size);
* a total line: episodes, mean seconds per episode, success rate, wall seconds.

Usage::

    .venv/bin/python benchmarks/sim.py                      # all tasks, 3 seeds, sizes 128 and 256
    .venv/bin/python benchmarks/sim.py --seeds 1 --tasks pick_and_lift,push_button --sizes 256
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np

from failgen_core.episode import run_episode
from failgen_core.sim.camera import CAMERA_NAMES, Renderer
from failgen_core.sim.world import TIME_STEP_S, World
from failgen_core.tasks.library import select_tasks


def emit(record: dict[str, Any]) -> None:
    """Print one JSON line (floats rounded for reading)."""
    print(json.dumps({k: round(v, 5) if isinstance(v, float) else v for k, v in record.items()}), flush=True)


def steps_per_s(world: World, steps: int) -> float:
    """Steps per second of ``world.step`` (hooks included) over ``steps`` ticks."""
    t0 = time.perf_counter()
    for _ in range(steps):
        world.step()
    return steps / (time.perf_counter() - t0)


def empty_world(world: World) -> None:
    """No bodies at all, the same engine settings as :meth:`World.reset`."""
    c = world.client
    c.resetSimulation()
    c.setPhysicsEngineParameter(fixedTimeStep=TIME_STEP_S, numSolverIterations=80, deterministicOverlappingPairs=1)
    c.setGravity(0, 0, -9.81)
    world.bodies = {}
    world.step_hooks = []
    world.attached = None


def busy_world(world: World) -> None:
    """The Panda with four cubes, a cylinder, a drawer, a lidded box, a button and a tray."""
    world.reset()
    for i, (x, y) in enumerate(((0.45, -0.2), (0.5, -0.05), (0.55, 0.1), (0.6, 0.22))):
        world.add_primitive(f"cube{i}", shape="box", size=(0.04, 0.04, 0.04), position=(x, y, 0.021), yaw=0.3 * i,
                            color=(0.2 + 0.2 * i, 0.3, 0.8 - 0.2 * i, 1.0), mass_kg=0.1, friction=1.0,
                            description=f"cube {i}")
    world.add_primitive("can", shape="cylinder", size=(0.025, 0.06), position=(0.38, 0.12, 0.031), yaw=0.0,
                        color=(0.1, 0.7, 0.2, 1.0), mass_kg=0.1, friction=1.0, description="can")
    for name, kind, xy in (("drawer", "drawer", (0.75, 0.25)), ("box", "lidbox", (0.72, -0.2)),
                           ("button", "button", (0.38, -0.3)), ("tray", "tray", (0.65, 0.0))):
        world.add_fixture(name, kind=kind, position=(xy[0], xy[1], 0.0), yaw=0.0, color=(0.6, 0.4, 0.2, 1.0),
                          description=name)
    for _ in range(60):  # let everything come to rest before timing
        world.step()


def bench_stepping(world: World, steps: int) -> None:
    """Steps/s of the three scenes and the reset cost."""
    empty_world(world)
    empty = steps_per_s(world, steps)
    emit({"bench": "sim_steps", "scene": "empty", "steps": steps, "steps_per_s": empty, "ratio_vs_empty": 1.0})
    resets = []
    for _ in range(5):
        t0 = time.perf_counter()
        world.reset()
        resets.append(time.perf_counter() - t0)
    emit({"bench": "world_reset", "repeats": len(resets), "seconds_median": float(np.median(resets))})
    panda = steps_per_s(world, steps)
    emit({"bench": "sim_steps", "scene": "panda", "steps": steps, "steps_per_s": panda,
          "ratio_vs_empty": panda / empty})
    busy_world(world)
    busy = steps_per_s(world, steps)
    emit({"bench": "sim_steps", "scene": "panda_objects", "bodies": len(world.bodies), "steps": steps,
          "steps_per_s": busy, "ratio_vs_empty": busy / empty})


def bench_rendering(world: World, sizes: list[int], repeats: int) -> None:
    """Renders/s per camera and size in the busy scene (the hand moved so that the wrist view is busy)."""
    busy_world(world)
    first: dict[str, float] = {}
    for size in sizes:
        renderer = Renderer(size=size)
        for camera in CAMERA_NAMES:
            renderer.render(world, camera)  # warm-up (first render allocates buffers)
            t0 = time.perf_counter()
            for _ in range(repeats):
                renderer.render(world, camera)
            rate = repeats / (time.perf_counter() - t0)
            first.setdefault(camera, rate)
            emit({"bench": "render", "camera": camera, "size": size, "repeats": repeats, "renders_per_s": rate,
                  "ratio_vs_first_size": rate / first[camera], "renderer": renderer.renderer_name})


def bench_episodes(world: World, task_spec: str, seeds: int, render_size: int) -> None:
    """Seconds per nominal episode per task, the success rate, and the render cost of seed 0."""
    renderer = Renderer(size=render_size)
    t_all = time.perf_counter()
    total_seconds, total_episodes, total_ok = 0.0, 0, 0
    for task in select_tasks(task_spec):
        seconds, steps, ok = [], [], 0
        render_s = 0.0
        for seed in range(seeds):
            t0 = time.perf_counter()
            rollout = run_episode(world, task, seed)
            seconds.append(time.perf_counter() - t0)
            steps.append(rollout.num_steps)
            ok += int(rollout.success)
            if seed == 0:
                t0 = time.perf_counter()
                rollout.render(renderer, CAMERA_NAMES)
                render_s = time.perf_counter() - t0
            rollout.release()
        total_seconds += sum(seconds)
        total_episodes += seeds
        total_ok += ok
        emit({"bench": "episode", "task": task.name, "seeds": seeds, "keyframes": len(task.keyframes),
              "steps_mean": float(np.mean(steps)), "seconds_per_episode": float(np.mean(seconds)),
              "seconds_max": float(np.max(seconds)), "success_rate": ok / seeds,
              "render_seconds_seed0": render_s, "render_size": render_size, "frames": len(task.keyframes) + 1,
              "cameras": len(CAMERA_NAMES)})
    emit({"bench": "episodes_total", "episodes": total_episodes, "seconds": total_seconds,
          "seconds_per_episode": total_seconds / max(1, total_episodes),
          "success_rate": total_ok / max(1, total_episodes), "wall_s": time.perf_counter() - t_all})


def main(argv: list[str] | None = None) -> int:
    """Parse the options and run the selected parts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="sim steps per stepping measurement (default 3000)")
    parser.add_argument("--sizes", default="128,256", help="comma-separated image sizes (default 128,256)")
    parser.add_argument("--render-repeats", type=int, default=20, help="renders per camera and size (default 20)")
    parser.add_argument("--seeds", type=int, default=3, help="seeds per task for the episode timings (default 3)")
    parser.add_argument("--tasks", default="all", help="comma-separated task names or 'all' (default all)")
    parser.add_argument("--skip", default="", help="parts to skip: any of steps,render,episodes (comma-separated)")
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    skip = {s.strip() for s in args.skip.split(",") if s.strip()}
    if args.seeds < 1 or args.steps < 1 or args.render_repeats < 1 or not sizes:
        parser.error("--seeds, --steps and --render-repeats must be >= 1, and --sizes non-empty")
    t0 = time.perf_counter()
    world = World()
    try:
        if "steps" not in skip:
            bench_stepping(world, args.steps)
        if "render" not in skip:
            bench_rendering(world, sizes, args.render_repeats)
        if "episodes" not in skip:
            bench_episodes(world, args.tasks, args.seeds, max(sizes))
    finally:
        world.close()
    emit({"bench": "wall", "seconds": time.perf_counter() - t0})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
