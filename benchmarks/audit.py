"""Audit a generated dataset's answers against its recorded steps, objects and keyframes.

    python benchmarks/audit.py DATASET [--json OUT]

Every claim an answer makes is recomputed from the shard's Parquet files (not from the stored
outcome JSON) and counted as checked / contradicted, per claim kind:

* ``yes_label``: a "Yes" pair whose sub-task the outcome rules (insertion, resting placement,
  friction holds) measure as failed;
* ``stated_angle``: a rotation answer's "N degrees" against the twist about the named axis of the
  keyframe the answer describes (the asked sub-task, or the earlier sub-task it names as the cause);
* ``asked_subtask``: a failure answer whose perturbation acted at an earlier sub-task names that
  sub-task (its head is about the asked sub-task, not the perturbed one);
* ``close_commanded``: "the gripper closed ..." only where a close was commanded at that keyframe;
* ``although_clause``: ", although an earlier sub-task had achieved it" only where an earlier
  sub-task's check measured the condition true;
* ``translation_head``: a translation head's distance is the realised offset only where that offset
  is at least 1 cm and along the largest axis;
* ``drawer_distance``: "N cm from the centre of the <drawer>" against the drawer's moving part;
* ``fixture_support``: no "off its support" for a fixture, no "approaching ... tilted";
* ``skeletons``: distinct failure answers once numbers are masked (checked = answers, contradicted =
  answers whose skeleton another answer already has).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

# Run as `python benchmarks/audit.py`, this folder comes first on sys.path and its store.py would shadow
# the store package; the repository root takes its place.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
sys.path.insert(0, str(_HERE.parent))

from annotations.physics_checks import _shard_recordings, _task_specs, answer_claims  # noqa: E402
from failgen_core.outcomes import measure  # noqa: E402

KINDS = ("yes_label", "stated_angle", "asked_subtask", "close_commanded", "although_clause", "translation_head",
         "drawer_distance", "fixture_support", "skeletons")
_NUMBER = re.compile(r"\d+(?:\.\d+)?")


def skeleton(text: str) -> str:
    """An answer with its numbers masked."""
    return _NUMBER.sub("#", text)


def audit(root: Path) -> dict[str, Counter[str]]:
    """Counts of checked / contradicted claims per kind over a dataset."""
    tasks = _task_specs(root)
    counts: dict[str, Counter[str]] = {kind: Counter() for kind in KINDS}
    skeletons: Counter[str] = Counter()
    for folder in sorted((root / "shards").iterdir()):
        if not (folder / "qa.parquet").is_file():
            continue
        episodes = pq.read_table(folder / "episodes.parquet").to_pylist()
        qa_rows = pq.read_table(folder / "qa.parquet").to_pylist()
        by_episode: dict[str, list[dict[str, Any]]] = defaultdict(list)
        for row in qa_rows:
            by_episode[row["episode_id"]].append(row)
        listed = [(e["episode_id"], e["task"], e["failure_type"], e["failure_keyframe"], e["params"]) for e in episodes]
        recordings = _shard_recordings(folder, tasks, listed)
        for ep in episodes:
            rec = recordings.get(ep["episode_id"])
            if rec is None or isinstance(rec, str):
                continue
            qas = sorted(by_episode[ep["episode_id"]], key=lambda r: r["subtask"])
            outcome = measure(rec)
            for qa in qas:
                if qa["label"] == "yes":
                    counts["yes_label"]["checked"] += 1
                    failed = outcome.failed_subtask
                    counts["yes_label"]["contradicted"] += failed is not None and int(qa["subtask"]) >= failed
                elif ep["failure_type"] != "none" and qa["subtask"] == ep["failed_subtask"]:
                    skeletons[skeleton(qa["explanation"])] += 1
            for claim in answer_claims(rec, outcome, ep, qas):
                counts[claim.kind]["checked"] += 1
                counts[claim.kind]["contradicted"] += claim.contradicted
    counts["skeletons"]["checked"] = sum(skeletons.values())
    counts["skeletons"]["contradicted"] = sum(skeletons.values()) - len(skeletons)
    return counts


def table(counts: dict[str, Counter[str]]) -> str:
    """A Markdown table of the counts."""
    lines = ["| claim kind | checked | contradicted |", "|---|---:|---:|"]
    for kind in KINDS:
        lines.append(f"| {kind} | {counts[kind]['checked']} | {counts[kind]['contradicted']} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--json", type=Path, default=None, help="also write the counts as JSON here")
    args = parser.parse_args(argv)
    counts = audit(args.dataset)
    print(table(counts))
    if args.json is not None:
        args.json.write_text(json.dumps({k: dict(v) for k, v in counts.items()}, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
