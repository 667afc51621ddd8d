"""The 3D replay of one episode in one tab's scene: robot, table, bodies, paths, keyframes, cameras.

Drawn from a :class:`failgen_core.dataset.replay.EpisodeReplay`, in the palette, numbering and robot of
:mod:`explorer.viewing` (the Rerun recordings use the same). The robot is built once per tab (it is
the expensive part). Every node an episode adds is kept, and all of them are removed before the
next episode is drawn: re-adding a parent node would keep children whose names the next episode
does not reuse (another task's bodies, another episode's keyframe labels). Moving to a step
updates the robot's joints, every body's links and the camera frustums in one ``atomic`` batch.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from explorer.ui import images
from explorer.ui.robot import MeshKind, RobotDrawer
from explorer.viewing import palette
from explorer.viewing.numbering import keyframe_text, step_text, subtask_text
from failgen_core.dataset import replay as rp

EPISODE_ROOT = "/episode"  # every node of the drawn episode lies under it
SUBTASK_COLORS = np.array(palette.SUBTASK_RGB, dtype=np.uint8)


def subtask_color(k: int) -> tuple[int, int, int]:
    """The colour of sub-task ``k`` (0-based; the palette's)."""
    return palette.subtask_rgb(k)


def wxyz(quat_xyzw: Any) -> np.ndarray:
    """viser's (w, x, y, z) of a quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quat_xyzw)
    return np.array([w, x, y, z])


def matrix_wxyz(m: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of the rotation of a 4x4 or 3x3 matrix."""
    return wxyz(rp.matrix_to_quat(np.asarray(m)[:3, :3]))


def _primitive_mesh(visual: rp.Visual) -> Any:
    import trimesh

    if visual.shape == "box" and visual.size is not None:
        mesh = trimesh.creation.box(extents=visual.size)
    elif visual.shape == "cylinder":
        mesh = trimesh.creation.cylinder(radius=visual.radius or 0.01, height=visual.length or 0.01, sections=24)
    elif visual.shape == "mesh" and visual.vertices is not None and visual.faces is not None:
        mesh = trimesh.Trimesh(vertices=visual.vertices, faces=visual.faces, process=False)
    else:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=visual.radius or 0.01)
    mesh.apply_transform(np.array(visual.link_from_visual, dtype=float))
    return mesh


