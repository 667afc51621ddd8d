"""The QA side of a recording: the grid and texts of each sub-task (``grid``, ``qa/...`` on the
``subtask`` timeline), the episode's metadata (``episode``) and the scalars (``scalars/...``)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from explorer.rerun.common import EpisodeExtras, RerunOptions, jpeg, set_step, time_indexes
from explorer.viewing.numbering import keyframe_text, subtask_text
from failgen_core.dataset.replay import EpisodeReplay


def qa_texts(episode: EpisodeReplay, k: int, extras: EpisodeExtras) -> dict[str, str]:
    """The text documents of sub-task ``k`` (0-based): question, ground truth, curation, predictions."""
    item = next((q for q in episode.qa if q.subtask == k), None)
    if item is None:
        return {}
    texts = {"qa/question": item.question,
             "qa/ground_truth": f"{subtask_text(k, len(episode.keyframes))}\nlabel: {item.label}\n\n{item.explanation}"}
    cur = extras.curated.get(k)
    if cur is None:
        texts["qa/curated"] = "not curated (no store, or the pair was never reviewed)"
    else:
        who = f" by {cur.updated_by} at {cur.updated_at}" if cur.updated_by else ""
        texts["qa/curated"] = (f"status: {cur.review_status}{who}\nlabel: {cur.label}\n"
                               f"failure type: {cur.failure_type}\n\n{cur.explanation}")
    preds = extras.predictions.get(k, [])
    if preds:
        lines = []
        for p in preds:
            verdict = "" if p.correct is None else (" (correct)" if p.correct else " (wrong)")
            scored = ", ".join(f"{m} {v:.3f}" for m, v in sorted(p.scores.items()) if v is not None)
            lines.append(f"[{p.run}] {p.label or '?'}{verdict}: {p.text}" + (f"\n  scores: {scored}" if scored else ""))
        texts["qa/predictions"] = "\n\n".join(lines)
    else:
        texts["qa/predictions"] = "no predictions"
    return texts


def episode_text(episode: EpisodeReplay) -> str:
    """The ``episode`` document: ids, failure, parameters, outcome and the keyframes."""
    params = json.dumps(episode.params, sort_keys=True)
    at = "-" if episode.failure_keyframe is None else subtask_text(episode.failure_keyframe)
    failed = "-" if episode.failed_subtask is None else subtask_text(episode.failed_subtask)
    return (f"episode {episode.episode_id}\ntask: {episode.task}  seed: {episode.seed}\n"
            f"failure: {episode.failure_type} ({episode.failure_mode}) at {at}\n"
            f"params: {params}\nfailed: {failed}  success: {episode.success}\n"
            f"nominal episode: {episode.source_episode_id}\nkeyframes:\n"
            + "\n".join(f"  {keyframe_text(kf)}" + ("  (perturbed)" if kf.perturbed else "") for kf in episode.keyframes))


def log_qa(rec: Any, rr: Any, episode: EpisodeReplay, extras: EpisodeExtras, options: RerunOptions) -> None:
    """The episode document, and each sub-task's grid and texts at its first step."""
    rec.log("episode", rr.TextDocument(episode_text(episode), media_type=rr.MediaType.TEXT), static=True)
    for kf in episode.keyframes:
        rec.reset_time()
        rec.set_time("subtask", sequence=kf.k)
        row = episode.row_of_step(kf.step_index)
        set_step(rec, episode, row)
        item = next((q for q in episode.qa if q.subtask == kf.k), None)
        if options.grids and item is not None and item.grid_file.exists():
            rec.log("grid", jpeg(rr, item.grid_file, max(options.jpeg_quality, 90)))
        for entity, text in qa_texts(episode, kf.k, extras).items():
            rec.log(entity, rr.TextDocument(text, media_type=rr.MediaType.TEXT))
    rec.reset_time()


def log_scalars(rec: Any, rr: Any, episode: EpisodeReplay) -> None:
    """Gripper opening and command, joint positions, the active keyframe and the held body per step."""
    idx = time_indexes(rr, episode)
    rec.send_columns("scalars/gripper/opening_m", indexes=idx,
                     columns=rr.Scalars.columns(scalars=episode.q[:, 7] + episode.q[:, 8]))
    rec.send_columns("scalars/gripper/command_m", indexes=idx,
                     columns=rr.Scalars.columns(scalars=2.0 * episode.gripper_command))
    for j, name in enumerate(episode.robot.joint_names[:7]):
        rec.send_columns(f"scalars/joints/{name}", indexes=idx, columns=rr.Scalars.columns(scalars=episode.q[:, j]))
    rec.send_columns("scalars/active_keyframe", indexes=idx,
                     columns=rr.Scalars.columns(scalars=episode.active_keyframe.astype(np.float64)))
    held = held_column(episode)
    if held is not None:
        rec.send_columns("scalars/held", indexes=idx, columns=rr.Scalars.columns(scalars=held))


def held_column(episode: EpisodeReplay) -> np.ndarray | None:
    """1 while the hand holds a body, 0 otherwise, when steps.parquet records it (a ``held*`` column)."""
    for name, values in episode.extra_steps.items():
        if name.startswith("held"):
            arr = np.asarray(values)
            if arr.dtype.kind in "biuf":
                return (np.nan_to_num(arr.astype(np.float64), nan=-1) >= 0).astype(np.float64) \
                    if arr.dtype.kind in "iu" else arr.astype(np.float64)
            return np.array([1.0 if v not in (None, "", "none") else 0.0 for v in arr])
    return None
