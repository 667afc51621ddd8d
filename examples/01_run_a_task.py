"""Run the nominal demo of one task and inject one failure, then print what the physics recorded.

    python examples/01_run_a_task.py --task pick_and_lift --seed 0
"""

from __future__ import annotations

import argparse

import numpy as np

from failgen_core.episode import run_episode
from failgen_core.failures.types import make_injection
from failgen_core.outcomes import measure, recording_from_rollout
from failgen_core.sim.world import World
from failgen_core.tasks.library import get_task


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="pick_and_lift")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    task = get_task(args.task)
    world = World()
    nominal = run_episode(world, task, args.seed)
    print(f"{task.name} seed {args.seed}: nominal success={nominal.success}, {nominal.num_steps} steps")
    nominal.release()
    grasp_k = next((k for k, kf in enumerate(task.keyframes) if kf.gripper == "close"), 0)
    failed = run_episode(world, task, args.seed, make_injection("grasp", grasp_k, {"object": None}))
    ee_z = failed.steps["ee_pos"][:, 2]
    print(f"grasp failure at keyframe {grasp_k}: success={failed.success}, "
          f"highest gripper point {float(np.max(ee_z)):.3f} m")
    outcome = measure(recording_from_rollout(failed))  # what the recorded state shows, sub-task by sub-task
    print(f"measured: sub-task {outcome.failed_subtask} failed: {outcome.failure_message}")
    failed.release()
    world.close()


if __name__ == "__main__":
    main()
