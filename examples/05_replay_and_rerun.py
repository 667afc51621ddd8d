"""Read a generated failure episode with the simulator-free replay model and write it as a Rerun file.

    python examples/05_replay_and_rerun.py --out data/example_replay --image-size 64
    rerun data/example_replay/episode.rrd        # open it in the Rerun viewer (pip install 'failatlas[rerun]')
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pyarrow.parquet as pq

from failgen_core.dataset.replay import divergence_step, read_episode
from failgen_core.generation import GenerationOptions, run_generation


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("data/example_replay"))
    parser.add_argument("--task", default="open_drawer")
    parser.add_argument("--image-size", type=int, default=128)
    args = parser.parse_args()
    root = args.out.resolve()
    print(run_generation(GenerationOptions(root=root, tasks=(args.task,), seeds=1, types=("translation_x", "grasp"),
                                           image_size=args.image_size)).line())
    shard = next(p for p in sorted((root / "shards").iterdir()) if not p.name.startswith("."))
    rows = pq.read_table(shard / "episodes.parquet").to_pylist()
    failure = next(r for r in rows if r["failure_type"] != "none")

    episode = read_episode(root, failure["episode_id"])  # the dataset folder alone: no store, no pybullet
    nominal = read_episode(root, episode.source_episode_id)
    print(f"episode {episode.episode_id}: {episode.task}, {episode.failure_type}, {episode.num_steps} steps")
    for body in episode.bodies:
        print(f"  body {body.name} ({body.kind}): links {[link.name for link in body.links]}, "
              f"{sum(len(link.visuals) for link in body.links)} visuals, joint at the end {body.joint[-1]:.3f}")
    for kf in episode.keyframes:
        print(f"  {kf.label:<40} steps {kf.step_index}-{kf.end_step}{'  (perturbed)' if kf.perturbed else ''}")
    print(f"  frames at steps {list(episode.frame_steps)}; cameras {list(episode.cameras)}")
    print(f"  leaves the nominal path at step {divergence_step(episode, nominal)}")

    try:
        from explorer.rerun import save_episode
    except ImportError:
        return
    try:
        path = save_episode(root / "episode.rrd", episode, nominal=nominal)
    except ImportError as exc:  # rerun-sdk is optional
        print(exc)
        return
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
