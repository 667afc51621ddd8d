"""Success predicates, registered by name and composed in task files.

A predicate expression is a mapping with one key: a registered predicate name with its arguments
(``{lifted: {object: red_block, height_m: 0.08}}``) or a combinator (``all``, ``any``: a list of
expressions; ``not``: one expression). Predicates read a :class:`SceneState` (the live
:class:`~failgen_core.sim.world.World` after the rollout plus settling, or a recorded step of an
episode, see :mod:`failgen_core.outcomes`) and the latched events of the episode (button presses),
through a :class:`PredicateContext`.

Geometry is measured in the world frame wherever "up" matters: a support that has toppled over
still has a top face (the highest face under the object), and an object lying on its side rests
on the table with the extent it now has along world z.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np


class SceneState(Protocol):
    """What a predicate reads: body geometry, poses and what the hand holds (World satisfies it)."""

    bodies: dict[str, Any]  # name -> Body (kind, half_extents, points, is_fixture)
    attached: tuple[str, int] | None  # (held body, constraint id) or None

    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion (x, y, z, w) of a body's base."""
        ...

    def link_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World pose of a fixture's moving link."""
        ...

    def joint_position(self, name: str) -> float:
        """Position of a fixture's joint; NaN for a free object."""
        ...


@dataclass
class PredicateContext:
    """What predicates may read: the scene now, initial poses and latched events."""

    world: SceneState
    initial_positions: dict[str, np.ndarray]  # body name -> base position at frame 0
    first_press_step: dict[str, int] = field(default_factory=dict)  # button -> first pressed step


PredicateFn = Callable[..., bool]
FREE_SHAPES = ("box", "cylinder", "sphere")
# Which body kinds each body-naming argument accepts, per predicate (checked at load time).
BODY_KINDS: dict[tuple[str, str], tuple[str, ...]] = {
    ("on_top", "support"): (*FREE_SHAPES, "plate", "shelf"),
    ("inside", "container"): ("tray", "lidbox", "drawer", "socket"),
    ("joint_above", "fixture"): ("drawer", "lidbox", "button", "door", "knob"),
    ("joint_below", "fixture"): ("drawer", "lidbox", "button", "door", "knob"),
    ("pressed", "button"): ("button",),
    ("pressed_in_order", "buttons"): ("button",),
}
PREDICATES: dict[str, PredicateFn] = {}
# Which arguments of a predicate name bodies (checked against the task's bodies at load time).
BODY_ARGS = ("object", "support", "container", "fixture", "button", "target")


def register(name: str) -> Callable[[PredicateFn], PredicateFn]:
    """Register a predicate function ``fn(ctx, **args) -> bool`` under ``name``."""

    def wrap(fn: PredicateFn) -> PredicateFn:
        PREDICATES[name] = fn
        return fn

    return wrap


