"""The verified generation pipeline (FailGen): plan, shards, workers, resume.

Plan = tasks x seeds; one shard per (task, seed) holds the nominal episode and every failure
variant of the task's failure config (types x allowed keyframes) for that seed, so that every
failure episode links to its nominal episode in the same shard. A failure episode is kept only if
the task predicate is false after the rollout plus settling; the nominal must succeed or the
shard's failures are not attempted. Discarded attempts are counted per (type, keyframe, reason).

A shard is written under ``shards/.tmp-<id>-<pid>`` and renamed when complete; a finished shard
is skipped on rerun. Ids are deterministic (DESIGN.md section 3).
"""

from __future__ import annotations

import json
import os
import shutil
import time
import traceback
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from failgen_core import ids
from failgen_core.dataset.shards import commit_shard, is_complete, temporary_shard_folder, write_shard
from failgen_core.errors import GenerationError, InputFileError
from failgen_core.executors import Executor, LocalExecutor
from failgen_core.failures.config import (
    FailureConfig,
    dump_config,
    enumerate_variants,
    failure_config_for,
    sample_params,
)
from failgen_core.failures.types import FAILURE_MODES, FAILURE_TYPES, make_injection
from failgen_core.records import (
    GENERATOR_VERSION,
    EpisodeRecord,
    KeyframeRecord,
    ObjectPoseRecord,
    QARecord,
    StepRecord,
    columns_table,
    file_checksum,
)
from failgen_core.tasks.schema import TaskSpec

DEFAULT_CAMERAS = ("front", "overhead", "wrist")


@dataclass(frozen=True)
class GenerationOptions:
    """What to generate and how (everything that changes the output is part of the shard id)."""

    root: Path  # dataset folder
    tasks: tuple[str, ...]  # task names or YAML paths
    seeds: int = 3  # seeds 0..seeds-1
    types: tuple[str, ...] = FAILURE_TYPES  # failure types to inject
    cameras: tuple[str, ...] = DEFAULT_CAMERAS  # grid rows, top to bottom
    image_size: int = 256  # pixels (square)
    templates: str | None = None  # answer template YAML; None = packaged default
    failures_dir: str | None = None  # directory of failure configs; None = packaged library
    renderer: str = "tiny"  # "tiny" (CPU) or "egl"; resolve "auto" with sim.camera.resolve_renderer first
    robot_visual: str = "light"  # Panda meshes in images: "light" (fast) or "detailed" (see sim.world.panda_urdf)
    workers: int = 1
    shard_index: int = 0
    num_shards: int = 1


@dataclass(frozen=True)
class ShardJob:
    """One unit of work: (task, seed) with its options."""

    shard_id: str
    task: str  # task name
    seed: int
    options: GenerationOptions
    task_ref: str = ""  # what the user named: a library name or a YAML path


@dataclass
class ShardSummary:
    """What a shard did (also the shard.json manifest)."""

    shard_id: str
    task: str
    seed: int
    planned: int = 0
    kept: int = 0
    discarded: int = 0
    errored: int = 0
    kept_by_type: dict[str, int] = field(default_factory=dict)
    discarded_by: dict[str, int] = field(default_factory=dict)  # "type:keyframe:reason" -> count
    # Reasons: not_broken (the task still succeeded), nominal_failed, and the physical-meaning checks of
    # failgen_core.outcomes.invalid_reason (slip_not_fired, wrong_object_held, unexplained_motion, ...).
    failed_differs: int = 0  # kept failures whose measured failed sub-task is not the injected keyframe
    nominal_rule_failures: int = 0  # nominal episodes (kept: their predicate holds) with a failing outcome rule
    seconds: float = 0.0
    sim_seconds: float = 0.0
    render_seconds: float = 0.0
    skipped: bool = False  # already complete on disk


# ----------------------------------------------------------------------------- per-process state
_STATE: dict[str, Any] = {}


def _world(robot_visual: str = "light") -> Any:
    key = ("world", robot_visual)
    if key not in _STATE:
        from failgen_core.sim.world import World

        _STATE[key] = World(robot_visual=robot_visual)
    return _STATE[key]


