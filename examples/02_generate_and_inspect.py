"""Generate a tiny failure dataset and print a few of its question-answer pairs.

    python examples/02_generate_and_inspect.py --out data/example --image-size 64
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pyarrow.parquet as pq

from failgen_core.generation import GenerationOptions, run_generation


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("data/example"))
    parser.add_argument("--task", default="push_button")
    parser.add_argument("--image-size", type=int, default=128)
    args = parser.parse_args()
    options = GenerationOptions(root=args.out.resolve(), tasks=(args.task,), seeds=1,
                                types=("grasp", "translation_z", "wrong_object"), image_size=args.image_size)
    summary = run_generation(options)
    print(summary.line())
    for shard in sorted((args.out / "shards").iterdir()):
        for row in pq.read_table(shard / "qa.parquet").to_pylist()[:6]:
            print(f"[{row['failure_type']:>13} k={row['subtask']}] {row['label']:>3}: {row['explanation']}")


if __name__ == "__main__":
    main()
