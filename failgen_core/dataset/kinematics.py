"""Pure-numpy kinematics for replaying episodes: transforms, joint motions and the Panda's URDF tree.

No simulator: the Panda's forward kinematics is computed from pybullet_data's ``panda.urdf`` (parsed
with the standard library), and matches pybullet's link poses (a test checks the grasp point against
the recorded end-effector). Transforms are 4x4 matrices named ``<to>_from_<from>``; quaternions are
(x, y, z, w).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

ROBOT_JOINT_NAMES = (
    "panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4", "panda_joint5", "panda_joint6",
    "panda_joint7", "panda_finger_joint1", "panda_finger_joint2",
)  # the order of steps.parquet's 9 joint positions (7 arm, 2 fingers)
EE_LINK_NAME = "panda_grasptarget"  # the link whose pose steps.parquet records as ee_pos / ee_quat


def quat_to_matrix(quat: np.ndarray | tuple[float, ...] | list[float]) -> np.ndarray:
    """3x3 rotation of a quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quat)
    n = x * x + y * y + z * z + w * w
    s = 2.0 / n if n > 0 else 0.0
    return np.array([
        [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
        [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
        [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)],
    ])


def matrix_to_quat(rot: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) of a 3x3 rotation."""
    m = rot
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    return np.array(q)


def rpy_to_matrix(rpy: tuple[float, ...] | list[float]) -> np.ndarray:
    """3x3 rotation of URDF roll, pitch, yaw (fixed axes x, y, z)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def pose_matrix(pos: Any, quat: Any) -> np.ndarray:
    """4x4 ``world_from_frame`` of a position and quaternion (x, y, z, w)."""
    out = np.eye(4)
    out[:3, :3] = quat_to_matrix(quat)
    out[:3, 3] = np.asarray(pos, dtype=float)
    return out


def origin_matrix(xyz: Any, rpy: Any) -> np.ndarray:
    """4x4 of a URDF ``<origin xyz rpy>``."""
    out = np.eye(4)
    out[:3, :3] = rpy_to_matrix(rpy)
    out[:3, 3] = np.asarray(xyz, dtype=float)
    return out


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    x, y, z = axis
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return np.array([
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ])


def joint_motions(joint_type: str, axis: Any, values: np.ndarray) -> np.ndarray:
    """(n, 4, 4) motions of a joint at ``values`` (vectorised :func:`joint_motion`; NaN gives identity)."""
    values = np.nan_to_num(np.asarray(values, dtype=float), nan=0.0)
    n = len(values)
    out = np.tile(np.eye(4), (n, 1, 1))
    ax = np.asarray(axis, dtype=float)
    if joint_type not in ("prismatic", "revolute", "continuous") or not np.any(ax):
        return out
    ax = ax / np.linalg.norm(ax)
    if joint_type == "prismatic":
        out[:, :3, 3] = values[:, None] * ax[None, :]
    elif joint_type in ("revolute", "continuous"):
        x, y, z = ax
        c, s = np.cos(values), np.sin(values)
        t = 1 - c
        out[:, 0, 0], out[:, 0, 1], out[:, 0, 2] = t * x * x + c, t * x * y - s * z, t * x * z + s * y
        out[:, 1, 0], out[:, 1, 1], out[:, 1, 2] = t * x * y + s * z, t * y * y + c, t * y * z - s * x
        out[:, 2, 0], out[:, 2, 1], out[:, 2, 2] = t * x * z - s * y, t * y * z + s * x, t * z * z + c
    return out


def quats_to_matrices(quats: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations of (n, 4) quaternions (x, y, z, w)."""
    q = np.asarray(quats, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out = np.empty((len(q), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
    out[:, 1, 0], out[:, 1, 1], out[:, 1, 2] = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
    out[:, 2, 0], out[:, 2, 1], out[:, 2, 2] = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
    return out


def joint_motion(joint_type: str, axis: Any, value: float) -> np.ndarray:
    """4x4 motion of a joint at ``value`` (m for prismatic, rad for revolute/continuous)."""
    out = np.eye(4)
    if value != value:  # NaN: not articulated
        return out
    ax = np.asarray(axis, dtype=float)
    if not np.any(ax):
        return out
    if joint_type == "prismatic":
        out[:3, 3] = ax / np.linalg.norm(ax) * value
    elif joint_type in ("revolute", "continuous"):
        out[:3, :3] = _axis_angle(ax, value)
    return out


@dataclass(frozen=True)
class RobotModel:
    """The Panda: URDF path, joint names and a pure-numpy forward kinematics over its URDF."""

    urdf_path: Path  # pybullet_data's franka_panda/panda.urdf
    joint_names: tuple[str, ...] = ROBOT_JOINT_NAMES  # order of the 9 recorded joint positions

    @cached_property
    def _tree(self) -> dict[str, Any]:
        return _parse_robot_urdf(self.urdf_path)

    @property
    def link_names(self) -> tuple[str, ...]:
        """Every link, parents before children."""
        return tuple(self._tree["order"])

    def link_parent(self, link: str) -> str | None:
        """The parent link of ``link`` (None for the root)."""
        joint = self._tree["joint_of"].get(link)
        return None if joint is None else joint["parent"]

    def mesh_files(self, *, kind: str = "visual") -> dict[str, list[tuple[Path, np.ndarray]]]:
        """Mesh files per link with their 4x4 ``link_from_mesh``; ``kind`` "visual" or "collision"."""
        return self._tree["meshes"][kind]

    def link_poses(self, q: np.ndarray | list[float]) -> dict[str, np.ndarray]:
        """4x4 ``world_from_link`` of every link for 9 joint positions (7 arm, 2 fingers)."""
        values = dict(zip(self.joint_names, (float(v) for v in q), strict=False))
        tree = self._tree
        poses: dict[str, np.ndarray] = {}
        for link in tree["order"]:
            joint = tree["joint_of"].get(link)
            if joint is None:
                poses[link] = np.eye(4)
                continue
            value = values.get(joint["name"], 0.0)
            if joint["mimic"] is not None:
                value = values.get(joint["mimic"], 0.0)
            poses[link] = poses[joint["parent"]] @ joint["origin"] @ joint_motion(joint["type"], joint["axis"], value)
        return poses

    def link_poses_batch(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """(n, 4, 4) ``world_from_link`` of every link for (n, 9) joint positions (vectorised)."""
        q = np.asarray(q, dtype=float).reshape(-1, len(self.joint_names))
        index = {name: i for i, name in enumerate(self.joint_names)}
        tree = self._tree
        poses: dict[str, np.ndarray] = {}
        for link in tree["order"]:
            joint = tree["joint_of"].get(link)
            if joint is None:
                poses[link] = np.tile(np.eye(4), (len(q), 1, 1))
                continue
            name = joint["mimic"] or joint["name"]
            values = q[:, index[name]] if name in index else np.zeros(len(q))
            poses[link] = poses[joint["parent"]] @ joint["origin"] @ joint_motions(joint["type"], joint["axis"], values)
        return poses

    def mesh_path(self, fname: str) -> str:
        """A mesh file the URDF names (pybullet's ``package://meshes/...``), resolved in the URDF's folder."""
        return _resolve_mesh(fname, self.urdf_path.parent)


def _resolve_mesh(fname: str, folder: Path) -> str:
    if fname.startswith("package://"):
        return str(folder / fname[len("package://"):])
    path = Path(fname)
    return str(path if path.is_absolute() else folder / path)


def _parse_robot_urdf(path: Path) -> dict[str, Any]:
    root = ET.parse(path).getroot()
    joint_of: dict[str, dict[str, Any]] = {}
    for j in root.findall("joint"):
        origin = j.find("origin")
        axis = j.find("axis")
        mimic = j.find("mimic")
        joint_of[j.find("child").get("link")] = {
            "name": j.get("name"), "type": j.get("type"), "parent": j.find("parent").get("link"),
            "origin": origin_matrix(
                [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()],
                [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]),
            "axis": [float(v) for v in (axis.get("xyz") if axis is not None else "1 0 0").split()],
            "mimic": mimic.get("joint") if mimic is not None else None,
        }
    links = [link.get("name") for link in root.findall("link")]
    order: list[str] = []

    def visit(name: str) -> None:
        if name in order:
            return
        joint = joint_of.get(name)
        if joint is not None:
            visit(joint["parent"])
        order.append(name)

    for name in links:
        visit(name)
    meshes: dict[str, dict[str, list[tuple[Path, np.ndarray]]]] = {"visual": {}, "collision": {}}
    for link in root.findall("link"):
        for kind in ("visual", "collision"):
            for v in link.findall(kind):
                mesh = v.find("geometry/mesh")
                if mesh is None:
                    continue
                origin = v.find("origin")
                local = origin_matrix(
                    [float(x) for x in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()],
                    [float(x) for x in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()])
                file = Path(_resolve_mesh(mesh.get("filename"), path.parent))
                meshes[kind].setdefault(link.get("name"), []).append((file, local))
    return {"joint_of": joint_of, "order": order, "meshes": meshes}


__all__ = [
    "EE_LINK_NAME", "ROBOT_JOINT_NAMES", "RobotModel", "joint_motion", "joint_motions",
    "matrix_to_quat", "origin_matrix", "pose_matrix", "quat_to_matrix", "quats_to_matrices", "rpy_to_matrix",
]