def path_segments(points: np.ndarray, subtasks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Line segments (N-1, 2, 3) of a path and their colours (N-1, 2, 3) by sub-task."""
    if len(points) < 2:
        return np.zeros((0, 2, 3)), np.zeros((0, 2, 3), np.uint8)
    segs = np.stack([points[:-1], points[1:]], axis=1)
    cols = SUBTASK_COLORS[np.maximum(subtasks[:-1], 0) % len(SUBTASK_COLORS)]
    return segs, np.stack([cols, cols], axis=1)


class EpisodeScene:
    """One tab's 3D scene. Thread-safe: the timeline thread and GUI callbacks may call it at once."""

    def __init__(self, client: Any, *, robot_kind: MeshKind = "visual") -> None:
        self.client = client
        self.scene = client.scene
        self._lock = threading.RLock()
        self.episode: rp.EpisodeReplay | None = None
        self.nominal: rp.EpisodeReplay | None = None
        self.row = 0
        self.frame = -1
        self.divergence_step: int | None = None
        self._links: list[tuple[rp.BodyTrack, dict[str, Any]]] = []
        self._frustums: dict[str, Any] = {}
        self._ee_marker: Any = None
        self._nodes: list[Any] = []  # every node of the drawn episode, in the order added
        self.scene.set_up_direction("+z")
        # Shadows cost much in software WebGL (no GPU) and add little to a replay.
        self.scene.configure_default_lights(cast_shadow=False)
        self.scene.add_grid("/ground", width=3.0, height=3.0, cell_size=0.1, section_size=0.5, position=(0.3, 0, -0.051))
        self.robot = RobotDrawer(client, kind=robot_kind)
        self.client.camera.position = (1.25, -0.85, 0.75)
        self.client.camera.look_at = (0.5, 0.0, 0.12)
        self.client.camera.up_direction = (0.0, 0.0, 1.0)

    # ------------------------------------------------------------------ episode
    def _add(self, kind: str, name: str, *args: Any, **kwargs: Any) -> Any:
        """``scene.add_<kind>(name, ...)``, remembered for :meth:`_remove_episode`."""
        handle = getattr(self.scene, f"add_{kind}")(name, *args, **kwargs)
        self._nodes.append(handle)
        return handle

    def _remove_episode(self) -> None:
        """Remove every node the drawn episode added (children before their parents)."""
        nodes, self._nodes = self._nodes, []
        for handle in reversed(nodes):
            if not getattr(getattr(handle, "_impl", None), "removed", False):
                handle.remove()

    def node_names(self) -> set[str]:
        """The names of the drawn episode's nodes (for tests)."""
        return {h.name for h in self._nodes}

    def clear(self) -> None:
        """An empty scene: no episode, no robot (an imported pair has no replay to show)."""
        with self._lock, self.client.atomic():
            self._remove_episode()
            self.episode, self.nominal, self.frame, self.row = None, None, -1, 0
            self._links, self._frustums, self._ee_marker, self.divergence_step = [], {}, None, None
            self.robot.root_node.visible = False

    def show(self, episode: rp.EpisodeReplay, *, nominal: rp.EpisodeReplay | None = None, row: int = 0) -> None:
        """Replace the drawn episode (bodies, paths, keyframes, cameras) and go to ``row``."""
        with self._lock, self.client.atomic():
            self._remove_episode()
            self._add("frame", EPISODE_ROOT, show_axes=False)
            self.robot.root_node.visible = True
            self.episode, self.nominal, self.frame = episode, nominal, -1
            self._links = []
            self._frustums = {}
            for body in (episode.table, *episode.bodies):
                self._add_body(body)
            self._add_paths(episode, nominal)
            self._add_keyframes(episode)
            self._add_cameras(episode)
            self._ee_marker = self._add("icosphere", f"{EPISODE_ROOT}/ee", radius=0.012, color=(250, 250, 250))
            self.set_row(row)

    def _add_body(self, body: rp.BodyTrack) -> None:
        nodes: dict[str, Any] = {}
        base = f"{EPISODE_ROOT}/bodies/{body.name}"
        self._add("frame", base, show_axes=False)
        for link in body.links:
            frame = self._add("frame", f"{base}/{link.name}", show_axes=False)
            for j, visual in enumerate(link.visuals):
                mesh = _primitive_mesh(visual)
                rgba = visual.rgba
                self._add("mesh_simple", f"{base}/{link.name}/v{j}", mesh.vertices, mesh.faces,
                          color=tuple(int(255 * c) for c in rgba[:3]),
                          opacity=None if rgba[3] >= 0.99 else float(rgba[3]))
            nodes[link.name] = frame
        self._links.append((body, nodes))

    def _add_paths(self, episode: rp.EpisodeReplay, nominal: rp.EpisodeReplay | None) -> None:
        n = episode.num_steps
        if n >= 2:
            sub = np.array([episode.subtask_of_row(i) for i in range(n)]) if len(episode.keyframes) else np.zeros(n, int)
            segs, cols = path_segments(episode.ee_pos, sub)
            self._add("line_segments", f"{EPISODE_ROOT}/ee_path", segs, cols, thickness=3.0, thickness_units="screen")
        self.divergence_step = None
        if nominal is not None and nominal.num_steps >= 2:
            pts = nominal.ee_pos
            segs = np.stack([pts[:-1], pts[1:]], axis=1)
            self._add("line_segments", f"{EPISODE_ROOT}/nominal_path", segs, palette.GHOST_RGB, thickness=2.0,
                      thickness_units="screen")
            self.divergence_step = rp.divergence_step(episode, nominal)
            if self.divergence_step is not None:
                where = episode.ee_pos[episode.row_of_step(self.divergence_step)]
                self._add("icosphere", f"{EPISODE_ROOT}/divergence", radius=0.014, color=palette.DIVERGENCE_RGB,
                          position=where)
                self._add("label", f"{EPISODE_ROOT}/divergence/label", f"diverges at {step_text(self.divergence_step)}",
                          position=(0, 0, -0.04), font_screen_scale=0.8)

    def _add_keyframes(self, episode: rp.EpisodeReplay) -> None:
        for kf in episode.keyframes:
            color = palette.PERTURBED_RGB if kf.perturbed else subtask_color(kf.k)
            base = f"{EPISODE_ROOT}/keyframes/k{kf.k}"
            self._add("frame", base, show_axes=False, position=kf.target_pos, wxyz=wxyz(kf.target_quat))
            self._add("icosphere", f"{base}/target", radius=0.011 if kf.perturbed else 0.008, color=color)
            self._add("frame", f"{base}/axes", axes_length=0.04, axes_radius=0.0025, origin_radius=0.0)
            self._add("label", f"{EPISODE_ROOT}/keyframe_labels/k{kf.k}", keyframe_text(kf),
                      position=np.asarray(kf.target_pos) + (0.0, 0.0, 0.035),
                      font_screen_scale=0.9 if kf.perturbed else 0.7)
            if kf.perturbed and not np.allclose(kf.target_pos, kf.nominal_pos, atol=1e-4) or (
                    kf.perturbed and not np.allclose(kf.target_quat, kf.nominal_quat, atol=1e-4)):
                nb = f"{EPISODE_ROOT}/keyframes/k{kf.k}_nominal"
                self._add("frame", nb, show_axes=False, position=kf.nominal_pos, wxyz=wxyz(kf.nominal_quat))
                self._add("icosphere", f"{nb}/target", radius=0.009, color=palette.NOMINAL_TARGET_RGB, opacity=0.8)
                self._add("frame", f"{nb}/axes", axes_length=0.03, axes_radius=0.0015, origin_radius=0.0)
                self._add("line_segments", f"{EPISODE_ROOT}/keyframes/k{kf.k}_offset",
                          np.array([[kf.nominal_pos, kf.target_pos]]), palette.NOMINAL_TARGET_RGB,
                          thickness=2.0, thickness_units="screen")
                self._add("label", f"{EPISODE_ROOT}/keyframe_labels/k{kf.k}_nominal", f"{subtask_text(kf.k)} nominal",
                          position=np.asarray(kf.nominal_pos) - (0.0, 0.0, 0.03), font_screen_scale=0.6)

    def _add_cameras(self, episode: rp.EpisodeReplay) -> None:
        for name, cam in episode.cameras.items():
            fov = 2.0 * float(np.arctan2(cam.height / 2.0, cam.fy))
            handle = self._add("camera_frustum", f"{EPISODE_ROOT}/cameras/{name}", fov=fov, aspect=cam.width / cam.height,
                               scale=0.08, thickness=0.002, color=palette.CAMERA_RGB)
            self._add("label", f"{EPISODE_ROOT}/cameras/{name}/label", name, position=(0, 0, 0), font_screen_scale=0.7)
            self._frustums[name] = handle

    # ------------------------------------------------------------------ time
    def set_row(self, row: int) -> None:
        """Pose everything as recorded at step row ``row`` (clamped)."""
        with self._lock:
            ep = self.episode
            if ep is None or ep.num_steps == 0:
                return
            row = int(min(max(row, 0), ep.num_steps - 1))
            self.row = row
            with self.client.atomic():
                self.robot.set_q(ep.q[row])
                for body, nodes in self._links:
                    if not len(body.positions):
                        continue
                    i = min(row, len(body.positions) - 1)
                    for link_name, pose in body.link_poses(i).items():
                        node = nodes.get(link_name)
                        if node is not None:
                            node.position = pose[:3, 3]
                            node.wxyz = matrix_wxyz(pose)
                if self._ee_marker is not None:
                    self._ee_marker.position = ep.ee_pos[row]
                frame = ep.frame_of_row(row) if ep.frame_steps else 0
                if frame != self.frame:
                    self._set_frame(frame)

    def _set_frame(self, frame: int) -> None:
        ep = self.episode
        assert ep is not None
        self.frame = frame
        for name, handle in self._frustums.items():
            cam = ep.cameras[name]
            f = min(frame, len(cam.world_from_camera) - 1)
            pose = cam.at_frame(f)
            handle.position = pose[:3, 3]
            handle.wxyz = matrix_wxyz(pose)
            rgb = images.read_rgb(ep.images.get((name, frame)))
            handle.image = rgb
