"""Explanations from measurements: words and numbers for what the frames show."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from failgen_core.outcomes.recording import RecordedScene, Recording
from failgen_core.rotations import geodesic_angle
from failgen_core.sim import assets
from failgen_core.tasks.predicates import INSERT_MAX_TILT_RAD, _interior, _local, inserted, rotation_matrix
from failgen_core.tasks.schema import TaskSpec


def fmt_m(d: float) -> str:
    cm = abs(d) * 100
    return f"{cm:.1f} cm" if cm < 10 else f"{cm:.0f} cm"


def direction_words(delta: np.ndarray) -> str:
    """The dominant direction of an offset in the robot's frame (x forward, y left, z up)."""
    axis = int(np.argmax(np.abs(delta)))
    positive = delta[axis] >= 0
    return [("beyond", "short of"), ("to the left of", "to the right of"), ("above", "below")][axis][0 if positive else 1]


def describe(task: TaskSpec, name: str) -> str:
    return task.description_of(name) if name in task.body_names else name


def quat_angle(a: np.ndarray, b: np.ndarray) -> float:
    """The geodesic angle between two orientations (never an Euler difference)."""
    return geodesic_angle(a, b)


def _reference_point(scene: RecordedScene, name: str) -> np.ndarray:
    """Where a distance "from the centre of" a body is measured to: a jointed fixture's moving part
    (the open drawer, not the cabinet), else the body's base."""
    body = scene.bodies[name]
    if body.is_fixture and body.kind == "drawer":
        centre, _, moving = _interior(scene, name)
        pos, quat = scene.link_pose(name)
        return np.asarray(pos, dtype=float) + rotation_matrix(quat) @ centre
    return np.asarray(scene.body_pose(name)[0], dtype=float)


def term_message(task: TaskSpec, leaf: dict[str, Any], scene: RecordedScene, rec: Recording,
                  initial: dict[str, np.ndarray]) -> tuple[str, dict[str, Any]]:
    """Words and numbers for a success leaf that is false."""
    (name, args), = leaf.items()
    d = describe
    if name == "not":
        (inner, iargs), = args.items()
        if inner == "pressed":
            return f"the {d(task, iargs['button'])} was pressed", {}
        if inner == "lifted":
            obj = iargs["object"]
            rise = float(scene.body_pose(obj)[0][2] - initial[obj][2])
            return f"the {d(task, obj)} was lifted {fmt_m(rise)}", {"rise_m": rise}
        return "a condition the task forbids came true", {}
    if name in ("joint_above", "joint_below"):
        fx = args["fixture"]
        q = scene.joint_position(fx)
        unit = assets.JOINT_UNITS.get(scene.bodies[fx].kind, "m")
        word = "opened" if name == "joint_above" else "is still open"
        value = f"{q:.2f} rad" if unit == "rad" else fmt_m(q)
        need = f"{args['value']:.2f} rad" if unit == "rad" else fmt_m(args["value"])
        if scene.bodies[fx].kind == "knob":
            more = "more" if name == "joint_above" else "less"
            return f"the {d(task, fx)} stands at {value} (it needed {more} than {need})", {"joint": q}
        if name == "joint_above":
            return f"the {d(task, fx)} {word} only {value} (it needed {need})", {"joint": q}
        return f"the {d(task, fx)} {word} by {value} (it needed less than {need})", {"joint": q}
    if name == "pressed":
        b = args["button"]
        travel = scene.bodies[b].points.get("travel", 1.0)
        frac = max(0.0, scene.joint_position(b) / travel) if travel else 0.0
        return f"the {d(task, b)} was not pressed down", {"travel_fraction": frac}
    if name == "pressed_in_order":
        return "the buttons were not pressed in the right order", {}
    obj = args.get("object")
    if obj is None:
        return f"{name} did not hold", {}
    pos, _ = scene.body_pose(obj)
    if name == "lifted":
        rise = float(pos[2] - initial[obj][2])
        return f"the {d(task, obj)} was only {fmt_m(rise)} above where it started", {"rise_m": rise}
    if scene.attached is not None and scene.attached[0] == obj:
        return f"the {d(task, obj)} was still in the gripper", {}
    if name == "inside" and scene.bodies[args["container"]].kind == "socket":
        ok, tilt, above_rim = inserted(scene, obj, args["container"])
        centre, half, _ = _interior(scene, args["container"])
        local = _local(scene, args["container"], pos, moving_link=False) - centre
        if not ok and np.all(np.abs(local[:2]) <= half[:2]):
            socket = d(task, args["container"])
            measured = {"tilt_rad": tilt, "above_rim_m": above_rim}
            if tilt > INSERT_MAX_TILT_RAD:
                return (f"the {d(task, obj)} lay across the {socket}, tilted {math.degrees(tilt):.0f} degrees from "
                        "its axis, not inserted", measured)
            return (f"the {d(task, obj)} stopped on the rim of the {socket}, its lower end {fmt_m(above_rim)} "
                    "above the rim, not inserted" if above_rim >= 0 else
                    f"the {d(task, obj)} went only {fmt_m(above_rim)} into the {socket}, not fully inserted", measured)
    if name in ("on_top", "inside", "near"):
        other = args.get("support") or args.get("container") or args.get("target")
        opos = _reference_point(scene, other)
        horiz = math.hypot(pos[0] - opos[0], pos[1] - opos[1])
        word = {"on_top": "on", "inside": "inside", "near": "on"}[name]
        return (f"the {d(task, obj)} ended {fmt_m(horiz)} from the centre of the {d(task, other)}, not {word} it",
                {"distance_m": horiz, "height_m": float(pos[2] - opos[2])})
    if name == "upright":
        return f"the {d(task, obj)} fell over", {}
    return f"the {d(task, obj)} did not end up as the task needs ({name})", {}
