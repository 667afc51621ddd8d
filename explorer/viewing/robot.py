"""The Panda as both viewers draw it: the replay model's :class:`~failgen_core.dataset.kinematics.RobotModel`
(its URDF's links, forward kinematics and mesh files) and the palette's link colours.

The browser poses its link frames with :meth:`RobotModel.link_poses`, Rerun logs
:meth:`RobotModel.link_poses_batch`; both take the meshes listed here, so the two show the same
robot with the same links in the same places.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from explorer.viewing.palette import robot_link_rgb
from failgen_core.dataset.kinematics import RobotModel

MeshKind = Literal["visual", "collision"]


@dataclass(frozen=True, eq=False)
class RobotMesh:
    """One mesh of a robot link: its file, its pose in the link and its colour."""

    link: str
    path: Path
    link_from_mesh: np.ndarray  # 4x4
    rgb: tuple[int, int, int]


def robot_meshes(robot: RobotModel, kind: MeshKind = "collision") -> dict[str, tuple[RobotMesh, ...]]:
    """Every link's meshes of ``kind`` ("visual" or "collision"), links in the model's order."""
    files = robot.mesh_files(kind=kind)
    return {link: tuple(RobotMesh(link, Path(path), np.asarray(local, dtype=float), robot_link_rgb(link))
                        for path, local in files.get(link, []))
            for link in robot.link_names}
