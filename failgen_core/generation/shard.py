"""One shard: the nominal episode and every failure variant of one (task, seed), written atomically."""

from __future__ import annotations

import dataclasses
import functools
import time
import traceback
from collections import Counter
from dataclasses import dataclass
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
from failgen_core.generation.fork import can_fork, run_forked
from failgen_core.generation.keep import (
    KeptEpisode,
    RenderedFrames,
    ShardWriter,
    keep_episode,
    render_rollout,
)
from failgen_core.generation.options import ShardJob, ShardSummary
from failgen_core.generation.plan import load_task
from failgen_core.generation.resources import world_for


def shard_done(root: Path, shard_id: str) -> bool:
    """Whether a complete shard is on disk (the rename happens only after everything is written)."""
    return is_complete(root / "shards" / shard_id)


@dataclass
class _Judged:
    """What became of a failure rollout: a discard key, or a kept episode (with its rollout)."""

    sim_seconds: float
    discard: str | None = None
    kept: KeptEpisode | None = None
    rollout: Any = None
    failed_differs: bool = False
    own: RenderedFrames | None = None  # its frames, when rendered in a forked copy
    render_seconds: float = 0.0
    error: ErrorRecord | None = None  # run_episode raised: its error record (made where it raised)
    crash: BaseException | None = None  # judging raised: re-raised in variant order


def _judge(job: ShardJob, task: Any, variant: Any, injection: Any, rollout: Any, nominal_id: str) -> _Judged:
    """Keep or discard a failure rollout (the rules of :func:`generate_shard`)."""
    from failgen_core.outcomes import invalid_reason, measure, realised_perturbation, recording_from_rollout

    judged = _Judged(rollout.sim_seconds)
    if rollout.success:
        rollout.release()
        judged.discard = f"{variant.failure_type}:{variant.keyframe}:not_broken"
        return judged
    recording = recording_from_rollout(rollout)
    reason = rollout.discard_reason or invalid_reason(recording, variant.failure_type, injection.params, variant.keyframe)
    outcome = measure(recording) if reason is None else None
    if outcome is not None and outcome.failed_subtask is None:
        reason = "no_measured_failure"
    if reason is not None or outcome is None:
        rollout.release()
        judged.discard = f"{variant.failure_type}:{variant.keyframe}:{reason}"
        return judged
    measured = realised_perturbation(recording, variant.failure_type, variant.keyframe)
    measured["outcome"] = outcome.failure_message
    judged.failed_differs = outcome.failed_subtask != variant.keyframe
    spec = variant.key()
    eid = ids.episode_id(task.name, job.seed, spec, GENERATOR_VERSION)
    judged.kept = KeptEpisode(eid, variant.failure_type, variant.keyframe, outcome.failed_subtask, spec,
                              injection.params, nominal_id, outcome=outcome, measured=measured)
    judged.rollout = rollout
    return judged


def _forked_variant(point: Any, job: ShardJob, task: Any, variant: Any, injection: Any, nominal_id: str) -> _Judged:
    """In a forked copy: continue the nominal run with the failure, judge it, render it when kept."""
    try:
        rollout = point.run(injection)
    except Exception as exc:  # noqa: BLE001 - an item that raises is data
        return _Judged(0.0, error=_error_record(job, variant.key(), exc))  # picklable, with this traceback
    judged = _judge(job, task, variant, injection, rollout, nominal_id)
    if judged.kept is not None:
        t0 = time.perf_counter()
        judged.own = render_rollout(rollout, job.options)
        judged.render_seconds = time.perf_counter() - t0
        rollout.release()
        # The parent has the same task and (in its world) the same scene: send the records only.
        judged.rollout = dataclasses.replace(rollout, task=None, world=None, frame_states=[])
    return judged


def _import_what_copies_use() -> None:
    """Import here what a forked failure imports lazily, or every copy pays for the import again."""
    import pyarrow.compute  # noqa: F401 - the outcome rules' tables

    from failgen_core.generation import scene_record  # noqa: F401 - the renderer's calibration log


def generate_shard(job: ShardJob) -> ShardSummary:
    """Run one shard: the nominal episode, then every failure variant; write it atomically.

    A failure rollout is kept when the task predicate is false, the perturbation was physically
    meaningful (:func:`failgen_core.outcomes.invalid_reason`) and a sub-task's measured outcome fails;
    its ``failed_subtask`` is the first measured failure, ``failure_keyframe`` the injected keyframe.

    Where the process may fork (:func:`failgen_core.generation.fork.can_fork`), each failure is forked
    from the nominal run as its first perturbed keyframe starts and rendered only from there (its
    earlier frames are the nominal's): the same records and images as re-simulating it from the start.
    """
    from failgen_core.episode import divergence_keyframe, nominal_plan, run_episode
    from failgen_core.outcomes import measure, recording_from_rollout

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
    forked: dict[int, _Judged] = {}
    on_keyframe = None
    if variants and can_fork(options.renderer):
        _import_what_copies_use()
        by_keyframe: dict[int, list[tuple[int, Any, Any]]] = {}
        for i, variant in enumerate(variants):
            injection = make_injection(variant.failure_type, variant.keyframe, sample_params(variant, task, job.seed))
            k = divergence_keyframe(task, injection, injection.reorder(nominal_plan(task)))
            by_keyframe.setdefault(k, []).append((i, variant, injection))

        def on_keyframe(point: Any) -> None:
            for i, variant, injection in by_keyframe.get(point.k, []):
                try:
                    forked[i] = run_forked(functools.partial(_forked_variant, point, job, task, variant, injection,
                                                             nominal_id))
                except Exception as exc:  # noqa: BLE001 - judging raised: raise it where a re-simulation would
                    forked[i] = _Judged(0.0, crash=exc)
    try:
        rollout = run_episode(world, task, job.seed, on_keyframe=on_keyframe)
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
        render_s, nominal_frames = keep_episode(writer, rollout, nominal, task=task, seed=job.seed, options=options)
        summary.render_seconds += render_s
        kept["none"] += 1
        for i, variant in enumerate(variants):
            spec = variant.key()
            if on_keyframe is not None:
                judged = forked[i]
                if judged.crash is not None:
                    raise judged.crash
            else:
                params = sample_params(variant, task, job.seed)
                injection = make_injection(variant.failure_type, variant.keyframe, params)
                try:
                    failure_rollout = run_episode(world, task, job.seed, injection)
                except Exception as exc:  # noqa: BLE001
                    judged = _Judged(0.0, error=_error_record(job, spec, exc))
                else:
                    judged = _judge(job, task, variant, injection, failure_rollout, nominal_id)
            if judged.error is not None:
                writer.errors.append(judged.error)
                continue
            summary.sim_seconds += judged.sim_seconds
            if judged.discard is not None:
                discarded[judged.discard] += 1
                continue
            assert judged.kept is not None
            summary.failed_differs += judged.failed_differs
            failure_rollout = judged.rollout
            if judged.own is not None:
                failure_rollout = dataclasses.replace(failure_rollout, task=task, world=world)
            render_s, _ = keep_episode(writer, failure_rollout, judged.kept, task=task, seed=job.seed, options=options,
                                       shared=nominal_frames, own=judged.own, own_render_s=judged.render_seconds)
            summary.render_seconds += render_s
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

