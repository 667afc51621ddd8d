"""Keeping an episode: render its frames and grids, and turn the rollout into the shard's records."""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from failgen_core.dataset import ids
from failgen_core.dataset.records import (
    GENERATOR_VERSION,
    EpisodeRecord,
    ErrorRecord,
    KeyframeRecord,
    ObjectPoseRecord,
    QARecord,
    StepRecord,
    columns_table,
    file_checksum,
)
from failgen_core.dataset.shards import write_shard
from failgen_core.failures.types import FAILURE_MODES
from failgen_core.generation.options import GenerationOptions, ShardJob, ShardSummary
from failgen_core.generation.resources import renderer_for, templates_for
from failgen_core.tasks.schema import TaskSpec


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


class ShardWriter:
    """Collects the rows of one shard and writes them under the temporary folder."""

    def __init__(self, job: ShardJob) -> None:
        self.job = job
        self.episodes: list[EpisodeRecord] = []
        self.keyframes: list[KeyframeRecord] = []
        self.qa: list[QARecord] = []
        self.steps: list[pa.Table] = []
        self.objects: list[pa.Table] = []
        self.errors: list[ErrorRecord] = []

    def write(self, tmp: Path, summary: ShardSummary) -> None:
        write_shard(tmp, tables={
            "episodes.parquet": self.episodes,
            "keyframes.parquet": self.keyframes,
            "qa.parquet": self.qa,
            "steps.parquet": pa.concat_tables(self.steps) if self.steps else None,
            "objects.parquet": pa.concat_tables(self.objects) if self.objects else None,
        }, manifest=asdict(summary), errors=self.errors)


@dataclass(frozen=True)
class KeptEpisode:
    """What the shard decided about a rollout it keeps (the rest is read from the rollout)."""

    episode_id: str
    failure_type: str  # "none" for the nominal episode
    failure_keyframe: int | None  # the injected keyframe (None: nominal)
    failed_subtask: int | None  # the first sub-task whose measured outcome fails (None: nominal)
    spec: dict[str, Any] | None  # the failure variant's key (None: nominal)
    params: dict[str, Any]  # the sampled perturbation
    source_episode_id: str | None  # the nominal episode of the same task and seed
    outcome: Any = None  # failgen_core.outcomes.Outcome of the rollout
    measured: dict[str, Any] | None = None  # the realised perturbation and the outcome message


def keep_episode(writer: ShardWriter, rollout: Any, kept: KeptEpisode, *, task: TaskSpec, seed: int,
                 options: GenerationOptions) -> float:
    """Render and record a kept episode; returns the render seconds."""
    episode_id, failure_type, failed_subtask = kept.episode_id, kept.failure_type, kept.failed_subtask
    params, measured = kept.params, kept.measured
    from failgen_core.grid import save_episode_grids, save_grid_png
    from failgen_core.qa import AnswerContext, build_question, choose_paraphrase, label_for

    t0 = time.perf_counter()
    root = options.root
    from failgen_core.generation.scene_record import CalibrationLog, record_episode_scene

    calib_log = CalibrationLog(renderer_for(options.image_size, options.renderer))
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
    templates = templates_for(options.templates)
    shard_id = writer.job.shard_id
    mode = FAILURE_MODES.get(failure_type, "none")
    answer_templates: list[str] = []  # which paraphrase each descriptive answer was written from
    for k in range(k_count):
        label = label_for(k, failed_subtask)
        context = AnswerContext(
            subtask_text=texts[k], params=params, object_descriptions=descriptions, subtask_texts=texts,
            subtask=k, failed_subtask=failed_subtask,
            object=descriptions.get(task.keyframes[k].anchor),  # None for world / gripper anchors
            measured=measured or {}, seed=seed,
        )
        explanation, template_id = templates.answer_choice(label=label, failure_type=failure_type, context=context)
        terse = templates.terse(label=label, failure_type=failure_type, context=context)
        answer_templates.append(template_id)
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
        failure_keyframe=kept.failure_keyframe, failed_subtask=failed_subtask,
        failure_spec=json.dumps(kept.spec, sort_keys=True), params=json.dumps(params, sort_keys=True),
        source_episode_id=kept.source_episode_id, success=rollout.success, num_keyframes=k_count,
        num_steps=rollout.num_steps, scene=scene_json(rollout.scene), shard_id=shard_id,
        generator_version=GENERATOR_VERSION, sim_seconds=round(rollout.sim_seconds, 4),
        render_seconds=round(render_s, 4), slip_step=rollout.slip_step,
        outcome=_outcome_json(kept.outcome, measured, answer_templates),
    ))
    return render_s


def _outcome_json(outcome: Any, measured: dict[str, Any] | None, answer_templates: list[str] | None = None) -> str:
    """EpisodeRecord.outcome: the measured sub-task outcomes, the realised perturbation and, per sub-task,
    the template each descriptive answer was written from."""
    if outcome is None:
        return "{}"
    data = json.loads(outcome.to_json())
    data["answer_templates"] = list(answer_templates or [])
    data["realised"] = {k: v for k, v in (measured or {}).items() if k != "outcome"}
    return json.dumps(data, sort_keys=True, separators=(",", ":"))

