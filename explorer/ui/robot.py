"""The Franka Panda in one tab's scene, drawn from the replay model's robot.

The link frames are posed by :meth:`failgen_core.dataset.kinematics.RobotModel.link_poses` (the forward
kinematics the Rerun recordings use too) and carry the meshes :func:`explorer.viewing.robot_meshes`
lists for that model, in the palette's link colours: both viewers show the same robot.

Mesh files are parsed once per process and mesh kind (the visual meshes take about a second) and
shared by every tab; they are read only after parsing, so no lock is needed to draw them.
"""

from __future__ import annotations

import functools
from typing import Any, Literal

import numpy as np

from explorer.viewing.robot import RobotMesh, robot_meshes
from failgen_core.dataset.kinematics import RobotModel
from failgen_core.dataset.replay import ReplayError, matrix_to_quat, robot_urdf_path
from failgen_core.errors import FailAtlasError

MeshKind = Literal["visual", "collision"]
REST_Q = np.array([0.0, -0.5, 0.0, -2.2, 0.0, 1.8, 0.8, 0.04, 0.04])  # shown before an episode is chosen


class RobotModelError(FailAtlasError, RuntimeError):
    """The Panda URDF or its meshes could not be loaded."""


@functools.lru_cache(maxsize=1)
def panda_model() -> RobotModel:
    """The replay model's Panda (pybullet_data's URDF; importing it loads no simulator)."""
    try:
        return RobotModel(robot_urdf_path())
    except ReplayError as exc:
        raise RobotModelError(str(exc)) from None


@functools.lru_cache(maxsize=4)
def load_panda(kind: MeshKind = "visual") -> dict[str, tuple[tuple[RobotMesh, Any], ...]]:
    """Every link's meshes of ``kind``, parsed: link -> ((mesh, trimesh geometry), ...) (cached).

    Visual files keep their materials (one geometry per material); a collision file is one mesh.

    Raises:
        RobotModelError: a mesh file is missing or cannot be parsed.
    """
    import trimesh

    out: dict[str, tuple[tuple[RobotMesh, Any], ...]] = {}
    for link, meshes in robot_meshes(panda_model(), kind).items():
        parts: list[tuple[RobotMesh, Any]] = []
        for mesh in meshes:
            if not mesh.path.is_file():
                raise RobotModelError(f"{mesh.path}: robot mesh of link {link} not found (from {panda_model().urdf_path})")
            try:
                loaded = trimesh.load(mesh.path, force="mesh" if kind == "collision" else None)
            except Exception as exc:  # noqa: BLE001 - any parser failure is an unreadable file here
                raise RobotModelError(f"{mesh.path}: cannot parse the robot mesh ({exc})") from exc
            geometries = list(loaded.geometry.values()) if isinstance(loaded, trimesh.Scene) else [loaded]
            parts += [(mesh, g) for g in geometries]
        out[link] = tuple(parts)
    return out


def mesh_count(meshes: dict[str, tuple[tuple[RobotMesh, Any], ...]]) -> int:
    """How many geometries :func:`load_panda` parsed (a test asserts it is not 0)."""
    return sum(len(parts) for parts in meshes.values())


def _wxyz(m: np.ndarray) -> np.ndarray:
    x, y, z, w = matrix_to_quat(m[:3, :3])
    return np.array([w, x, y, z])


class RobotDrawer:
    """The Panda in one client's scene, posed by recorded joint positions."""

    def __init__(self, target: Any, *, kind: MeshKind = "visual", root: str = "/robot") -> None:
        """Add the robot to ``target`` (a viser ClientHandle or server).

        Args:
            target: where to draw (``client`` for one tab's scene).
            kind: mesh kind; "collision" is 10x cheaper to parse and draw (tests use it).
            root: scene node name of the robot.
        """
        self.kind, self.root = kind, root
        self.model = panda_model()
        scene = target.scene
        self.root_node = scene.add_frame(root, show_axes=False)
        self.frames: dict[str, Any] = {}
        for link, parts in load_panda(kind).items():
            frame = scene.add_frame(f"{root}/{link}", show_axes=False)
            for j, (mesh, geometry) in enumerate(parts):
                local = mesh.link_from_mesh
                name = f"{root}/{link}/mesh{j}"
                if kind == "collision" or getattr(geometry.visual, "kind", None) is None:
                    scene.add_mesh_simple(name, geometry.vertices, geometry.faces, color=mesh.rgb,
                                          position=local[:3, 3], wxyz=_wxyz(local))
                else:  # the file's own materials, as in Rerun's Asset3D
                    scene.add_mesh_trimesh(name, geometry, position=local[:3, 3], wxyz=_wxyz(local))
            self.frames[link] = frame
        self.q = np.zeros(len(self.model.joint_names))
        self.set_q(REST_Q)

    def set_q(self, q: np.ndarray) -> None:
        """Pose the robot from a recorded 9-vector (7 arm joints, 2 fingers)."""
        values = np.zeros(len(self.model.joint_names))
        n = min(len(values), len(q))
        values[:n] = np.asarray(q, dtype=float)[:n]
        for link, pose in self.model.link_poses(values).items():
            frame = self.frames.get(link)
            if frame is not None:
                frame.position = pose[:3, 3]
                frame.wxyz = _wxyz(pose)
        self.q = values

    def remove(self) -> None:
        """Remove the robot from the scene."""
        self.root_node.remove()
