"""Rerun recordings of episodes: a thin drawer over the replay model (:mod:`failgen_core.replay`).

One recording per episode (``application_id="failatlas"``, ``recording_id`` = the episode id), on a
``step`` timeline (simulation step) and a ``time`` timeline (seconds); grids and QA texts also on a
``subtask`` timeline. Entities:

- ``world/robot/<link>``: the Panda's link poses per step (forward kinematics of the recorded joint
  positions), each with its meshes (collision meshes by default: 0.4 MB instead of 9 MB).
- ``world/table``, ``world/bodies/<body>/<link>``: boxes / cylinders / spheres of every object and
  fixture link, posed per step (fixture joints applied).
- ``world/ee``: the end-effector pose per step; ``world/ee_path``: its path, coloured by sub-task;
  ``world/nominal/ee_path``: the nominal episode's path as a faint ghost and where the two diverge.
- ``world/keyframes/k<k>``: keyframe targets (perturbed ones red, labelled with type and
  parameters, the nominal target beside them).
- ``world/cameras/<camera>``: each camera's pose at every frame; ``.../image``: its pinhole and its JPEG
  image at every frame.
- ``grid``: the QA grid of each sub-task; ``qa/question``, ``qa/ground_truth``, ``qa/curated``,
  ``qa/predictions``: text documents per sub-task; ``episode``: the episode's metadata.
- ``scalars/...``: gripper opening and command, joint positions, the held body when recorded.

``rerun-sdk`` is an optional dependency (``pip install 'failatlas[rerun]'``); it is imported by the
functions here, never at module import. Writing never raises into a caller that asks it not to
(:func:`try_save_episode`), e.g. the generator's ``--rerun`` recordings.
"""

from __future__ import annotations

import io
import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from failgen_core.replay import EpisodeReplay, divergence_step, matrix_to_quat, read_episode

INSTALL_HINT = "Rerun is not installed: pip install 'failatlas[rerun]' (rerun-sdk==0.41.0)"
APPLICATION_ID = "failatlas"
PERTURBED_RGBA = (230, 40, 40, 255)
NOMINAL_RGBA = (150, 150, 150, 110)
SUBTASK_COLORS = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (148, 103, 189), (140, 86, 75),
                  (227, 119, 194), (23, 190, 207), (188, 189, 34))


class RerunUnavailableError(ImportError):
    """rerun-sdk is not installed."""


def import_rerun() -> Any:
    """The ``rerun`` module, or :class:`RerunUnavailableError` with the install command."""
    try:
        import rerun
    except ImportError as exc:
        raise RerunUnavailableError(INSTALL_HINT) from exc
    return rerun


@dataclass(frozen=True)
class CuratedQA:
    """A QA pair's effective values from the store (after corrections)."""

    label: str
    explanation: str
    failure_type: str
    review_status: str  # unreviewed, accepted, corrected, rejected
    updated_by: str | None = None
    updated_at: str | None = None


@dataclass(frozen=True)
class PredictionText:
    """One prediction run's answer for a QA pair."""

    run: str  # run name (or id)
    text: str
    label: str | None
    correct: bool | None
    scores: dict[str, float | None] = field(default_factory=dict)  # metric -> value, when scored


@dataclass(frozen=True)
class EpisodeExtras:
    """What a store adds to an episode (optional): curated labels and predictions per sub-task."""

    curated: dict[int, CuratedQA] = field(default_factory=dict)
    predictions: dict[int, list[PredictionText]] = field(default_factory=dict)


@dataclass(frozen=True)
class RerunOptions:
    """What to put into a recording."""

    jpeg_quality: int = 80  # camera images and grids are logged as JPEG
    robot_meshes: str = "collision"  # "collision" (0.4 MB), "visual" (9 MB) or "none" (link axes only)
    images: bool = True  # camera images at frames
    grids: bool = True  # QA grids on the subtask timeline


