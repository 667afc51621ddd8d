"""The scene record of a kept episode: what a viewer needs to redraw it without a simulator.

Written by the generator next to the episode's images as ``images/<task>/<episode_id>/scene.json``
(the dataset folder) and read by :mod:`failgen_core.dataset.replay`. It holds every body's visual
geometry and colour (primitives from their sampled size, generated shapes as their triangle mesh,
fixtures parsed from the URDF they were loaded from, with their links and joints), the table, the robot's URDF and joint names, the
frame -> step map and every camera's calibration at every frame (the wrist camera moves).

Recording costs well under a millisecond per episode: fixture geometry is parsed once per
(kind, colour) and cached.
"""

from __future__ import annotations

import functools
import json
import os
import xml.etree.ElementTree as ET
from dataclasses import asdict
from pathlib import Path
from typing import Any

from failgen_core.dataset.replay import ROBOT_JOINT_NAMES, ROBOT_URDF_REF, SCENE_FILE, SCENE_FORMAT
from failgen_core.sim import assets, shapes


class CalibrationLog:
    """Wraps a renderer and keeps every calibration it returns, per camera in call order.

    ``Rollout.render`` renders frame by frame, each camera once per frame, so the i-th calibration
    of a camera is its calibration at frame i.
    """

    def __init__(self, renderer: Any) -> None:
        self.renderer = renderer
        self.per_camera: dict[str, list[Any]] = {}

    def render(self, world: Any, name: str) -> tuple[Any, Any]:
        """Render through the wrapped renderer and remember the calibration."""
        image, calib = self.renderer.render(world, name)
        self.per_camera.setdefault(name, []).append(calib)
        return image, calib


def _floats(text: str | None, default: tuple[float, ...]) -> list[float]:
    if not text:
        return list(default)
    return [float(v) for v in text.split()]


def parse_urdf_visuals(text: str) -> list[dict[str, Any]]:
    """Links of a generated fixture URDF: name, parent joint and visual primitives.

    Returns:
        One dict per link, in file order: ``name``, ``joint`` (None for the root link, else
        ``name``, ``type``, ``parent``, ``xyz``, ``rpy``, ``axis``, ``lower``, ``upper``) and
        ``visuals`` (``shape`` box/cylinder/sphere, ``size`` [x, y, z] for a box, ``radius`` and
        ``length`` for a cylinder, ``radius`` for a sphere, ``xyz``, ``rpy``, ``rgba``).
    """
    robot = ET.fromstring(text)
    materials = {m.get("name"): m for m in robot.iter("material") if m.find("color") is not None}
    joints: dict[str, dict[str, Any]] = {}
    for j in robot.findall("joint"):
        origin = j.find("origin")
        limit = j.find("limit")
        joints[j.find("child").get("link")] = {
            "name": j.get("name"), "type": j.get("type"), "parent": j.find("parent").get("link"),
            "xyz": _floats(origin.get("xyz") if origin is not None else None, (0, 0, 0)),
            "rpy": _floats(origin.get("rpy") if origin is not None else None, (0, 0, 0)),
            "axis": _floats(j.find("axis").get("xyz") if j.find("axis") is not None else None, (1, 0, 0)),
            "lower": float(limit.get("lower", 0.0)) if limit is not None else 0.0,
            "upper": float(limit.get("upper", 0.0)) if limit is not None else 0.0,
        }
    links = []
    for link in robot.findall("link"):
        visuals = []
        for v in link.findall("visual"):
            origin = v.find("origin")
            geom = v.find("geometry")
            mat = v.find("material")
            color = mat.find("color") if mat is not None else None
            if color is None and mat is not None and mat.get("name") in materials:
                color = materials[mat.get("name")].find("color")
            item: dict[str, Any] = {
                "xyz": _floats(origin.get("xyz") if origin is not None else None, (0, 0, 0)),
                "rpy": _floats(origin.get("rpy") if origin is not None else None, (0, 0, 0)),
                "rgba": _floats(color.get("rgba") if color is not None else None, (0.7, 0.7, 0.7, 1.0)),
            }
            shape = geom[0]
            if shape.tag == "box":
                item.update(shape="box", size=_floats(shape.get("size"), (0, 0, 0)))
            elif shape.tag == "cylinder":
                item.update(shape="cylinder", radius=float(shape.get("radius")), length=float(shape.get("length")))
            elif shape.tag == "sphere":
                item.update(shape="sphere", radius=float(shape.get("radius")))
            else:
                raise ValueError(f"fixture URDF: unsupported visual geometry <{shape.tag}> in link {link.get('name')!r}")
            visuals.append(item)
        links.append({"name": link.get("name"), "joint": joints.get(link.get("name")), "visuals": visuals})
    return links


@functools.lru_cache(maxsize=256)
def _fixture_links(kind: str, rgba: tuple[float, ...]) -> list[dict[str, Any]]:
    """Parsed links of a fixture (cached; callers only serialise them, never mutate)."""
    text, _ = assets.FIXTURE_BUILDERS[kind](rgba)
    return parse_urdf_visuals(text)


