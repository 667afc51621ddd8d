"""The 3D world of a recording: the robot, the table and bodies, the end-effector path and its
nominal ghost, the keyframes and the cameras (entities under ``world/``).

Colours come from :mod:`explorer.viewing.palette`, labels from :mod:`explorer.viewing.numbering`
and the robot's meshes from :func:`explorer.viewing.robot_meshes`: the browser draws the same.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from explorer.rerun.common import (
    RerunOptions,
    jpeg,
    opaque,
    quat,
    rgba255,
    send_poses,
    set_step,
    time_indexes,
)
from explorer.viewing import palette
from explorer.viewing.numbering import keyframe_text, step_text, subtask_text
from explorer.viewing.robot import robot_meshes
from failgen_core.dataset.replay import EpisodeReplay, Link, divergence_step

PERTURBED_RGBA = opaque(palette.PERTURBED_RGB)
NOMINAL_RGBA = opaque(palette.GHOST_RGB, palette.GHOST_ALPHA)
NOMINAL_TARGET_RGBA = opaque(palette.NOMINAL_TARGET_RGB)
DIVERGENCE_RGBA = opaque(palette.DIVERGENCE_RGB)


def log_visuals(rec: Any, rr: Any, entity: str, link: Link) -> None:
    """A link's primitives, in the link frame, as static geometry."""
    boxes = [v for v in link.visuals if v.shape == "box"]
    cylinders = [v for v in link.visuals if v.shape == "cylinder"]
    spheres = [v for v in link.visuals if v.shape == "sphere"]
    for j, v in enumerate(w for w in link.visuals if w.shape == "mesh" and w.vertices is not None):
        m = np.array(v.link_from_visual)
        rec.log(f"{entity}/mesh{j}", rr.Mesh3D(vertex_positions=v.vertices @ m[:3, :3].T + m[:3, 3],
                                               triangle_indices=v.faces, albedo_factor=rgba255(v.rgba)), static=True)
    if boxes:
        rec.log(f"{entity}/boxes", rr.Boxes3D(
            centers=[np.array(v.link_from_visual)[:3, 3] for v in boxes],
            half_sizes=[[s / 2 for s in v.size] for v in boxes],
            quaternions=[quat(np.array(v.link_from_visual)[:3, :3]) for v in boxes],
            colors=[rgba255(v.rgba) for v in boxes], fill_mode="solid"), static=True)
    if cylinders:
        rec.log(f"{entity}/cylinders", rr.Cylinders3D(
            centers=[np.array(v.link_from_visual)[:3, 3] for v in cylinders],
            lengths=[v.length for v in cylinders], radii=[v.radius for v in cylinders],
            quaternions=[quat(np.array(v.link_from_visual)[:3, :3]) for v in cylinders],
            colors=[rgba255(v.rgba) for v in cylinders], fill_mode="solid"), static=True)
    if spheres:
        rec.log(f"{entity}/spheres", rr.Ellipsoids3D(
            centers=[np.array(v.link_from_visual)[:3, 3] for v in spheres],
            half_sizes=[[v.radius] * 3 for v in spheres],
            colors=[rgba255(v.rgba) for v in spheres], fill_mode="solid"), static=True)


def strips_by_subtask(episode: EpisodeReplay, positions: np.ndarray) -> tuple[list[np.ndarray], list[int]]:
    """The path cut where the sub-task changes: (strips, the sub-task of each strip)."""
    subtasks = np.array([episode.subtask_of_row(i) for i in range(episode.num_steps)])
    strips, owners = [], []
    start = 0
    for i in range(1, episode.num_steps + 1):
        if i == episode.num_steps or subtasks[i] != subtasks[start]:
            end = min(i + 1, episode.num_steps)  # overlap one point so the strips join
            strips.append(positions[start:end])
            owners.append(int(subtasks[start]))
            start = i
    return strips, owners


def log_robot(rec: Any, rr: Any, episode: EpisodeReplay, options: RerunOptions) -> None:
    """The robot's link poses per step, each link with its meshes."""
    robot = episode.robot
    poses = robot.link_poses_batch(episode.q)
    meshes = robot_meshes(robot, options.robot_meshes) if options.robot_meshes != "none" else {}  # type: ignore[arg-type]
    for link in robot.link_names:
        entity = f"world/robot/{link}"
        send_poses(rec, rr, entity, episode, poses[link])
        for j, mesh in enumerate(meshes.get(link, ())):
            local = mesh.link_from_mesh
            rec.log(f"{entity}/mesh{j}", rr.Transform3D(translation=local[:3, 3], quaternion=quat(local[:3, :3])),
                    static=True)
            rec.log(f"{entity}/mesh{j}", rr.Asset3D(path=mesh.path, albedo_factor=opaque(mesh.rgb)), static=True)