# ----------------------------------------------------------------------------- helpers
def _rgba255(rgba: Sequence[float]) -> tuple[int, int, int, int]:
    return tuple(int(round(max(0.0, min(1.0, float(c))) * 255)) for c in rgba)  # type: ignore[return-value]


def _quat(rot: np.ndarray) -> list[float]:
    return [float(v) for v in matrix_to_quat(rot)]


def _time_indexes(rr: Any, episode: EpisodeReplay, rows: np.ndarray | None = None) -> list[Any]:
    rows = np.arange(episode.num_steps) if rows is None else rows
    return [rr.TimeColumn("step", sequence=episode.steps[rows]),
            rr.TimeColumn("time", duration=episode.t[rows].astype(np.float64))]


def _set_step(rec: Any, episode: EpisodeReplay, row: int) -> None:
    rec.set_time("step", sequence=int(episode.steps[row]))
    rec.set_time("time", duration=float(episode.t[row]))


def _send_poses(rec: Any, rr: Any, entity: str, episode: EpisodeReplay, poses: np.ndarray) -> None:
    """(n, 4, 4) world poses of an entity on the step/time timelines."""
    rec.send_columns(entity, indexes=_time_indexes(rr, episode),
                     columns=rr.Transform3D.columns(translation=poses[:, :3, 3], mat3x3=poses[:, :3, :3]))


def _jpeg(rr: Any, path: Path, quality: int) -> Any:
    from PIL import Image

    with Image.open(path) as im:
        rgb = np.asarray(im.convert("RGB"))
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="JPEG", quality=quality)
    return rr.EncodedImage(contents=buf.getvalue(), media_type="image/jpeg")


def _log_visuals(rec: Any, rr: Any, entity: str, link: Any) -> None:
    """A link's primitives, in the link frame, as static geometry."""
    boxes = [v for v in link.visuals if v.shape == "box"]
    cylinders = [v for v in link.visuals if v.shape == "cylinder"]
    spheres = [v for v in link.visuals if v.shape == "sphere"]
    for j, v in enumerate(w for w in link.visuals if w.shape == "mesh" and w.vertices is not None):
        m = np.array(v.link_from_visual)
        rec.log(f"{entity}/mesh{j}", rr.Mesh3D(vertex_positions=v.vertices @ m[:3, :3].T + m[:3, 3],
                                               triangle_indices=v.faces, albedo_factor=_rgba255(v.rgba)), static=True)
    if boxes:
        rec.log(f"{entity}/boxes", rr.Boxes3D(
            centers=[np.array(v.link_from_visual)[:3, 3] for v in boxes],
            half_sizes=[[s / 2 for s in v.size] for v in boxes],
            quaternions=[_quat(np.array(v.link_from_visual)[:3, :3]) for v in boxes],
            colors=[_rgba255(v.rgba) for v in boxes], fill_mode="solid"), static=True)
    if cylinders:
        rec.log(f"{entity}/cylinders", rr.Cylinders3D(
            centers=[np.array(v.link_from_visual)[:3, 3] for v in cylinders],
            lengths=[v.length for v in cylinders], radii=[v.radius for v in cylinders],
            quaternions=[_quat(np.array(v.link_from_visual)[:3, :3]) for v in cylinders],
            colors=[_rgba255(v.rgba) for v in cylinders], fill_mode="solid"), static=True)
    if spheres:
        rec.log(f"{entity}/spheres", rr.Ellipsoids3D(
            centers=[np.array(v.link_from_visual)[:3, 3] for v in spheres],
            half_sizes=[[v.radius] * 3 for v in spheres],
            colors=[_rgba255(v.rgba) for v in spheres], fill_mode="solid"), static=True)


def _strips_by_subtask(episode: EpisodeReplay, positions: np.ndarray) -> tuple[list[np.ndarray], list[Any]]:
    subtasks = np.array([episode.subtask_of_row(i) for i in range(episode.num_steps)])
    strips, colors = [], []
    start = 0
    for i in range(1, episode.num_steps + 1):
        if i == episode.num_steps or subtasks[i] != subtasks[start]:
            end = min(i + 1, episode.num_steps)  # overlap one point so the strips join
            strips.append(positions[start:end])
            colors.append(SUBTASK_COLORS[int(subtasks[start]) % len(SUBTASK_COLORS)])
            start = i
    return strips, colors