def rotation_matrix(quat: np.ndarray | tuple[float, ...]) -> np.ndarray:
    """3x3 rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _local(world: SceneState, frame_name: str, point: np.ndarray, *, moving_link: bool) -> np.ndarray:
    pos, quat = world.link_pose(frame_name) if moving_link else world.body_pose(frame_name)
    return rotation_matrix(quat).T @ (np.asarray(point, dtype=float) - np.asarray(pos, dtype=float))


def _held(world: SceneState, name: str) -> bool:
    return world.attached is not None and world.attached[0] == name


def vertical_extent(body: Any, quat: np.ndarray | tuple[float, ...]) -> float:
    """Half the height, along world z, of a free body in orientation ``quat`` (a toppled bar is lower)."""
    rot = rotation_matrix(quat)
    hx, hy, hz = body.half_extents
    if body.kind == "sphere":
        return float(hx)
    if body.kind == "cylinder":
        c = abs(float(rot[2, 2]))
        return float(hz * c + hx * math.sqrt(max(0.0, 1 - c * c)))
    return float(abs(rot[2, 0]) * hx + abs(rot[2, 1]) * hy + abs(rot[2, 2]) * hz)


def top_under(body: Any, pos: np.ndarray, quat: np.ndarray, xy: np.ndarray, *, margin_m: float = 0.005) -> float | None:
    """World z of a free body's highest surface on the vertical line through ``xy``; None when the line misses it.

    The body is its oriented box (half extents grown by ``margin_m``), in whatever orientation it
    lies: the "top" of a block on its side is its side face.
    """
    rot = rotation_matrix(quat)
    origin = rot.T @ (np.array([xy[0], xy[1], 0.0]) - np.asarray(pos, dtype=float))
    direction = rot.T @ np.array([0.0, 0.0, 1.0])
    half = np.asarray(body.half_extents, dtype=float) + margin_m
    t_low, t_high = -math.inf, math.inf
    for i in range(3):
        if abs(direction[i]) < 1e-9:
            if abs(origin[i]) > half[i]:
                return None
            continue
        a = (-half[i] - origin[i]) / direction[i]
        b = (half[i] - origin[i]) / direction[i]
        t_low, t_high = max(t_low, min(a, b)), min(t_high, max(a, b))
    if t_low > t_high:
        return None
    return float(t_high - margin_m)


@register("lifted")
def lifted(ctx: PredicateContext, *, object: str, height_m: float = 0.08) -> bool:
    """The object's centre is at least ``height_m`` above where it started."""
    pos, _ = ctx.world.body_pose(object)
    return bool(pos[2] - ctx.initial_positions[object][2] >= height_m)


@register("on_top")
def on_top(ctx: PredicateContext, *, object: str, support: str, tolerance_m: float = 0.015) -> bool:
    """The object rests on the support's top face, within its footprint, and is not held.

    Heights are world z: the support's top is its highest surface under the object's centre, in
    whatever orientation the support lies (a toppled block still supports what rests on it), and the
    object's bottom is its centre minus its current vertical extent.
    """
    world = ctx.world
    obj, sup = world.bodies[object], world.bodies[support]
    obj_pos, obj_quat = world.body_pose(object)
    if sup.kind == "plate":
        local = _local(world, support, obj_pos, moving_link=False)
        if math.hypot(local[0], local[1]) > sup.points["radius"]:
            return False
        sup_pos, _ = world.body_pose(support)
        top: float | None = float(sup_pos[2]) + sup.points["top_z"]
    elif sup.kind == "shelf":
        local = _local(world, support, obj_pos, moving_link=False)
        if abs(local[0]) > sup.points["half_x"] or abs(local[1]) > sup.points["half_y"]:
            return False
        top = float(world.body_pose(support)[0][2]) + sup.points["top_z"]
    elif sup.is_fixture:
        raise ValueError(f"on_top: support {support!r} of kind {sup.kind} has no top face")
    else:
        sup_pos, sup_quat = world.body_pose(support)
        top = top_under(sup, sup_pos, sup_quat, obj_pos)
    if top is None:
        return False
    bottom = float(obj_pos[2]) - vertical_extent(obj, obj_quat)
    return bool(abs(bottom - top) <= tolerance_m and not _held(world, object))


def _interior(world: SceneState, name: str) -> tuple[np.ndarray, np.ndarray, bool]:
    """Centre, half extents (local) and whether the frame is the moving link."""
    body = world.bodies[name]
    p = body.points
    if body.kind == "tray":
        h = p["inner_half"]
        return np.array([0, 0, p["floor_z"] + 0.04]), np.array([h, h, 0.05]), False
    if body.kind == "lidbox":
        h = p["size"] / 2 - 0.008
        return np.array([0, 0, p["hinge_z"] / 2 + 0.004]), np.array([h, h, p["hinge_z"] / 2]), False
    if body.kind == "drawer":
        # Drawer link frame coincides with the cabinet frame at q = 0.
        return np.array([0, 0, p["floor_z"] + 0.04]), np.array([0.085, 0.11, 0.05]), True
    if body.kind == "socket":
        h = p["hole_half"]
        return np.array([0, 0, p["floor_z"] + 0.06]), np.array([h, h, 0.06]), False
    raise ValueError(f"inside: {name!r} of kind {body.kind} is not a container")