def _renderer(size: int, kind: str) -> Any:
    key = ("renderer", size, kind)
    if key not in _STATE:
        from failgen_core.sim.camera import Renderer

        _STATE[key] = Renderer(size=size, renderer=kind)
    return _STATE[key]


def _templates(path: str | None) -> Any:
    key = ("templates", path)
    if key not in _STATE:
        from failgen_core.qa import load_templates

        _STATE[key] = load_templates(path)
    return _STATE[key]


# ----------------------------------------------------------------------------- planning
def _task(name: str) -> TaskSpec:
    from failgen_core.tasks.library import get_task

    return get_task(name)


def _file_hash(path: Path | None) -> str | None:
    if path is None or not path.exists():
        return None
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def _task_file(name: str) -> Path:
    from failgen_core.tasks.library import task_paths

    path = Path(name)
    return path if path.suffix in (".yaml", ".yml") else task_paths()[name]


def _config_file(task: TaskSpec, options: GenerationOptions) -> Path | None:
    from failgen_core.failures.config import LIBRARY_DIR, config_path_for

    path = config_path_for(task.name, Path(options.failures_dir) if options.failures_dir else LIBRARY_DIR)
    return path if path.exists() else None


def plan_shards(options: GenerationOptions) -> list[ShardJob]:
    """Every shard of the plan (all of them; ``select`` picks this process's share)."""
    jobs = []
    templates_hash = _file_hash(Path(options.templates)) if options.templates else "default"
    for name in options.tasks:
        task = _task(name)
        inputs = {
            "task_file": _file_hash(_task_file(name)),
            "failure_config": _file_hash(_config_file(task, options)),
            "types": sorted(options.types),
            "cameras": list(options.cameras),
            "image_size": options.image_size,
            "templates": templates_hash,
            "renderer": options.renderer,
            "robot_visual": options.robot_visual,
        }
        for seed in range(options.seeds):
            digest = ids.stable_hash("shard", task.name, seed, inputs, GENERATOR_VERSION, length=10)
            jobs.append(ShardJob(f"{task.name}-s{seed:04d}-{digest}", task.name, seed, options, task_ref=name))
    return jobs


def select(jobs: list[ShardJob], shard_index: int, num_shards: int) -> list[ShardJob]:
    """This array job's share: shards whose position in the sorted plan is ``index mod num_shards``."""
    if num_shards < 1 or not 0 <= shard_index < num_shards:
        raise GenerationError(f"shard_index must be in 0..{num_shards - 1} (num_shards {num_shards}), "
                              f"got {shard_index}")
    ordered = sorted(jobs, key=lambda j: j.shard_id)
    return [j for i, j in enumerate(ordered) if i % num_shards == shard_index]