# ----------------------------------------------------------------------------- the drawer
def log_episode(
    rec: Any, episode: EpisodeReplay, *, nominal: EpisodeReplay | None = None,
    extras: EpisodeExtras | None = None, options: RerunOptions | None = None,
) -> None:
    """Log one episode into a recording stream (see the module docstring for the entities).

    Args:
        rec: a ``rerun.RecordingStream``.
        episode: the episode to draw.
        nominal: its nominal source episode, for the ghost path and the divergence marker.
        extras: curated labels and predictions from a store.
        options: what to include.
    """
    rr = import_rerun()
    options = options or RerunOptions()
    extras = extras or EpisodeExtras()
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    _log_robot(rec, rr, episode, options)
    _log_bodies(rec, rr, episode)
    _log_paths(rec, rr, episode, nominal)
    _log_keyframes(rec, rr, episode)
    if options.images:
        _log_cameras(rec, rr, episode, options)
    _log_qa(rec, rr, episode, extras, options)
    _log_scalars(rec, rr, episode)


def _log_robot(rec: Any, rr: Any, episode: EpisodeReplay, options: RerunOptions) -> None:
    robot = episode.robot
    poses = robot.link_poses_batch(episode.q)
    meshes = robot.mesh_files(kind=options.robot_meshes) if options.robot_meshes != "none" else {}
    for link in robot.link_names:
        entity = f"world/robot/{link}"
        _send_poses(rec, rr, entity, episode, poses[link])
        for j, (path, local) in enumerate(meshes.get(link, [])):
            rec.log(f"{entity}/mesh{j}", rr.Transform3D(translation=local[:3, 3], quaternion=_quat(local[:3, :3])),
                    static=True)
            albedo = (60, 60, 60, 255) if "finger" in link or link == "panda_hand" else (235, 235, 235, 255)
            rec.log(f"{entity}/mesh{j}", rr.Asset3D(path=path, albedo_factor=albedo), static=True)


def _log_bodies(rec: Any, rr: Any, episode: EpisodeReplay) -> None:
    table = episode.table
    world_from_table = table.world_from_base(0)
    rec.log("world/table", rr.Transform3D(translation=world_from_table[:3, 3], quaternion=_quat(world_from_table[:3, :3])),
            static=True)
    _log_visuals(rec, rr, "world/table", table.links[0])
    for body in episode.bodies:
        poses = body.link_poses_all()
        for link in body.links:
            entity = f"world/bodies/{body.name}/{link.name}"
            _send_poses(rec, rr, entity, episode, poses[link.name])
            _log_visuals(rec, rr, entity, link)


def _log_paths(rec: Any, rr: Any, episode: EpisodeReplay, nominal: EpisodeReplay | None) -> None:
    rec.send_columns("world/ee", indexes=_time_indexes(rr, episode),
                     columns=rr.Transform3D.columns(translation=episode.ee_pos, quaternion=episode.ee_quat))
    rec.log("world/ee", rr.TransformAxes3D(0.05), static=True)
    strips, colors = _strips_by_subtask(episode, episode.ee_pos)
    rec.log("world/ee_path", rr.LineStrips3D(strips, colors=colors, radii=0.002,
                                             labels=[f"sub-task {episode.subtask_of_row(0) + i}" for i in range(len(strips))],
                                             show_labels=False), static=True)
    if nominal is None:
        return
    rec.log("world/nominal/ee_path", rr.LineStrips3D([nominal.ee_pos], colors=[NOMINAL_RGBA], radii=0.0015,
                                                     labels=[f"nominal {nominal.episode_id}"], show_labels=False),
            static=True)
    step = divergence_step(episode, nominal)
    if step is not None:
        row = episode.row_of_step(step)
        rec.log("world/nominal/divergence", rr.Points3D([episode.ee_pos[row]], colors=[PERTURBED_RGBA], radii=0.008,
                                                        labels=[f"diverges at step {step}"]), static=True)