def log_bodies(rec: Any, rr: Any, episode: EpisodeReplay) -> None:
    """The table (static) and every body's links posed per step."""
    table = episode.table
    world_from_table = table.world_from_base(0)
    rec.log("world/table", rr.Transform3D(translation=world_from_table[:3, 3], quaternion=quat(world_from_table[:3, :3])),
            static=True)
    log_visuals(rec, rr, "world/table", table.links[0])
    for body in episode.bodies:
        poses = body.link_poses_all()
        for link in body.links:
            entity = f"world/bodies/{body.name}/{link.name}"
            send_poses(rec, rr, entity, episode, poses[link.name])
            log_visuals(rec, rr, entity, link)


def log_paths(rec: Any, rr: Any, episode: EpisodeReplay, nominal: EpisodeReplay | None) -> None:
    """The end-effector pose per step, its path by sub-task, and the nominal ghost path."""
    rec.send_columns("world/ee", indexes=time_indexes(rr, episode),
                     columns=rr.Transform3D.columns(translation=episode.ee_pos, quaternion=episode.ee_quat))
    rec.log("world/ee", rr.TransformAxes3D(0.05), static=True)
    strips, owners = strips_by_subtask(episode, episode.ee_pos)
    rec.log("world/ee_path", rr.LineStrips3D(strips, colors=[opaque(palette.subtask_rgb(k)) for k in owners],
                                             radii=0.002, labels=[subtask_text(k) for k in owners],
                                             show_labels=False), static=True)
    if nominal is None:
        return
    rec.log("world/nominal/ee_path", rr.LineStrips3D([nominal.ee_pos], colors=[NOMINAL_RGBA], radii=0.0015,
                                                     labels=[f"nominal {nominal.episode_id}"], show_labels=False),
            static=True)
    step = divergence_step(episode, nominal)
    if step is not None:
        row = episode.row_of_step(step)
        rec.log("world/nominal/divergence", rr.Points3D([episode.ee_pos[row]], colors=[DIVERGENCE_RGBA], radii=0.008,
                                                        labels=[f"diverges at {step_text(step)}"]), static=True)


def log_keyframes(rec: Any, rr: Any, episode: EpisodeReplay) -> None:
    """Each keyframe's target, coloured by its sub-task (the perturbed one red, its nominal beside it)."""
    for kf in episode.keyframes:
        entity = f"world/keyframes/k{kf.k}"
        color = PERTURBED_RGBA if kf.perturbed else opaque(palette.subtask_rgb(kf.k))
        rec.log(entity, rr.Points3D([kf.target_pos], colors=[color], radii=0.01 if kf.perturbed else 0.007,
                                    labels=[keyframe_text(kf)]), static=True)
        if kf.perturbed:
            rec.log(f"{entity}/nominal", rr.Points3D([kf.nominal_pos], colors=[NOMINAL_TARGET_RGBA], radii=0.007,
                                                     labels=[f"{subtask_text(kf.k)} nominal"]), static=True)
            rec.log(f"{entity}/offset", rr.LineStrips3D([[kf.nominal_pos, kf.target_pos]], colors=[NOMINAL_TARGET_RGBA],
                                                        radii=0.0015), static=True)


def log_cameras(rec: Any, rr: Any, episode: EpisodeReplay, options: RerunOptions) -> None:
    """Each camera's pose, pinhole and image at every frame."""
    for name, cam in episode.cameras.items():
        entity = f"world/cameras/{name}"  # its pose (world_from_camera) per frame; the pinhole and image below
        rec.log(f"{entity}/image", rr.Pinhole(image_from_camera=cam.intrinsics, resolution=[cam.width, cam.height],
                                              camera_xyz=rr.ViewCoordinates.RDF, image_plane_distance=0.12),
                static=True)
        for f, row in enumerate(episode.frame_rows):
            set_step(rec, episode, row)
            pose = cam.at_frame(f)
            rec.log(entity, rr.Transform3D(translation=pose[:3, 3], quaternion=quat(pose[:3, :3])))
            path = episode.images.get((name, f))
            if path is not None:
                rec.log(f"{entity}/image", jpeg(rr, path, options.jpeg_quality))
    rec.reset_time()