INSERT_MAX_TILT_RAD = 0.45  # an inserted body's long axis within this of the socket's axis (about 26 degrees)
INSERT_BELOW_RIM_M = 0.01  # and its lowest point at least this far below the rim


def inserted(world: SceneState, object: str, socket: str) -> tuple[bool, float, float]:
    """Whether a body stands in a socket as a person would call it inserted.

    Returns:
        (inserted, tilt of the body's long axis from the socket's axis in radians, height of the
        body's lowest point above the socket's rim in metres; negative: below it).
    """
    body = world.bodies[object]
    pos, quat = world.body_pose(object)
    spos, squat = world.body_pose(socket)
    srot, rot = rotation_matrix(squat), rotation_matrix(quat)
    axis = srot[:, 2]
    half = np.asarray(body.half_extents, dtype=float)
    long_axis = rot[:, int(np.argmax(half))]
    tilt = math.acos(min(1.0, abs(float(np.dot(long_axis, axis)))))
    along = rot.T @ axis  # the socket's axis in the body's frame
    if body.kind == "cylinder":
        c = abs(float(along[2]))
        extent = float(half[2] * c + half[0] * math.sqrt(max(0.0, 1 - c * c)))
    else:
        extent = float(np.abs(along) @ half)
    base = float(np.dot(np.asarray(pos, dtype=float) - np.asarray(spos, dtype=float), axis)) - extent
    above_rim = base - world.bodies[socket].points["top_z"]
    ok = tilt <= INSERT_MAX_TILT_RAD and above_rim <= -INSERT_BELOW_RIM_M
    return ok, tilt, above_rim


@register("inside")
def inside(ctx: PredicateContext, *, object: str, container: str) -> bool:
    """The object's centre lies within the container's interior box, and it is not held.

    In a socket the object must also be inserted (:func:`inserted`): its long axis along the
    socket's axis and its lowest point below the rim, not lying across the hole or resting on the rim.
    """
    world = ctx.world
    centre, half, moving = _interior(world, container)
    local = _local(world, container, world.body_pose(object)[0], moving_link=moving) - centre
    ok = bool(np.all(np.abs(local) <= half) and not _held(world, object))
    if ok and world.bodies[container].kind == "socket":
        ok = inserted(world, object, container)[0]
    return ok


@register("joint_above")
def joint_above(ctx: PredicateContext, *, fixture: str, value: float) -> bool:
    """The fixture's joint position is above ``value`` (m or rad)."""
    return ctx.world.joint_position(fixture) > value


@register("joint_below")
def joint_below(ctx: PredicateContext, *, fixture: str, value: float) -> bool:
    """The fixture's joint position is below ``value`` (m or rad)."""
    return ctx.world.joint_position(fixture) < value


@register("pressed")
def pressed(ctx: PredicateContext, *, button: str) -> bool:
    """The button was pressed at some step of the episode (latched)."""
    return button in ctx.first_press_step


@register("pressed_in_order")
def pressed_in_order(ctx: PredicateContext, *, buttons: list[str]) -> bool:
    """Every listed button was pressed, and first pressed in the listed order."""
    steps = [ctx.first_press_step.get(b) for b in buttons]
    if any(s is None for s in steps):
        return False
    return all(a < b for a, b in zip(steps, steps[1:], strict=False))  # type: ignore[operator]


@register("upright")
def upright(ctx: PredicateContext, *, object: str, max_tilt_rad: float = 0.3) -> bool:
    """The object's z axis is within ``max_tilt_rad`` of vertical."""
    _, quat = ctx.world.body_pose(object)
    x, y, z, w = quat
    cos_tilt = 1 - 2 * (x * x + y * y)
    return bool(cos_tilt >= math.cos(max_tilt_rad))


@register("near")
def near(ctx: PredicateContext, *, object: str, target: str, radius_m: float = 0.03) -> bool:
    """The object's centre is within ``radius_m`` (horizontal) of the target body's centre."""
    a, _ = ctx.world.body_pose(object)
    b, _ = ctx.world.body_pose(target)
    return bool(math.hypot(a[0] - b[0], a[1] - b[1]) <= radius_m)