def _log_keyframes(rec: Any, rr: Any, episode: EpisodeReplay) -> None:
    for kf in episode.keyframes:
        entity = f"world/keyframes/k{kf.k}"
        color = PERTURBED_RGBA if kf.perturbed else (*SUBTASK_COLORS[kf.k % len(SUBTASK_COLORS)], 255)
        rec.log(entity, rr.Points3D([kf.target_pos], colors=[color], radii=0.01 if kf.perturbed else 0.007,
                                    labels=[kf.label]), static=True)
        if kf.perturbed:
            rec.log(f"{entity}/nominal", rr.Points3D([kf.nominal_pos], colors=[NOMINAL_RGBA], radii=0.007,
                                                     labels=[f"k{kf.k} nominal"]), static=True)
            rec.log(f"{entity}/offset", rr.LineStrips3D([[kf.nominal_pos, kf.target_pos]], colors=[PERTURBED_RGBA],
                                                        radii=0.0015), static=True)


def _log_cameras(rec: Any, rr: Any, episode: EpisodeReplay, options: RerunOptions) -> None:
    for name, cam in episode.cameras.items():
        entity = f"world/cameras/{name}"  # its pose (world_from_camera) per frame; the pinhole and image below
        rec.log(f"{entity}/image", rr.Pinhole(image_from_camera=cam.intrinsics, resolution=[cam.width, cam.height],
                                              camera_xyz=rr.ViewCoordinates.RDF, image_plane_distance=0.12),
                static=True)
        for f, row in enumerate(episode.frame_rows):
            _set_step(rec, episode, row)
            pose = cam.at_frame(f)
            rec.log(entity, rr.Transform3D(translation=pose[:3, 3], quaternion=_quat(pose[:3, :3])))
            path = episode.images.get((name, f))
            if path is not None:
                rec.log(f"{entity}/image", _jpeg(rr, path, options.jpeg_quality))
    rec.reset_time()


def _qa_texts(episode: EpisodeReplay, k: int, extras: EpisodeExtras) -> dict[str, str]:
    item = next((q for q in episode.qa if q.subtask == k), None)
    if item is None:
        return {}
    texts = {"qa/question": item.question,
             "qa/ground_truth": f"label: {item.label}\n\n{item.explanation}"}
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


def _log_qa(rec: Any, rr: Any, episode: EpisodeReplay, extras: EpisodeExtras, options: RerunOptions) -> None:
    params = json.dumps(episode.params, sort_keys=True)
    info = (f"episode {episode.episode_id}\ntask: {episode.task}  seed: {episode.seed}\n"
            f"failure: {episode.failure_type} ({episode.failure_mode}) at keyframe {episode.failure_keyframe}\n"
            f"params: {params}\nfailed sub-task: {episode.failed_subtask}  success: {episode.success}\n"
            f"nominal episode: {episode.source_episode_id}\nkeyframes:\n"
            + "\n".join(f"  {kf.label}" + ("  (perturbed)" if kf.perturbed else "") for kf in episode.keyframes))
    rec.log("episode", rr.TextDocument(info, media_type=rr.MediaType.TEXT), static=True)
    for kf in episode.keyframes:
        rec.reset_time()
        rec.set_time("subtask", sequence=kf.k)
        row = episode.row_of_step(kf.step_index)
        _set_step(rec, episode, row)
        item = next((q for q in episode.qa if q.subtask == kf.k), None)
        if options.grids and item is not None and item.grid_file.exists():
            rec.log("grid", _jpeg(rr, item.grid_file, max(options.jpeg_quality, 90)))
        for entity, text in _qa_texts(episode, kf.k, extras).items():
            rec.log(entity, rr.TextDocument(text, media_type=rr.MediaType.TEXT))
    rec.reset_time()


