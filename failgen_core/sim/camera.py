"""Cameras: fixed ``front`` and ``overhead`` views and a ``wrist`` camera that moves with the hand.

Images are rendered with pybullet's TinyRenderer on the CPU, or with the hardware OpenGL
renderer when the EGL plugin is loaded (``renderer="egl"``). Each render records the pinhole
intrinsics (fx, fy, cx, cy in pixels) and the extrinsics ``world_from_camera`` (4x4, OpenCV
convention: x right, y down, z forward).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as pb

from failgen_core.sim.world import HAND_LINK, World

CAMERA_NAMES = ("front", "overhead", "wrist")
MIN_IMAGE_SIZE = 16  # smallest image side in pixels (the generator and the CLI use these limits)
MAX_IMAGE_SIZE = 1024  # largest image side: a 13-frame grid of three 1024 px rows is already 13k px wide
NEAR_M = 0.02
FAR_M = 3.0


@dataclass(frozen=True)
class CameraSpec:
    """A named camera: a fixed eye/target or the wrist mount."""

    name: str
    fov_deg: float
    eye: tuple[float, float, float] | None = None  # world frame; None for the wrist camera
    target: tuple[float, float, float] | None = None
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)


CAMERAS: dict[str, CameraSpec] = {
    "front": CameraSpec("front", 50.0, eye=(1.05, 0.0, 0.45), target=(0.5, 0.0, 0.06)),
    "overhead": CameraSpec("overhead", 58.0, eye=(0.6, 0.0, 0.85), target=(0.56, 0.0, 0.0), up=(1.0, 0.0, 0.0)),
    "wrist": CameraSpec("wrist", 75.0),
}


@dataclass(frozen=True)
class CameraCalibration:
    """Pinhole intrinsics and extrinsics of one rendered view."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    world_from_camera: tuple[tuple[float, ...], ...]  # 4x4, OpenCV camera axes


def _look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """world_from_camera with OpenCV axes (z forward, y down)."""
    z = target - eye
    z = z / np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(z, np.array([1.0, 0.0, 0.0]))
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    out = np.eye(4)
    out[:3, 0], out[:3, 1], out[:3, 2], out[:3, 3] = x, y, z, eye
    return out


def wrist_eye(world: World) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eye, target and up of the wrist camera from the current hand pose."""
    state = world.client.getLinkState(world.robot, HAND_LINK, computeForwardKinematics=True)
    pos = np.array(state[4])
    rot = np.array(world.client.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    hand_x, hand_z = rot[:, 0], rot[:, 2]
    # Mounted behind and beside the hand, looking along the fingers at what they close on.
    eye = pos + hand_x * 0.1 + hand_z * 0.03
    target = pos + hand_z * 0.3 - hand_x * 0.02
    return eye, target, hand_x


def egl_available() -> bool:
    """Whether pybullet's EGL plugin loads and renders here (probed once in a throw-away world)."""
    from failgen_core.sim.world import World

    world = World()
    try:
        world.reset()
        Renderer(size=32, renderer="egl").render(world, "front")
        return True
    except Exception:  # noqa: BLE001 - any failure means "not available"
        return False
    finally:
        world.close()


def resolve_renderer(name: str) -> str:
    """The renderer to use for ``name``: "tiny", "egl", or "auto".

    "auto" picks hardware OpenGL through EGL when an NVIDIA GPU is present (``/dev/nvidia0``) and the
    plugin renders, else TinyRenderer; ``FAILATLAS_RENDERER=tiny|egl`` overrides the detection.
    """
    if name in ("tiny", "egl"):
        return name
    if name != "auto":
        raise ValueError(f"renderer must be 'auto', 'tiny' or 'egl', got {name!r}")
    forced = os.environ.get("FAILATLAS_RENDERER", "").strip().lower()
    if forced in ("tiny", "egl"):
        return forced
    if Path("/dev/nvidia0").exists() and egl_available():
        return "egl"
    return "tiny"


class Renderer:
    """Renders named cameras of a world at a fixed image size.

    Args:
        size: image width = height in pixels.
        renderer: "tiny" (CPU TinyRenderer) or "egl" (hardware OpenGL through the EGL plugin).
    """

    def __init__(self, *, size: int = 256, renderer: str = "tiny") -> None:
        if not MIN_IMAGE_SIZE <= size <= MAX_IMAGE_SIZE:
            raise ValueError(f"image size must be {MIN_IMAGE_SIZE}..{MAX_IMAGE_SIZE} pixels, got {size}")
        self.size = size
        if renderer not in ("tiny", "egl"):
            raise ValueError(f"renderer must be 'tiny' or 'egl', got {renderer!r}")
        self.renderer_name = renderer

    def _renderer_flag(self, world: World) -> int:
        if self.renderer_name == "egl":
            # The plugin belongs to the world's physics client: load it once per world.
            if getattr(world, "egl_plugin", None) is None:
                import pkgutil

                from failgen_core.sim.world import quiet_stdout

                egl = pkgutil.get_loader("eglRenderer")
                with quiet_stdout():  # the plugin prints GL vendor lines on stdout
                    plugin = world.client.loadPlugin(egl.get_filename(), "_eglRendererPlugin") if egl else -1
                if plugin < 0:
                    raise RuntimeError("EGL renderer plugin could not be loaded; use renderer='tiny'")
                world.egl_plugin = plugin
            return pb.ER_BULLET_HARDWARE_OPENGL
        return pb.ER_TINY_RENDERER

    def pose(self, world: World, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Eye, target, up and field of view of camera ``name`` now."""
        spec = CAMERAS[name]
        if spec.eye is None:
            eye, target, up = wrist_eye(world)
        else:
            eye, target, up = np.array(spec.eye), np.array(spec.target), np.array(spec.up)
        return eye, target, up, spec.fov_deg

    def render(self, world: World, name: str) -> tuple[np.ndarray, CameraCalibration]:
        """RGB image (size x size x 3, uint8) and calibration of camera ``name``."""
        if name not in CAMERAS:
            raise ValueError(f"unknown camera {name!r}; known: {', '.join(CAMERAS)}")
        eye, target, up, fov = self.pose(world, name)
        c = world.client
        view = c.computeViewMatrix(eye.tolist(), target.tolist(), up.tolist())
        proj = c.computeProjectionMatrixFOV(fov, 1.0, NEAR_M, FAR_M)
        flag = self._renderer_flag(world)
        if flag == pb.ER_TINY_RENDERER:
            _, _, rgba, _, _ = c.getCameraImage(
                self.size, self.size, view, proj, renderer=flag, shadow=0, flags=pb.ER_NO_SEGMENTATION_MASK)
        else:
            from failgen_core.sim.world import quiet_stdout

            with quiet_stdout():  # the EGL plugin prints on stdout
                _, _, rgba, _, _ = c.getCameraImage(
                    self.size, self.size, view, proj, renderer=flag, shadow=0, flags=pb.ER_NO_SEGMENTATION_MASK)
        image = np.asarray(rgba, dtype=np.uint8).reshape(self.size, self.size, 4)[:, :, :3].copy()
        focal = (self.size / 2) / math.tan(math.radians(fov) / 2)
        extr = _look_at(eye, target, up)
        calib = CameraCalibration(
            fx=focal, fy=focal, cx=self.size / 2, cy=self.size / 2, width=self.size, height=self.size,
            world_from_camera=tuple(tuple(float(v) for v in row) for row in extr),
        )
        return image, calib
