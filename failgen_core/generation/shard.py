"""One shard: the nominal episode and every failure variant of one (task, seed), written atomically."""

from __future__ import annotations

import time
import traceback
from collections import Counter
from pathlib import Path
from typing import Any

from failgen_core.dataset import ids
from failgen_core.dataset.records import GENERATOR_VERSION, ErrorRecord
from failgen_core.dataset.shards import commit_shard, is_complete, temporary_shard_folder
from failgen_core.failures.config import (
    FailureConfig,
    enumerate_variants,
    failure_config_for,
    sample_params,
)
from failgen_core.failures.types import make_injection
from failgen_core.generation.keep import KeptEpisode, ShardWriter, keep_episode
from failgen_core.generation.options import ShardJob, ShardSummary
from failgen_core.generation.plan import load_task
from failgen_core.generation.resources import world_for


def shard_done(root: Path, shard_id: str) -> bool:
    """Whether a complete shard is on disk (the rename happens only after everything is written)."""
    return is_complete(root / "shards" / shard_id)


def generate_shard(job: ShardJob) -> ShardSummary:
    """Run one shard: the nominal episode, then every failure variant; write it atomically.

    A failure rollout is kept when the task predicate is false, the perturbation was physically
    meaningful (:func:`failgen_core.outcomes.invalid_reason`) and a sub-task's measured outcome fails;
    its ``failed_subtask`` is the first measured failure, ``failure_keyframe`` the injected keyframe.
    """
    from failgen_core.episode import run_episode
    from failgen_core.outcomes import invalid_reason, measure, realised_perturbation, recording_from_rollout

    options = job.options
    root = options.root
    summary = ShardSummary(job.shard_id, job.task, job.seed)
    if shard_done(root, job.shard_id):
        summary.skipped = True
        return summary
    t_start = time.perf_counter()
    task = load_task(job.task_ref or job.task)
    config: FailureConfig = failure_config_for(task, Path(options.failures_dir) if options.failures_dir else None)
    variants = enumerate_variants(config, task, set(options.types))
    summary.planned = 1 + len(variants)
    writer = ShardWriter(job)
    world = world_for(options.robot_visual)
    discarded: Counter[str] = Counter()
    kept: Counter[str] = Counter()

    nominal_id = ids.episode_id(task.name, job.seed, None, GENERATOR_VERSION)
    try:
        rollout = run_episode(world, task, job.seed)
    except Exception as exc:  # noqa: BLE001 - an item that raises is data
        writer.errors.append(_error_record(job, None, exc))
        rollout = None
    if rollout is not None:
        summary.sim_seconds += rollout.sim_seconds
    if rollout is None or not rollout.success:
        if rollout is not None:
            rollout.release()
            discarded["none:-:nominal_failed"] += 1
        discarded["all:-:nominal_failed"] += len(variants)
        summary.errored = len(writer.errors)
    else:
        nominal_outcome = measure(recording_from_rollout(rollout))
        if nominal_outcome.failed_subtask is not None:
            summary.nominal_rule_failures += 1
        nominal = KeptEpisode(nominal_id, "none", None, None, None, {}, None, outcome=nominal_outcome)
        summary.render_seconds += keep_episode(writer, rollout, nominal, task=task, seed=job.seed, options=options)
        kept["none"] += 1
        for variant in variants:
            spec = variant.key()
            params = sample_params(variant, task, job.seed)
            injection = make_injection(variant.failure_type, variant.keyframe, params)
            try:
                rollout = run_episode(world, task, job.seed, injection)
            except Exception as exc:  # noqa: BLE001
                writer.errors.append(_error_record(job, spec, exc))
                continue
            summary.sim_seconds += rollout.sim_seconds
            if rollout.success:
                rollout.release()
                discarded[f"{variant.failure_type}:{variant.keyframe}:not_broken"] += 1
                continue
            recording = recording_from_rollout(rollout)
            reason = rollout.discard_reason or invalid_reason(
                recording, variant.failure_type, injection.params, variant.keyframe)
            outcome = measure(recording) if reason is None else None
            if outcome is not None and outcome.failed_subtask is None:
                reason = "no_measured_failure"
            if reason is not None or outcome is None:
                rollout.release()
                discarded[f"{variant.failure_type}:{variant.keyframe}:{reason}"] += 1
                continue
            measured = realised_perturbation(recording, variant.failure_type, variant.keyframe)
            measured["outcome"] = outcome.failure_message
            if outcome.failed_subtask != variant.keyframe:
                summary.failed_differs += 1
            eid = ids.episode_id(task.name, job.seed, spec, GENERATOR_VERSION)
            failure = KeptEpisode(eid, variant.failure_type, variant.keyframe, outcome.failed_subtask, spec,
                                  injection.params, nominal_id, outcome=outcome, measured=measured)
            summary.render_seconds += keep_episode(writer, rollout, failure, task=task, seed=job.seed, options=options)
            kept[variant.failure_type] += 1
    summary.kept = sum(kept.values())
    summary.discarded = sum(discarded.values())
    summary.errored = len(writer.errors)
    summary.kept_by_type = dict(sorted(kept.items()))
    summary.discarded_by = dict(sorted(discarded.items()))
    summary.seconds = round(time.perf_counter() - t_start, 3)
    summary.sim_seconds = round(summary.sim_seconds, 3)
    summary.render_seconds = round(summary.render_seconds, 3)
    _commit_shard(root, job.shard_id, writer, summary)
    return summary


def _error_record(job: ShardJob, spec: dict[str, Any] | None, exc: BaseException) -> ErrorRecord:
    tail = "".join(traceback.format_exception(exc)[-4:])[-3000:]
    return ErrorRecord(spec=spec, exception=f"{type(exc).__name__}: {exc}", traceback_tail=tail,
                       extra={"shard_id": job.shard_id, "task": job.task, "seed": job.seed})


def _commit_shard(root: Path, shard_id: str, writer: ShardWriter, summary: ShardSummary) -> None:
    shards = root / "shards"
    tmp = temporary_shard_folder(shards, shard_id)
    writer.write(tmp, summary)
    commit_shard(tmp, shards / shard_id)