def _log_scalars(rec: Any, rr: Any, episode: EpisodeReplay) -> None:
    idx = _time_indexes(rr, episode)
    rec.send_columns("scalars/gripper/opening_m", indexes=idx,
                     columns=rr.Scalars.columns(scalars=episode.q[:, 7] + episode.q[:, 8]))
    rec.send_columns("scalars/gripper/command_m", indexes=idx,
                     columns=rr.Scalars.columns(scalars=2.0 * episode.gripper_command))
    for j, name in enumerate(episode.robot.joint_names[:7]):
        rec.send_columns(f"scalars/joints/{name}", indexes=idx, columns=rr.Scalars.columns(scalars=episode.q[:, j]))
    rec.send_columns("scalars/active_keyframe", indexes=idx,
                     columns=rr.Scalars.columns(scalars=episode.active_keyframe.astype(np.float64)))
    held = _held_column(episode)
    if held is not None:
        rec.send_columns("scalars/held", indexes=idx, columns=rr.Scalars.columns(scalars=held))


def _held_column(episode: EpisodeReplay) -> np.ndarray | None:
    """1 while the hand holds a body, 0 otherwise, when steps.parquet records it (a ``held*`` column)."""
    for name, values in episode.extra_steps.items():
        if name.startswith("held"):
            arr = np.asarray(values)
            if arr.dtype.kind in "biuf":
                return (np.nan_to_num(arr.astype(np.float64), nan=-1) >= 0).astype(np.float64) \
                    if arr.dtype.kind in "iu" else arr.astype(np.float64)
            return np.array([1.0 if v not in (None, "", "none") else 0.0 for v in arr])
    return None


def episode_blueprint(episode: EpisodeReplay) -> Any:
    """The layout: 3D scene and scalars left; cameras, grid and texts right; the step timeline."""
    import rerun.blueprint as rrb

    cameras = [rrb.Spatial2DView(origin=f"/world/cameras/{c}/image", name=c) for c in episode.cameras]
    texts = rrb.Tabs(*[rrb.TextDocumentView(origin=f"/{e}", name=e.split("/")[-1])
                       for e in ("qa/question", "qa/ground_truth", "qa/curated", "qa/predictions", "episode")])
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(origin="/world", name="scene"),
                         rrb.TimeSeriesView(origin="/scalars", name="scalars"), row_shares=[3, 1]),
            rrb.Vertical(rrb.Horizontal(*cameras) if cameras else rrb.TextDocumentView(origin="/episode"),
                         rrb.Spatial2DView(origin="/grid", name="grid"), texts, row_shares=[1, 2, 1]),
            column_shares=[3, 2]),
        rrb.TimePanel(timeline="step"),
        collapse_panels=False,
    )


def new_recording(episode: EpisodeReplay) -> Any:
    """A recording stream for one episode (no log-time timeline, so files are reproducible)."""
    rr = import_rerun()
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=episode.episode_id)
    rec.set_log_time_enabled(False) if hasattr(rec, "set_log_time_enabled") else None
    rec.send_recording_name(f"{episode.task} seed {episode.seed} {episode.failure_type}")
    return rec