@register("on_table")
def on_table(ctx: PredicateContext, *, object: str, tolerance_m: float = 0.01) -> bool:
    """The object rests on the table (its bottom, in its current orientation, at table height) and is not held."""
    pos, quat = ctx.world.body_pose(object)
    half = vertical_extent(ctx.world.bodies[object], quat)
    return bool(abs(pos[2] - half) <= tolerance_m and not _held(ctx.world, object))


COMBINATORS = ("all", "any", "not")


def _expected_type(annotation: str) -> tuple[type, ...]:
    return {"str": (str,), "float": (int, float), "int": (int,), "list[str]": (list,)}.get(annotation, (object,))


def validate_predicate(expr: Any, body_kinds: dict[str, str], *, key: str) -> None:
    """Check an expression's structure, predicate names, argument names, types and body references.

    Args:
        expr: the expression (a one-key mapping).
        body_kinds: the task's bodies, name -> kind (box, cylinder, sphere or a fixture kind).
        key: the key path of ``expr`` for messages.

    Raises:
        ValueError: with the key path (e.g. ``success.all[1].lifted.object``) and what was expected.
    """
    if not isinstance(expr, dict) or len(expr) != 1:
        raise ValueError(f"{key}: expected a mapping with exactly one predicate or combinator")
    (name, args), = expr.items()
    if name in ("all", "any"):
        if not isinstance(args, list) or not args:
            raise ValueError(f"{key}.{name}: expected a non-empty list of predicates")
        for i, sub in enumerate(args):
            validate_predicate(sub, body_kinds, key=f"{key}.{name}[{i}]")
        return
    if name == "not":
        validate_predicate(args, body_kinds, key=f"{key}.not")
        return
    if name not in PREDICATES:
        raise ValueError(f"{key}: unknown predicate {name!r}; known: {', '.join(sorted(PREDICATES))}")
    if not isinstance(args, dict):
        raise ValueError(f"{key}.{name}: expected a mapping of arguments")
    sig = inspect.signature(PREDICATES[name])
    params = {p: v for p, v in sig.parameters.items() if p != "ctx"}
    for arg in args:
        if arg not in params:
            raise ValueError(f"{key}.{name}.{arg}: unknown argument; expected one of {sorted(params)}")
    for arg, param in params.items():
        if param.default is inspect.Parameter.empty and arg not in args:
            raise ValueError(f"{key}.{name}.{arg}: missing required argument")
    for arg, value in args.items():
        expected = _expected_type(str(params[arg].annotation))
        if not isinstance(value, expected) or isinstance(value, bool):
            names = " or ".join(t.__name__ for t in expected)
            raise ValueError(f"{key}.{name}.{arg}: expected {names}, got {value!r}")
        refs = value if arg == "buttons" else ([value] if arg in BODY_ARGS else [])
        for ref in refs:
            if ref not in body_kinds:
                raise ValueError(f"{key}.{name}.{arg}: unknown body {ref!r}")
            allowed = BODY_KINDS.get((name, arg))
            if allowed is not None and body_kinds[ref] not in allowed:
                raise ValueError(f"{key}.{name}.{arg}: {ref!r} is a {body_kinds[ref]}; expected one of "
                                 f"{', '.join(allowed)}")


def evaluate(expr: dict[str, Any], ctx: PredicateContext) -> bool:
    """Evaluate a validated predicate expression."""
    (name, args), = expr.items()
    if name == "all":
        return all(evaluate(sub, ctx) for sub in args)
    if name == "any":
        return any(evaluate(sub, ctx) for sub in args)
    if name == "not":
        return not evaluate(args, ctx)
    return bool(PREDICATES[name](ctx, **args))


def bodies_in(expr: dict[str, Any]) -> list[str]:
    """Body names referenced by an expression (the task-relevant bodies)."""
    (name, args), = expr.items()
    if name in ("all", "any"):
        return [b for sub in args for b in bodies_in(sub)]
    if name == "not":
        return bodies_in(args)
    out: list[str] = []
    for arg, value in args.items():
        if arg == "buttons":
            out.extend(value)
        elif arg in BODY_ARGS:
            out.append(value)
    return out