def _primitive_links(kind: str, size: list[float], rgba: list[float]) -> list[dict[str, Any]]:
    visual: dict[str, Any] = {"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0], "rgba": list(rgba)}
    if kind == "box":
        visual.update(shape="box", size=list(size[:3]))
    elif kind == "cylinder":
        visual.update(shape="cylinder", radius=size[0], length=size[1])
    elif kind == "sphere":
        visual.update(shape="sphere", radius=size[0])
    elif kind in shapes.MESH_SHAPES:
        vertices, faces = shapes.record_mesh(kind, size)
        visual.update(shape="mesh", vertices=vertices, faces=faces)
    else:
        raise ValueError(f"unknown primitive kind {kind!r}")
    return [{"name": "base", "joint": None, "visuals": [visual]}]


def _table(world: Any) -> dict[str, Any]:
    """The table as pybullet holds it (one box visual on the base)."""
    shapes = world.client.getVisualShapeData(world.table)
    pos, quat = world.client.getBasePositionAndOrientation(world.table)
    visuals = []
    for s in shapes:
        # getVisualShapeData gives a box's full extents.
        visuals.append({"shape": "box", "size": [float(v) for v in s[3]], "xyz": [float(v) for v in s[5]],
                        "rpy": [0.0, 0.0, 0.0], "rgba": [float(v) for v in s[7]]})
    return {"name": "table", "kind": "table", "description": "table", "is_fixture": False, "static": True,
            "pos": [float(v) for v in pos], "quat": [float(v) for v in quat],
            "links": [{"name": "base", "joint": None, "visuals": visuals}]}


def build_scene_record(
    world: Any, scene: dict[str, Any], keyframes: list[dict[str, Any]], last_step: int,
    calibrations: dict[str, list[Any]],
) -> dict[str, Any]:
    """The scene record of a rollout (see the module docstring).

    Args:
        world: the generator's world (bodies in scene order).
        scene: the rollout's sampled scene (kind, colour, size per body).
        keyframes: the rollout's keyframe dicts (``step_index``, ``end_step``).
        last_step: the last recorded step (the settled end state, frame K).
        calibrations: per camera, one calibration per frame (from :class:`CalibrationLog`).
    """
    bodies = []
    for name, body in world.bodies.items():
        info = scene.get(name, {})
        rgba = [float(c) for c in info.get("color", (0.7, 0.7, 0.7, 1.0))]
        if body.is_fixture:
            links = _fixture_links(body.kind, tuple(rgba))
        else:
            links = _primitive_links(body.kind, info.get("size", [2 * h for h in body.half_extents]), rgba)
        bodies.append({"name": name, "kind": body.kind, "description": body.description,
                       "is_fixture": bool(body.is_fixture), "static": False, "rgba": rgba, "links": links})
    frame_steps = [int(keyframes[0]["step_index"]) - 1] if keyframes else [int(last_step)]
    frame_steps += [int(kf["end_step"]) for kf in keyframes[:-1]]
    if keyframes:
        frame_steps.append(int(last_step))
    cameras = {}
    for cam, calibs in calibrations.items():
        first = asdict(calibs[0])
        cameras[cam] = {
            "fx": first["fx"], "fy": first["fy"], "cx": first["cx"], "cy": first["cy"],
            "width": first["width"], "height": first["height"],
            "world_from_camera": [[list(row) for row in asdict(c)["world_from_camera"]] for c in calibs],
        }
    return {
        "format": SCENE_FORMAT,
        "robot": {"urdf": ROBOT_URDF_REF, "joint_names": list(ROBOT_JOINT_NAMES),
                  "base_pos": [0.0, 0.0, 0.0], "base_quat": [0.0, 0.0, 0.0, 1.0]},
        "table": _table(world),
        "bodies": bodies,
        "frame_steps": frame_steps,
        "cameras": cameras,
        "camera_convention": "opencv",  # x right, y down, z forward
    }


def write_scene_record(path: Path, record: dict[str, Any]) -> None:
    """Write ``record`` as JSON to ``path`` (temp file, then rename)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(record, separators=(",", ":"), sort_keys=True))
    os.replace(tmp, path)


def record_episode_scene(
    image_dir: Path, rollout: Any, calibrations: dict[str, list[Any]]
) -> None:
    """Build and write the scene record of a kept rollout into its image folder.

    The one call the generator makes (after rendering, while the world still holds the scene).
    """
    last_step = int(rollout.steps["step"][-1]) if len(rollout.steps["step"]) else 0
    record = build_scene_record(rollout.world, rollout.scene, rollout.keyframes, last_step, calibrations)
    write_scene_record(image_dir / SCENE_FILE, record)


__all__ = ["CalibrationLog", "ROBOT_JOINT_NAMES", "SCENE_FILE", "SCENE_FORMAT", "build_scene_record",
           "parse_urdf_visuals", "record_episode_scene", "write_scene_record"]