def save_episode(
    path: Path, episode: EpisodeReplay, *, nominal: EpisodeReplay | None = None,
    extras: EpisodeExtras | None = None, options: RerunOptions | None = None,
) -> Path:
    """Write one episode's recording to ``path`` (an .rrd file) with its blueprint."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = new_recording(episode)
    rec.save(path, default_blueprint=episode_blueprint(episode))
    log_episode(rec, episode, nominal=nominal, extras=extras, options=options)
    rec.flush()
    rec.disconnect()
    return path


class ViewerUnreachableError(RuntimeError):
    """A live viewer did not take the recording in time."""


def stream_episode(
    episode: EpisodeReplay, *, spawn: bool = False, connect_url: str | None = None,
    nominal: EpisodeReplay | None = None, extras: EpisodeExtras | None = None, options: RerunOptions | None = None,
    timeout_s: float = 30.0,
) -> None:
    """Send one episode to a live viewer: a spawned one, or one listening at ``connect_url``.

    Raises:
        ViewerUnreachableError: the data was not delivered within ``timeout_s``.
    """
    rec = new_recording(episode)
    blueprint = episode_blueprint(episode)
    where = "the spawned viewer" if spawn else (connect_url or "the default viewer address")
    try:
        if spawn:
            rec.spawn(default_blueprint=blueprint)
        else:
            rec.connect_grpc(connect_url, default_blueprint=blueprint)
        log_episode(rec, episode, nominal=nominal, extras=extras, options=options)
        rec.flush(timeout_sec=timeout_s)
    except RerunUnavailableError:
        raise
    except Exception as exc:  # noqa: BLE001 - the SDK raises plain exceptions on sink failures
        raise ViewerUnreachableError(f"could not send episode {episode.episode_id} to {where} within "
                                     f"{timeout_s:g} s ({type(exc).__name__}: {exc})") from None


def read_with_nominal(root: Path, episode_id: str, *, shard_id: str | None = None) -> tuple[EpisodeReplay, EpisodeReplay | None]:
    """An episode and its nominal source episode (None for a nominal one or when it cannot be read)."""
    episode = read_episode(root, episode_id, shard_id=shard_id)
    nominal = None
    if episode.source_episode_id:
        try:
            nominal = read_episode(root, episode.source_episode_id, shard_id=episode.shard_id)
        except ValueError:
            nominal = None
    return episode, nominal


def try_save_episode(path: Path, root: Path, episode_id: str, *, shard_id: str | None = None,
                     options: RerunOptions | None = None) -> str | None:
    """Like :func:`save_episode` from a dataset folder, but never raises: returns an error text or None."""
    try:
        episode, nominal = read_with_nominal(root, episode_id, shard_id=shard_id)
        save_episode(path, episode, nominal=nominal, options=options)
        return None
    except Exception as exc:  # noqa: BLE001 - logging must never break the caller
        return f"rerun recording of {episode_id} failed: {type(exc).__name__}: {exc}"


class ShardRecorder:
    """Writes a recording per kept episode of each finished shard (``failatlas generate --rerun DIR``).

    Call :meth:`record_shard` with each finished shard id; problems are counted and printed to
    stderr, never raised.
    """

    def __init__(self, root: Path, out_dir: Path, *, options: RerunOptions | None = None) -> None:
        self.root = Path(root)
        self.out_dir = Path(out_dir)
        self.options = options
        self.written = 0
        self.failed = 0
        self.available = True
        try:
            import_rerun()
        except RerunUnavailableError as exc:
            self.available = False
            print(f"--rerun: {exc}; no recordings are written", file=sys.stderr)

    def record_shard(self, shard_id: str) -> None:
        """Write the recordings of one finished shard's episodes (never raises)."""
        if not self.available:
            return
        try:
            import pyarrow.parquet as pq

            table = pq.read_table(self.root / "shards" / shard_id / "episodes.parquet", columns=["episode_id", "task"])
            rows = table.to_pylist()
        except Exception as exc:  # noqa: BLE001
            self.failed += 1
            print(f"--rerun: cannot list the episodes of shard {shard_id}: {exc}", file=sys.stderr)
            return
        for row in rows:
            path = self.out_dir / row["task"] / f"{row['episode_id']}.rrd"
            error = try_save_episode(path, self.root, row["episode_id"], shard_id=shard_id, options=self.options)
            if error is None:
                self.written += 1
            else:
                self.failed += 1
                print(f"--rerun: {error}", file=sys.stderr)


__all__ = [
    "CuratedQA", "EpisodeExtras", "INSTALL_HINT", "PredictionText", "RerunOptions", "RerunUnavailableError",
    "ShardRecorder", "ViewerUnreachableError", "episode_blueprint", "import_rerun", "log_episode", "read_with_nominal", "save_episode",
    "stream_episode", "try_save_episode",
]
