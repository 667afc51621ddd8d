"""The Franka Panda of pybullet_data as a viser URDF, with its meshes found.

pybullet's ``panda.urdf`` names its meshes ``package://meshes/...`` without a package; yourdfpy's
default resolver finds none of them and only warns (an invisible robot). :func:`load_panda`
resolves ``package://`` against the URDF's folder and checks that every mesh loaded.

One parsed URDF is shared by every browser tab (parsing the visual meshes takes about a second);
``yourdfpy.URDF.update_cfg`` mutates it, so :class:`RobotDrawer` holds :data:`URDF_LOCK` while it
poses the links.
"""

from __future__ import annotations

import functools
import threading
from pathlib import Path
from typing import Any, Literal

import numpy as np

MeshKind = Literal["visual", "collision"]

# yourdfpy.URDF objects are not thread-safe: update_cfg + get_transform run under this lock.
URDF_LOCK = threading.Lock()

ARM_JOINTS = 7  # steps.parquet q: 7 arm joints, then 2 finger joints
ROBOT_COLOR = (0.93, 0.93, 0.95)  # collision meshes carry no colour of their own


class RobotModelError(RuntimeError):
    """The Panda URDF or its meshes could not be loaded."""


def panda_urdf_path() -> Path:
    """The Panda URDF shipped with pybullet_data (a data folder: importing it loads no simulator)."""
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"


def package_handler(urdf_dir: Path):  # noqa: ANN201 - a yourdfpy filename handler
    """A yourdfpy ``filename_handler`` mapping ``package://x`` (and relative paths) into ``urdf_dir``.

    yourdfpy calls the handler with a keyword argument named ``fname``.
    """

    def handler(fname: str) -> str:
        if fname.startswith("package://"):
            rel = fname[len("package://"):]
            # "package://name/meshes/..." when a package is named, "package://meshes/..." otherwise
            candidate = urdf_dir / rel
            if not candidate.exists() and "/" in rel:
                candidate = urdf_dir / rel.split("/", 1)[1]
            return str(candidate)
        path = Path(fname)
        return str(path if path.is_absolute() else urdf_dir / path)

    return handler


@functools.lru_cache(maxsize=4)
def load_panda(kind: MeshKind = "visual", path: str | None = None) -> Any:
    """The parsed Panda URDF (cached per mesh kind).

    Args:
        kind: "visual" (textured meshes, about 1 s to parse) or "collision" (light meshes, 0.1 s).
        path: another URDF file; the pybullet_data Panda by default.

    Raises:
        RobotModelError: the file is missing or a mesh did not resolve.
    """
    import yourdfpy

    urdf_path = Path(path) if path else panda_urdf_path()
    if not urdf_path.is_file():
        raise RobotModelError(f"robot URDF {urdf_path} not found")
    visual = kind == "visual"
    urdf = yourdfpy.URDF.load(
        urdf_path,
        build_scene_graph=visual,
        load_meshes=visual,
        build_collision_scene_graph=not visual,
        load_collision_meshes=not visual,
        filename_handler=package_handler(urdf_path.parent),
    )
    scene = urdf.scene if visual else urdf.collision_scene
    expected = sum(
        1 for link in urdf.robot.links for g in (link.visuals if visual else link.collisions)
        if g.geometry is not None and g.geometry.mesh is not None
    )
    loaded = len(scene.geometry) if scene is not None else 0
    if expected and loaded < expected:
        raise RobotModelError(f"{urdf_path}: only {loaded} of {expected} {kind} meshes resolved")
    return urdf


def mesh_count(urdf: Any, kind: MeshKind) -> int:
    """How many meshes of ``kind`` the parsed URDF holds (a test asserts it is not 0)."""
    scene = urdf.scene if kind == "visual" else urdf.collision_scene
    return len(scene.geometry) if scene is not None else 0


class RobotDrawer:
    """The Panda in one client's scene, posed by recorded joint positions."""

    def __init__(self, target: Any, *, kind: MeshKind = "visual", root: str = "/robot") -> None:
        """Add the robot to ``target`` (a viser ClientHandle or server).

        Args:
            target: where to draw (``client`` for one tab's scene).
            kind: mesh kind; "collision" is 20x cheaper to build (tests use it).
            root: scene node name of the robot.
        """
        from viser.extras import ViserUrdf

        self.kind = kind
        self.urdf = load_panda(kind)
        with URDF_LOCK:
            if kind == "visual":
                self.viser_urdf = ViserUrdf(target, self.urdf, root_node_name=root)
            else:
                self.viser_urdf = ViserUrdf(
                    target, self.urdf, root_node_name=root, load_meshes=False, load_collision_meshes=True,
                    collision_mesh_color_override=ROBOT_COLOR,
                )
        self.joint_names = self.viser_urdf.get_actuated_joint_names()
        self.q = np.zeros(len(self.joint_names))
        self.set_q(np.array([0.0, -0.5, 0.0, -2.2, 0.0, 1.8, 0.8, 0.04, 0.04]))

    def set_q(self, q: np.ndarray) -> None:
        """Pose the robot from a recorded 9-vector (7 arm joints, 2 fingers; the second finger mimics)."""
        cfg = np.zeros(len(self.joint_names))
        n = min(len(cfg), len(q))
        cfg[:n] = np.asarray(q, dtype=float)[:n]
        with URDF_LOCK:
            self.viser_urdf.update_cfg(cfg)
        self.q = cfg

    def remove(self) -> None:
        """Remove the robot from the scene."""
        self.viser_urdf.remove()