# ----------------------------------------------------------------------------- dataset folder
def prepare_root(options: GenerationOptions, tasks: list[TaskSpec]) -> None:
    """Create the dataset folder: dataset.json (kept on rerun), task recipes and failure configs."""
    root = options.root
    for sub in ("tasks", "failures", "shards", "images", "grids"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    meta_path = root / "dataset.json"
    templates = _templates(options.templates)
    meta = {
        "generator_version": GENERATOR_VERSION,
        "created_at": datetime.now(UTC).isoformat(timespec="seconds"),
        "cameras": list(options.cameras),
        "image_size": [options.image_size, options.image_size],
        "renderer": options.renderer,
        "robot_visual": options.robot_visual,
        "template_set": {"name": templates.name, "source": str(templates.source)},
        "types": list(options.types),
    }
    if meta_path.exists():
        old = json.loads(meta_path.read_text())
        meta["created_at"] = old.get("created_at", meta["created_at"])
        for key in ("cameras", "image_size"):
            if old.get(key) != meta[key]:
                raise GenerationError(f"{meta_path}: {key} is {old.get(key)} but this run asks for {meta[key]}; "
                                      "use another dataset folder")
    _atomic_write(meta_path, json.dumps(meta, indent=2, sort_keys=True))
    for task, name in zip(tasks, options.tasks, strict=True):
        src = _task_file(name)
        _atomic_write(root / "tasks" / f"{task.name}.yaml", src.read_text())
        config = failure_config_for(task, Path(options.failures_dir) if options.failures_dir else None)
        _atomic_write(root / "failures" / f"{task.name}.yaml", dump_config(config))


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def shard_done(root: Path, shard_id: str) -> bool:
    """Whether a complete shard is on disk (the rename happens only after everything is written)."""
    return is_complete(root / "shards" / shard_id)


# ----------------------------------------------------------------------------- one episode
def _steps_table(episode_id: str, steps: dict[str, np.ndarray]) -> pa.Table:
    n = len(steps["step"])

    def fixed(arr: np.ndarray, width: int) -> pa.Array:
        return pa.FixedSizeListArray.from_arrays(pa.array(arr.astype(np.float32).reshape(-1)), width)

    return columns_table(StepRecord, {
        "episode_id": pa.array([episode_id] * n, pa.string()),
        "step": steps["step"], "t": steps["t"], "q": fixed(steps["q"], 9),
        "ee_pos": fixed(steps["ee_pos"], 3), "ee_quat": fixed(steps["ee_quat"], 4),
        "gripper_command": steps["gripper_command"], "active_keyframe": steps["active_keyframe"],
        "held": pa.array(steps["held"], pa.string()), "finger_contacts": pa.array(steps["finger_contacts"], pa.string()),
        "arm_contacts": pa.array(steps["arm_contacts"], pa.string()),
        "held_contacts": pa.array(steps["held_contacts"], pa.string()),
    })


def _objects_table(episode_id: str, objects: dict[str, Any]) -> pa.Table:
    m = len(objects["step"])

    def fixed(arr: np.ndarray, width: int) -> pa.Array:
        return pa.FixedSizeListArray.from_arrays(pa.array(arr.astype(np.float32).reshape(-1)), width)

    return columns_table(ObjectPoseRecord, {
        "episode_id": pa.array([episode_id] * m, pa.string()), "object": pa.array(objects["object"], pa.string()),
        "step": objects["step"], "pos": fixed(objects["pos"], 3), "quat": fixed(objects["quat"], 4),
        "joint": objects["joint"],
    })


class _ShardWriter:
    """Collects the rows of one shard and writes them under the temporary folder."""

    def __init__(self, job: ShardJob) -> None:
        self.job = job
        self.episodes: list[EpisodeRecord] = []
        self.keyframes: list[KeyframeRecord] = []
        self.qa: list[QARecord] = []
        self.steps: list[pa.Table] = []
        self.objects: list[pa.Table] = []
        self.errors: list[dict[str, Any]] = []

    def write(self, tmp: Path, summary: ShardSummary) -> None:
        write_shard(tmp, tables={
            "episodes.parquet": self.episodes,
            "keyframes.parquet": self.keyframes,
            "qa.parquet": self.qa,
            "steps.parquet": pa.concat_tables(self.steps) if self.steps else None,
            "objects.parquet": pa.concat_tables(self.objects) if self.objects else None,
        }, manifest=asdict(summary), errors=self.errors)


def _keep_episode(
    writer: _ShardWriter, rollout: Any, *, task: TaskSpec, seed: int, episode_id: str, failure_type: str,
    failure_keyframe: int | None, failed_subtask: int | None, spec: dict[str, Any] | None,
    params: dict[str, Any], source_episode_id: str | None, options: GenerationOptions,
    outcome: Any = None, measured: dict[str, Any] | None = None,
) -> float:
    """Render and record a kept episode; returns the render seconds."""
    from failgen_core.grid import save_episode_grids, save_grid_png
    from failgen_core.qa import AnswerContext, build_question, choose_paraphrase, label_for

    t0 = time.perf_counter()
    root = options.root
    from failgen_core.scene_record import CalibrationLog, record_episode_scene

    calib_log = CalibrationLog(_renderer(options.image_size, options.renderer))
    frames, calib = rollout.render(calib_log, tuple(options.cameras))
    rollout.release()
    image_dir = root / "images" / task.name / episode_id
    image_dir.mkdir(parents=True, exist_ok=True)
    record_episode_scene(image_dir, rollout, calib_log.per_camera)  # scene.json: geometry, frames, calibrations
    for cam in options.cameras:
        for f, image in enumerate(frames[cam]):
            save_grid_png(image, image_dir / f"{cam}_{f}.png")
    (image_dir / "cameras.json").write_text(json.dumps({c: asdict(v) for c, v in calib.items()}, sort_keys=True))
    k_count = len(task.keyframes)
    grid_dir = root / "grids" / task.name / episode_id
    grid_paths = save_episode_grids(frames, camera_order=list(options.cameras), num_frames=k_count + 1, out_dir=grid_dir)
    render_s = time.perf_counter() - t0

    texts = [choose_paraphrase(kf.subtask, seed=seed, subtask=j) for j, kf in enumerate(task.keyframes)]
    descriptions = {name: task.description_of(name) for name in task.body_names}
    templates = _templates(options.templates)
    shard_id = writer.job.shard_id
    mode = FAILURE_MODES.get(failure_type, "none")
    for k in range(k_count):
        label = label_for(k, failed_subtask)
        context = AnswerContext(
            subtask_text=texts[k], params=params, object_descriptions=descriptions, subtask_texts=texts,
            subtask=k, failed_subtask=failed_subtask,
            object=descriptions.get(task.keyframes[k].anchor),  # None for world / gripper anchors
            measured=measured or {},
        )
        explanation, terse = templates.answer_pair(label=label, failure_type=failure_type, context=context)
        question = build_question(task.keyframes[k].subtask, seed=seed, subtask=k,
                                  camera_order=list(options.cameras), num_frames=k_count + 1)
        writer.qa.append(QARecord(
            qa_id=ids.qa_id(episode_id, k), episode_id=episode_id, task=task.name, seed=seed, subtask=k,
            question=question, label=label, explanation=explanation, terse_explanation=terse,
            failure_type=failure_type, failure_mode=mode,
            grid_path=Path(grid_paths[k]).relative_to(root).as_posix(), camera_order=",".join(options.cameras),
            shard_id=shard_id, grid_sha256=file_checksum(grid_paths[k]),  # read back from the page cache: cheap
        ))
    for kf in rollout.keyframes:
        writer.keyframes.append(KeyframeRecord(episode_id=episode_id, **kf))
    writer.steps.append(_steps_table(episode_id, rollout.steps))
    writer.objects.append(_objects_table(episode_id, rollout.objects))
    from failgen_core.episode import scene_json

    writer.episodes.append(EpisodeRecord(
        episode_id=episode_id, task=task.name, seed=seed, failure_type=failure_type, failure_mode=mode,
        failure_keyframe=failure_keyframe, failed_subtask=failed_subtask,
        failure_spec=json.dumps(spec, sort_keys=True), params=json.dumps(params, sort_keys=True),
        source_episode_id=source_episode_id, success=rollout.success, num_keyframes=k_count,
        num_steps=rollout.num_steps, scene=scene_json(rollout.scene), shard_id=shard_id,
        generator_version=GENERATOR_VERSION, sim_seconds=round(rollout.sim_seconds, 4),
        render_seconds=round(render_s, 4), slip_step=rollout.slip_step,
        outcome=_outcome_json(outcome, measured),
    ))
    return render_s


def _outcome_json(outcome: Any, measured: dict[str, Any] | None) -> str:
    """EpisodeRecord.outcome: the measured sub-task outcomes plus the realised perturbation."""
    if outcome is None:
        return "{}"
    data = json.loads(outcome.to_json())
    data["realised"] = {k: v for k, v in (measured or {}).items() if k != "outcome"}
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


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
    task = _task(job.task_ref or job.task)
    config: FailureConfig = failure_config_for(task, Path(options.failures_dir) if options.failures_dir else None)
    variants = enumerate_variants(config, task, set(options.types))
    summary.planned = 1 + len(variants)
    writer = _ShardWriter(job)
    world = _world(options.robot_visual)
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
        summary.render_seconds += _keep_episode(
            writer, rollout, task=task, seed=job.seed, episode_id=nominal_id, failure_type="none",
            failure_keyframe=None, failed_subtask=None, spec=None, params={}, source_episode_id=None, options=options,
            outcome=nominal_outcome)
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
            summary.render_seconds += _keep_episode(
                writer, rollout, task=task, seed=job.seed, episode_id=eid, failure_type=variant.failure_type,
                failure_keyframe=variant.keyframe, failed_subtask=outcome.failed_subtask, spec=spec,
                params=injection.params, source_episode_id=nominal_id, options=options,
                outcome=outcome, measured=measured)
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


def _error_record(job: ShardJob, spec: dict[str, Any] | None, exc: BaseException) -> dict[str, Any]:
    tail = "".join(traceback.format_exception(exc)[-4:])[-3000:]
    return {"shard_id": job.shard_id, "task": job.task, "seed": job.seed, "spec": spec,
            "exception": f"{type(exc).__name__}: {exc}", "traceback_tail": tail}


def _commit_shard(root: Path, shard_id: str, writer: _ShardWriter, summary: ShardSummary) -> None:
    shards = root / "shards"
    tmp = temporary_shard_folder(shards, shard_id)
    writer.write(tmp, summary)
    commit_shard(tmp, shards / shard_id)


def clean_temporaries(root: Path) -> int:
    """Remove leftovers of interrupted shards; returns how many were removed."""
    count = 0
    for tmp in (root / "shards").glob(".tmp-*"):
        shutil.rmtree(tmp, ignore_errors=True)
        count += 1
    return count


def _refuse_stale_shards(root: Path, jobs: list[ShardJob]) -> None:
    """Refuse to mix shards of the same (task, seed) made from other inputs (task file, config, options).

    Their episodes would share ids with the new ones, and the store refuses duplicate episode ids.
    """
    if not (root / "shards").is_dir():
        return
    planned = {j.shard_id for j in jobs}
    prefixes = {f"{j.task}-s{j.seed:04d}-" for j in jobs}
    stale = sorted(p.name for p in (root / "shards").iterdir()
                   if not p.name.startswith(".") and p.name not in planned
                   and any(p.name.startswith(prefix) for prefix in prefixes))
    if stale:
        raise GenerationError(
            f"{root / 'shards'} already holds {len(stale)} shard(s) of the same tasks and seeds made from other "
            f"inputs (task file, failure config or options changed), e.g. {stale[0]}; write to a new dataset "
            "folder or remove those shards")


@dataclass
class RunSummary:
    """Totals of a generate run."""

    shards_planned: int = 0
    shards_skipped: int = 0
    shards_done: int = 0
    shards_failed: int = 0
    kept: int = 0
    discarded: int = 0
    errored: int = 0
    kept_by_type: Counter[str] = field(default_factory=Counter)
    seconds: float = 0.0
    failed_shards: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # inputs worth a word (tasks without a failure config)

    def add(self, shard_id: str, result: ShardSummary | None, error: Any) -> None:
        """Count one shard's outcome as an executor reported it (``error`` set when it raised)."""
        if error is not None or result is None:
            self.shards_failed += 1
            self.failed_shards.append(f"{shard_id}: {error.exception if error else 'no result'}")
        elif result.skipped:
            self.shards_skipped += 1
        else:
            self.shards_done += 1
            self.kept += result.kept
            self.discarded += result.discarded
            self.errored += result.errored
            self.kept_by_type.update(result.kept_by_type)

    def line(self) -> str:
        """The one-line summary printed at the end."""
        rate = self.kept / self.seconds if self.seconds > 0 else 0.0
        return (f"generated {self.kept} kept episodes ({self.discarded} discarded, {self.errored} errors) in "
                f"{self.shards_done} shards, {self.shards_skipped} already done, {self.shards_failed} failed; "
                f"{self.seconds:.1f} s, {rate:.2f} kept episodes/s")


def check_options(options: GenerationOptions) -> list[str]:
    """Validate every input of a run before anything is written; returns notes worth printing.

    Checks the numbers (seeds, workers, image size, shards), the cameras and failure types, that
    every task file, the template file and the failure-config folder can be read, and every
    failure config validates.

    Returns:
        One note per task that has no config in ``failures_dir`` (it gets the default: every
        failure type at every keyframe where it applies).

    Raises:
        GenerationError: a parameter is out of range or names something unknown.
        InputFileError: ``failures_dir`` is not a folder.
        TaskFileError / TemplateError: a task, failure config or template file cannot be used.
    """
    from failgen_core.failures.config import LIBRARY_DIR, config_path_for
    from failgen_core.sim.camera import CAMERAS, MAX_IMAGE_SIZE, MIN_IMAGE_SIZE

    if options.seeds < 1:
        raise GenerationError(f"seeds must be >= 1, got {options.seeds}")
    if options.workers < 1:
        raise GenerationError(f"workers must be >= 1, got {options.workers}")
    if not MIN_IMAGE_SIZE <= options.image_size <= MAX_IMAGE_SIZE:
        raise GenerationError(f"image_size must be within {MIN_IMAGE_SIZE}..{MAX_IMAGE_SIZE} pixels, "
                              f"got {options.image_size}")
    if options.num_shards < 1 or not 0 <= options.shard_index < options.num_shards:
        raise GenerationError(f"shard_index must be in 0..{options.num_shards - 1} (num_shards "
                              f"{options.num_shards}), got {options.shard_index}")
    bad = [c for c in options.cameras if c not in CAMERAS]
    if bad or not options.cameras or len(set(options.cameras)) != len(options.cameras):
        raise GenerationError(f"cameras: expected distinct names from {', '.join(CAMERAS)}, "
                              f"got {', '.join(options.cameras) or 'none'}")
    unknown = [t for t in options.types if t not in FAILURE_TYPES]
    if unknown or not options.types:
        raise GenerationError(f"types: unknown failure type(s) {', '.join(unknown) or '(none given)'}; "
                              f"known: {', '.join(FAILURE_TYPES)}")
    if not options.tasks:
        raise GenerationError("tasks: no task given")
    directory = Path(options.failures_dir) if options.failures_dir else None
    if directory is not None and not directory.is_dir():
        what = "does not exist" if not directory.exists() else "is not a folder"
        raise InputFileError(f"failure config folder {directory} {what}")
    tasks = [_task(n) for n in options.tasks]
    _templates(options.templates)  # raises TemplateError naming the file
    notes = []
    for task in tasks:
        if directory is not None and not config_path_for(task.name, directory).exists():
            packaged = config_path_for(task.name, LIBRARY_DIR).exists()
            notes.append(f"task {task.name}: no failure config {task.name}.yaml in {directory}; using the default "
                         "(every failure type at every keyframe where it applies)"
                         + (", not the packaged config" if packaged else ""))
        failure_config_for(task, directory)  # a broken config is refused now, not in a worker
    return notes


def run_generation(
    options: GenerationOptions, *, progress: Callable[[ShardSummary | None, RunSummary], None] | None = None,
    executor: Executor | None = None,
) -> RunSummary:
    """Generate this process's share of the plan into ``options.root``.

    Every input is checked first (:func:`check_options`); a refused run leaves no new folder behind.
    ``executor`` maps the shard jobs (default: the local process pool with ``options.workers``).

    Raises:
        FailAtlasError: an input cannot be used (see :func:`check_options`), or the dataset
            folder holds data of other inputs.
    """
    t0 = time.perf_counter()
    notes = check_options(options)
    tasks = [_task(n) for n in options.tasks]
    plan = plan_shards(options)
    _refuse_stale_shards(options.root, plan)  # before anything in ROOT is touched
    jobs = select(plan, options.shard_index, options.num_shards)
    created = not options.root.exists()
    try:
        prepare_root(options, tasks)
    except BaseException:
        if created:  # a refused run leaves no new folder behind
            shutil.rmtree(options.root, ignore_errors=True)
        raise
    clean_temporaries(options.root)
    run = RunSummary(shards_planned=len(jobs), notes=notes)
    todo = []
    for job in jobs:
        if shard_done(options.root, job.shard_id):
            run.shards_skipped += 1
        else:
            todo.append(job)
    executor = executor or LocalExecutor(workers=options.workers)
    for job, result, error in executor.map(generate_shard, todo):
        run.add(job.shard_id, result, error)
        run.seconds = time.perf_counter() - t0
        if progress is not None:
            progress(result, run)
    for job in todo:  # what a worker killed mid-shard left (its retry wrote the shard under another name)
        for tmp in (options.root / "shards").glob(f".tmp-{job.shard_id}-*"):
            shutil.rmtree(tmp, ignore_errors=True)
    run.seconds = time.perf_counter() - t0
    return run
