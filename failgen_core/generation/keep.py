"""Keeping an episode: render its frames, record its grids' checksums, turn the rollout into the shard's records.

The grids are not written unless ``GenerationOptions.store_grids`` asks for it: a reader composes one
from the frames (:func:`failgen_core.grid.composed_grid_file`), byte for byte the grid written before.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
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
    image_checksum,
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


@dataclass
class RenderedFrames:
    """Frames of an episode, per camera in frame order: images, calibrations and (once encoded) PNG bytes."""

    images: dict[str, list[np.ndarray]]
    calibrations: dict[str, list[Any]]
    png: dict[str, list[bytes]] = field(default_factory=dict)
    grids: list[bytes] = field(default_factory=list)  # the sub-task grids' PNG bytes, once made

    def head(self, n: int) -> RenderedFrames:
        """The first ``n`` frames."""
        return RenderedFrames({c: v[:n] for c, v in self.images.items()}, {c: v[:n] for c, v in self.calibrations.items()},
                              {c: v[:n] for c, v in self.png.items()})

    def then(self, other: RenderedFrames) -> RenderedFrames:
        """These frames followed by ``other``'s; PNG bytes for the leading frames that have them."""
        cams = list(self.images) or list(other.images)
        png: dict[str, list[bytes]] = {}
        for c in cams:
            head, tail = self.png.get(c, []), other.png.get(c, [])
            complete = len(head) == len(self.images.get(c, []))
            png[c] = head + tail if complete and len(tail) == len(other.images.get(c, [])) else list(head)
        return RenderedFrames({c: self.images.get(c, []) + other.images.get(c, []) for c in cams},
                              {c: self.calibrations.get(c, []) + other.calibrations.get(c, []) for c in cams}, png)


def render_rollout(rollout: Any, options: GenerationOptions) -> RenderedFrames:
    """Render the frames of a rollout that have a snapshot (all but its ``shared_frames``)."""
    from failgen_core.generation.scene_record import CalibrationLog

    calib_log = CalibrationLog(renderer_for(options.image_size, options.renderer))
    frames, _ = rollout.render(calib_log, tuple(options.cameras))
    return RenderedFrames(frames, {c: calib_log.per_camera.get(c, []) for c in options.cameras})


def keep_episode(writer: ShardWriter, rollout: Any, kept: KeptEpisode, *, task: TaskSpec, seed: int,
                 options: GenerationOptions, shared: RenderedFrames | None = None,
                 own: RenderedFrames | None = None, own_render_s: float = 0.0) -> tuple[float, RenderedFrames]:
    """Render and record a kept episode; returns the render seconds and its frames (PNG bytes included).

    Args:
        writer: the shard's rows.
        rollout: the episode.
        kept: what the shard decided about it.
        task: its task.
        seed: its seed.
        options: the generation options.
        shared: the nominal episode's frames, for a rollout whose first ``shared_frames`` frames are the
            nominal's (a failure forked from it).
        own: the rollout's own frames when they were rendered already (in the forked copy), taking
            ``own_render_s`` seconds; None renders them here.
    """
    episode_id, failure_type, failed_subtask = kept.episode_id, kept.failure_type, kept.failed_subtask
    params, measured = kept.params, kept.measured
    from failgen_core.grid import GRID_LAYOUT_FILE, encode_png, episode_grid_pngs
    from failgen_core.qa import AnswerContext, build_question, choose_paraphrase, label_for

    t0 = time.perf_counter()
    root = options.root
    from failgen_core.generation.scene_record import record_episode_scene

    if own is None:
        own = render_rollout(rollout, options)
    rollout.release()
    n_shared = rollout.shared_frames
    if n_shared:
        if shared is None:
            raise ValueError(f"episode {episode_id}: its first {n_shared} frames are the nominal's, which were not given")
        frames = shared.head(n_shared).then(own)
    else:
        frames = own
    cams = list(options.cameras)
    for cam in cams:
        have = frames.png.get(cam, [])
        frames.png[cam] = have + [encode_png(img) for img in frames.images[cam][len(have):]]
    image_dir = root / "images" / task.name / episode_id
    image_dir.mkdir(parents=True, exist_ok=True)
    record_episode_scene(image_dir, rollout, frames.calibrations)  # scene.json: geometry, frames, calibrations
    for cam in cams:
        for f, data in enumerate(frames.png[cam]):
            (image_dir / f"{cam}_{f}.png").write_bytes(data)
    calib = {c: frames.calibrations[c][0] for c in cams if frames.calibrations.get(c)}
    (image_dir / "cameras.json").write_text(json.dumps({c: asdict(v) for c, v in calib.items()}, sort_keys=True))
    k_count = len(task.keyframes)
    # The grids are composed from the frames whenever they are needed (failgen_core.grid.composed_grid_file);
    # their checksums are recorded now, so a damaged frame still fails the grid's integrity check.
    layout = {"camera_order": cams, "num_frames": k_count + 1}
    (image_dir / GRID_LAYOUT_FILE).write_text(json.dumps(layout, sort_keys=True))
    # Grid j shows frames 0..j+1: with all of them the nominal's, it is the nominal's grid j.
    known = shared.grids[:max(0, n_shared - 1)] if n_shared and shared is not None else []
    grid_pngs = episode_grid_pngs(frames.images, camera_order=cams, num_frames=k_count + 1, known=known)
    frames.grids = grid_pngs
    grid_rel = [f"grids/{task.name}/{episode_id}/{k}.png" for k in range(k_count)]
    if options.store_grids:
        for rel, data in zip(grid_rel, grid_pngs, strict=True):
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_bytes(data)
    render_s = time.perf_counter() - t0 + own_render_s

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
            grid_path=grid_rel[k], camera_order=",".join(options.cameras),
            shard_id=shard_id, grid_sha256=image_checksum(grid_pngs[k]),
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
    return render_s, frames


def _outcome_json(outcome: Any, measured: dict[str, Any] | None, answer_templates: list[str] | None = None) -> str:
    """EpisodeRecord.outcome: the measured sub-task outcomes, the realised perturbation and, per sub-task,
    the template each descriptive answer was written from."""
    if outcome is None:
        return "{}"
    data = json.loads(outcome.to_json())
    data["answer_templates"] = list(answer_templates or [])
    data["realised"] = {k: v for k, v in (measured or {}).items() if k != "outcome"}
    return json.dumps(data, sort_keys=True, separators=(",", ":"))

