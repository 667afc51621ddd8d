"""Scene assets: primitive objects and articulated fixtures generated as URDF at run time.

Fixtures (drawer cabinet, lidded box, push button, tray, plate, shelf, socket, hinged cupboard
door, dial knob) are written as URDF text into a per-process cache folder keyed by the hash of their parameters, then loaded by pybullet. All
lengths are metres, masses kilograms, angles radians.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

COLORS: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.12, 0.12, 1.0),
    "green": (0.15, 0.7, 0.2, 1.0),
    "blue": (0.15, 0.3, 0.85, 1.0),
    "yellow": (0.95, 0.85, 0.15, 1.0),
    "orange": (0.95, 0.5, 0.1, 1.0),
    "purple": (0.55, 0.2, 0.7, 1.0),
    "pink": (0.95, 0.45, 0.65, 1.0),
    "cyan": (0.1, 0.75, 0.8, 1.0),
    "white": (0.92, 0.92, 0.92, 1.0),
    "grey": (0.5, 0.5, 0.5, 1.0),
    "brown": (0.55, 0.35, 0.2, 1.0),
    "black": (0.1, 0.1, 0.1, 1.0),
    "wood": (0.72, 0.56, 0.38, 1.0),
}


def rgba(color: str | list[float] | tuple[float, ...]) -> tuple[float, float, float, float]:
    """An RGBA tuple from a colour name or a 3/4-element list."""
    if isinstance(color, str):
        if color not in COLORS:
            raise ValueError(f"unknown colour {color!r}; known: {', '.join(sorted(COLORS))}")
        return COLORS[color]
    values = tuple(float(c) for c in color)
    if len(values) == 3:
        return (*values, 1.0)  # type: ignore[return-value]
    if len(values) == 4:
        return values  # type: ignore[return-value]
    raise ValueError(f"colour must be a name or 3/4 numbers, got {color!r}")


def _cache_dir() -> Path:
    path = Path(tempfile.gettempdir()) / f"failatlas-urdf-{os.getuid()}"
    path.mkdir(parents=True, exist_ok=True)
    return path


def write_urdf(text: str, stem: str) -> Path:
    """Write URDF ``text`` into the cache (atomic rename, content-addressed) and return its path."""
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    path = _cache_dir() / f"{stem}-{digest}.urdf"
    if not path.exists():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return path


def _f(v: float) -> str:
    return f"{v:.5f}"


def _vec(v: tuple[float, ...] | list[float]) -> str:
    return " ".join(_f(x) for x in v)


def _material(color: tuple[float, float, float, float]) -> str:
    return f'<material name="c{abs(hash(color)) % 10**8}"><color rgba="{_vec(color)}"/></material>'


def _box(size: tuple[float, float, float], xyz: tuple[float, float, float], color: tuple[float, ...]) -> str:
    geom = f'<geometry><box size="{_vec(size)}"/></geometry>'
    origin = f'<origin xyz="{_vec(xyz)}" rpy="0 0 0"/>'
    return (
        f"<visual>{origin}{geom}{_material(tuple(color))}</visual>"  # type: ignore[arg-type]
        f"<collision>{origin}{geom}</collision>"
    )


def _cyl(radius: float, length: float, xyz: tuple[float, float, float], color: tuple[float, ...]) -> str:
    geom = f'<geometry><cylinder radius="{_f(radius)}" length="{_f(length)}"/></geometry>'
    origin = f'<origin xyz="{_vec(xyz)}" rpy="0 0 0"/>'
    return (
        f"<visual>{origin}{geom}{_material(tuple(color))}</visual>"  # type: ignore[arg-type]
        f"<collision>{origin}{geom}</collision>"
    )


def _inertial(mass: float, extent: float = 0.1, com: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> str:
    inertia = max(mass * extent * extent / 6.0, 1e-6)
    return (
        f'<inertial><origin xyz="{_vec(com)}"/><mass value="{_f(mass)}"/>'
        f'<inertia ixx="{inertia:.7f}" ixy="0" ixz="0" iyy="{inertia:.7f}" iyz="0" izz="{inertia:.7f}"/></inertial>'
    )


def _open_box(size: float, height: float, wall: float, color: tuple[float, ...]) -> str:
    """Floor and four walls of a square open box centred on the origin (its floor at z = 0)."""
    s, h, t = size, height, wall
    return "".join(
        [
            _box((s, s, t), (0, 0, t / 2), color),
            _box((s, t, h), (0, s / 2 - t / 2, h / 2), color),
            _box((s, t, h), (0, -s / 2 + t / 2, h / 2), color),
            _box((t, s, h), (s / 2 - t / 2, 0, h / 2), color),
            _box((t, s, h), (-s / 2 + t / 2, 0, h / 2), color),
        ]
    )


def _link(name: str, body: str, mass: float, extent: float = 0.1,
          com: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> str:
    return f'<link name="{name}">{_inertial(mass, extent, com)}{body}</link>'


def _jointed_urdf(robot: str, parent: str, child: str, *, joint: str, kind: str, parent_name: str, child_name: str,
                  origin: str, axis: str, lower: float | str, upper: float | str, effort: float, velocity: float,
                  damping: float) -> str:
    """URDF of a fixture made of two links (already written by :func:`_link`) and the joint between them."""
    return f"""<?xml version="1.0"?>
<robot name="{robot}">
  {parent}
  {child}
  <joint name="{joint}" type="{kind}">
    <parent link="{parent_name}"/><child link="{child_name}"/>
    <origin xyz="{origin}" rpy="0 0 0"/><axis xyz="{axis}"/>
    <limit lower="{lower}" upper="{upper}" effort="{effort}" velocity="{velocity}"/>
    <dynamics damping="{damping}" friction="0.0"/>
  </joint>
</robot>"""


@dataclass(frozen=True)
class DrawerGeometry:
    """Dimensions of the generated drawer cabinet (cavity faces -x, towards the robot)."""

    depth_m: float = 0.20  # cabinet extent along x
    width_m: float = 0.26  # cabinet extent along y
    height_m: float = 0.14  # cabinet extent along z
    wall_m: float = 0.01
    travel_m: float = 0.16  # prismatic joint upper limit (fully open)
    handle_gap_m: float = 0.05  # distance between drawer front and handle bar


def drawer_urdf(color: tuple[float, ...], geom: DrawerGeometry = DrawerGeometry()) -> tuple[str, dict[str, float]]:
    """URDF of a cabinet with one drawer on a prismatic joint (+q pulls it out along -x).

    Returns:
        The URDF text and named local points (relative to the base frame): ``handle_x``,
        ``handle_z``, ``floor_z`` (drawer floor top), ``front_x`` (drawer front face at q=0).
    """
    d, w, h, t = geom.depth_m, geom.width_m, geom.height_m, geom.wall_m
    wood = rgba("wood")
    body = "".join(
        [
            _box((d, w, t), (0, 0, h - t / 2), color),  # top
            _box((d, w, t), (0, 0, t / 2), color),  # bottom
            _box((d, t, h), (0, w / 2 - t / 2, h / 2), color),  # +y side
            _box((d, t, h), (0, -w / 2 + t / 2, h / 2), color),  # -y side
            _box((t, w, h), (d / 2 - t / 2, 0, h / 2), color),  # back
        ]
    )
    dd, dw, dh = d - 2 * t - 0.004, w - 2 * t - 0.006, h - 2 * t - 0.01
    z0 = t + 0.003  # drawer bottom surface
    front_x = -d / 2 + t / 2
    drawer = "".join(
        [
            _box((dd, dw, t), (0, 0, z0 + t / 2), wood),  # floor
            _box((t, dw, dh), (-dd / 2 + t / 2, 0, z0 + dh / 2), wood),  # front
            _box((t, dw, dh * 0.7), (dd / 2 - t / 2, 0, z0 + dh * 0.35), wood),  # back
            _box((dd, t, dh * 0.7), (0, dw / 2 - t / 2, z0 + dh * 0.35), wood),
            _box((dd, t, dh * 0.7), (0, -dw / 2 + t / 2, z0 + dh * 0.35), wood),
        ]
    )
    # A vertical bar standing off the drawer front: pinched between the fingers along y.
    gap = geom.handle_gap_m
    handle_z = z0 + dh * 0.5
    handle_x = -dd / 2 - gap
    handle = "".join(
        [
            _box((0.016, 0.016, 0.06), (handle_x, 0, handle_z), rgba("grey")),
            _box((gap, 0.014, 0.014), (-dd / 2 - gap / 2, 0, handle_z - 0.015), rgba("grey")),
        ]
    )
    text = _jointed_urdf(
        "drawer", _link("cabinet", body, 5.0, 0.2), _link("drawer", drawer + handle, 0.4, 0.15),
        joint="slide", kind="prismatic", parent_name="cabinet", child_name="drawer",
        origin="0 0 0", axis="-1 0 0", lower=0, upper=_f(geom.travel_m), effort=100, velocity=1.0, damping=2.0)
    points = {"handle_x": handle_x, "handle_z": handle_z, "floor_z": z0 + t, "front_x": front_x - dd / 2}
    return text, points


def lidbox_urdf(
    color: tuple[float, ...], *, size_m: float = 0.16, height_m: float = 0.07
) -> tuple[str, dict[str, float]]:
    """URDF of an open box whose lid hinges on its back (+x) edge (+q lifts the front edge).

    Returns:
        The URDF text and local points: ``hinge_x``, ``hinge_z``, ``lid_length``, ``knob_height``.
    """
    s, h, t = size_m, height_m, 0.008
    walls = _open_box(s, h, t, color)
    lid_t = 0.014
    lid_len = s + 0.004
    knob_h = 0.03
    # The lid link frame sits on the hinge line; the lid extends towards -x.
    lid = _box((lid_len, s + 0.004, lid_t), (-lid_len / 2, 0, lid_t / 2), rgba("white"))
    knob = _box((0.016, 0.095, knob_h), (-lid_len + 0.02, 0, lid_t + knob_h / 2), rgba("grey"))
    text = _jointed_urdf(
        "lidbox", _link("box", walls, 3.0, 0.15), _link("lid", lid + knob, 0.15, 0.12, com=(-lid_len / 2, 0.0, lid_t / 2)),
        joint="hinge", kind="revolute", parent_name="box", child_name="lid",
        origin=f"{_f(s / 2)} 0 {_f(h)}", axis="0 1 0", lower=0, upper=1.9, effort=50, velocity=2.0, damping=0.02)
    return text, {"hinge_x": s / 2, "hinge_z": h, "lid_length": lid_len, "knob_height": lid_t + knob_h,
                  "knob_offset": lid_len - 0.02, "size": s}


def button_urdf(color: tuple[float, ...]) -> tuple[str, dict[str, float]]:
    """URDF of a push button: a base block and a cap on a prismatic joint (-z, limited travel).

    Returns:
        The URDF text and local points: ``top_z`` (cap top at rest), ``travel``.
    """
    base_h = 0.03
    cap_h = 0.02
    travel = 0.012
    base = _box((0.08, 0.08, base_h), (0, 0, base_h / 2), rgba("grey"))
    cap = _cyl(0.022, cap_h, (0, 0, cap_h / 2), color)
    text = _jointed_urdf(
        "button", _link("base", base, 2.0, 0.08), _link("cap", cap, 0.05, 0.04),
        joint="press", kind="prismatic", parent_name="base", child_name="cap",
        origin=f"0 0 {_f(base_h - 0.004)}", axis="0 0 -1", lower=0, upper=_f(travel), effort=50, velocity=1.0, damping=0.2)
    return text, {"top_z": base_h - 0.004 + cap_h, "travel": travel}


def tray_urdf(color: tuple[float, ...], *, size_m: float = 0.16, wall_h_m: float = 0.025) -> tuple[str, dict[str, float]]:
    """URDF of a shallow square tray (one rigid link).

    Returns:
        The URDF text and local points: ``inner_half`` (half inner width), ``floor_z``.
    """
    s, h, t = size_m, wall_h_m, 0.006
    body = _open_box(s, h, t, color)
    text = f"""<?xml version="1.0"?>
<robot name="tray">{_link("tray", body, 1.0, 0.15)}</robot>"""
    return text, {"inner_half": s / 2 - t, "floor_z": t, "wall_h": h}


def plate_urdf(color: tuple[float, ...], *, radius_m: float = 0.065) -> tuple[str, dict[str, float]]:
    """URDF of a flat round plate (one rigid link). Local points: ``radius``, ``top_z``."""
    h = 0.012
    body = _cyl(radius_m, h, (0, 0, h / 2), color)
    text = f"""<?xml version="1.0"?>
<robot name="plate">{_link("plate", body, 0.5, radius_m)}</robot>"""
    return text, {"radius": radius_m, "top_z": h}


def marker_urdf(color: tuple[float, ...], *, size_m: float = 0.07) -> tuple[str, dict[str, float]]:
    """URDF of a flat target marker with no collision (visual only)."""
    origin = '<origin xyz="0 0 0.0005" rpy="0 0 0"/>'
    geom = f'<geometry><box size="{_f(size_m)} {_f(size_m)} 0.001"/></geometry>'
    body = f"<visual>{origin}{geom}{_material(tuple(color))}</visual>"  # type: ignore[arg-type]
    text = f"""<?xml version="1.0"?>
<robot name="marker">{_link("marker", body, 0.0, size_m)}</robot>"""
    return text, {"half": size_m / 2}


def shelf_urdf(color: tuple[float, ...], *, depth_m: float = 0.14, width_m: float = 0.24,
               height_m: float = 0.09) -> tuple[str, dict[str, float]]:
    """URDF of a low shelf: a board on two side panels (one rigid link), open at the front and back.

    Returns:
        The URDF text and local points: ``top_z`` (board top), ``half_x``, ``half_y`` (board half size).
    """
    d, w, h, t = depth_m, width_m, height_m, 0.015
    body = "".join([
        _box((d, w, t), (0, 0, h - t / 2), color),  # board
        _box((d, t, h - t), (0, w / 2 - t / 2, (h - t) / 2), color),  # +y panel
        _box((d, t, h - t), (0, -w / 2 + t / 2, (h - t) / 2), color),  # -y panel
    ])
    text = f"""<?xml version="1.0"?>
<robot name="shelf">{_link("shelf", body, 3.0, 0.2)}</robot>"""
    return text, {"top_z": h, "half_x": d / 2, "half_y": w / 2}


def socket_urdf(color: tuple[float, ...], *, outer_m: float = 0.10, hole_m: float = 0.05,
                depth_m: float = 0.04) -> tuple[str, dict[str, float]]:
    """URDF of a peg socket: a square block with a square hole (floor and four walls, one rigid link).

    Returns:
        The URDF text and local points: ``floor_z`` (hole floor), ``top_z`` (rim), ``hole_half``.
    """
    o, hole, d, f = outer_m, hole_m, depth_m, 0.006
    wall = (o - hole) / 2
    body = "".join([
        _box((o, o, f), (0, 0, f / 2), color),
        _box((o, wall, d), (0, hole / 2 + wall / 2, f + d / 2), color),
        _box((o, wall, d), (0, -hole / 2 - wall / 2, f + d / 2), color),
        _box((wall, hole, d), (hole / 2 + wall / 2, 0, f + d / 2), color),
        _box((wall, hole, d), (-hole / 2 - wall / 2, 0, f + d / 2), color),
    ])
    text = f"""<?xml version="1.0"?>
<robot name="socket">{_link("socket", body, 2.0, 0.1)}</robot>"""
    return text, {"floor_z": f, "top_z": f + d, "hole_half": hole / 2}


def door_urdf(color: tuple[float, ...], *, depth_m: float = 0.14, width_m: float = 0.2,
              height_m: float = 0.14) -> tuple[str, dict[str, float]]:
    """URDF of an open-topped crate whose front (-x) door hinges on its +y edge.

    The crate has no top board, so a hand pushing the door shut near the crate's front does not hit
    it.

    The door link's frame sits on the hinge line; +q swings the door's free (-y) edge out towards
    the robot (-x). A vertical handle bar stands off the door's front near its free edge.

    Returns:
        The URDF text and local points (base frame at q = 0): ``hinge_x``, ``hinge_y``,
        ``handle_r`` (hinge to handle, along the door), ``handle_gap`` (front face to the bar),
        ``handle_z``, ``width``, ``height``, ``thick`` (door thickness), ``floor_z``.
    """
    d, w, h, t = depth_m, width_m, height_m, 0.01
    body = "".join([
        _box((d, w, t), (0, 0, t / 2), color),  # bottom
        _box((d, t, h), (0, w / 2 - t / 2, h / 2), color),  # +y side
        _box((d, t, h), (0, -w / 2 + t / 2, h / 2), color),  # -y side
        _box((t, w, h), (d / 2 - t / 2, 0, h / 2), color),  # back
    ])
    thick, gap = 0.012, 0.04
    door_w, door_h = w - 0.004, h - 0.004
    hinge_x, hinge_y = -d / 2 - thick / 2 - 0.002, w / 2
    handle_r = door_w - 0.035
    handle_z = h * 0.55
    panel = _box((thick, door_w, door_h), (0, -door_w / 2, h / 2), rgba("white"))
    handle = "".join([
        _box((0.016, 0.016, 0.07), (-thick / 2 - gap, -handle_r, handle_z), rgba("grey")),
        _box((gap, 0.012, 0.012), (-thick / 2 - gap / 2, -handle_r, handle_z + 0.025), rgba("grey")),
        _box((gap, 0.012, 0.012), (-thick / 2 - gap / 2, -handle_r, handle_z - 0.025), rgba("grey")),
    ])
    text = _jointed_urdf(
        "door", _link("crate", body, 5.0, 0.2), _link("door", panel + handle, 0.3, 0.12, com=(0.0, -door_w / 2, h / 2)),
        joint="hinge", kind="revolute", parent_name="crate", child_name="door",
        origin=f"{_f(hinge_x)} {_f(hinge_y)} 0", axis="0 0 -1", lower=0, upper=1.7, effort=50, velocity=2.0, damping=0.05)
    return text, {"hinge_x": hinge_x, "hinge_y": hinge_y, "handle_r": handle_r, "handle_gap": thick / 2 + gap,
                  "handle_z": handle_z, "width": door_w, "height": door_h, "thick": thick, "floor_z": t}


def knob_urdf(color: tuple[float, ...], *, base_m: float = 0.09, base_h_m: float = 0.03) -> tuple[str, dict[str, float]]:
    """URDF of a dial: a base block and a round knob with a grip bar on a vertical revolute joint.

    +q turns the knob counter-clockwise seen from above; the grip bar lies along the knob's local x
    at q = 0 (the fingers close on its width), and a pointer marks the knob's front.

    Returns:
        The URDF text and local points: ``top_z`` (grip bar top), ``grip_z`` (where the fingers close).
    """
    cap_h, bar_h = 0.012, 0.03
    base = "".join([
        _box((base_m, base_m, base_h_m), (0, 0, base_h_m / 2), rgba("grey")),
        _box((0.006, 0.03, 0.002), (-base_m / 2 + 0.012, 0, base_h_m + 0.001), rgba("white")),  # zero mark
    ])
    knob = "".join([
        _cyl(0.032, cap_h, (0, 0, cap_h / 2), color),
        _box((0.06, 0.014, bar_h), (0, 0, cap_h + bar_h / 2), color),
        _box((0.012, 0.016, 0.004), (-0.024, 0, cap_h + bar_h + 0.002), rgba("white")),  # pointer
    ])
    text = _jointed_urdf(
        "knob", _link("base", base, 2.0, 0.09), _link("knob", knob, 0.05, 0.04),
        joint="turn", kind="revolute", parent_name="base", child_name="knob",
        origin=f"0 0 {_f(base_h_m)}", axis="0 0 1", lower=-3.0, upper=3.0, effort=20, velocity=3.0, damping=0.01)
    return text, {"top_z": base_h_m + cap_h + bar_h, "grip_z": base_h_m + cap_h + bar_h * 0.55}


# Fixture kind -> URDF builder (colour -> URDF text, named local points). World.add_fixture loads these;
# failgen_core.generation.scene_record rebuilds the same text to record each fixture's visual geometry.
FIXTURE_BUILDERS = {
    "drawer": drawer_urdf,
    "lidbox": lidbox_urdf,
    "button": button_urdf,
    "tray": tray_urdf,
    "plate": plate_urdf,
    "marker": marker_urdf,
    "shelf": shelf_urdf,
    "socket": socket_urdf,
    "door": door_urdf,
    "knob": knob_urdf,
}
# The articulated kinds (one joint, index 0) and their joint's unit: prismatic m, revolute rad.
JOINT_UNITS = {"drawer": "m", "lidbox": "rad", "button": "m", "door": "rad", "knob": "rad"}


def fixture_point(kind: str, p: dict[str, float], point: str, angle: float = 0.0, normal: float = 0.0) -> np.ndarray:
    """A named point of a door or knob in the fixture's base frame, for a keyframe's ``angle`` / ``normal``.

    Door: ``door_handle`` (the bar's middle with the door at ``angle``), ``door_arc`` (the middle of the
    door's front face, ``normal`` metres out of it), ``center``. Knob: ``grip`` (where the fingers
    close on the grip bar), ``top``, ``center``.

    Raises:
        ValueError: a point the kind does not have.
    """
    if kind == "door" and point in ("door_handle", "door_arc"):
        if point == "door_handle":
            x, y, z = -p["handle_gap"], -p["handle_r"], p["handle_z"]
        else:
            x, y, z = -(p["thick"] / 2 + normal), -p["width"] / 2, p["height"] / 2
        c, s = math.cos(angle), math.sin(angle)  # the door turns by -angle about z (axis 0 0 -1)
        return np.array([p["hinge_x"] + x * c + y * s, p["hinge_y"] - x * s + y * c, z])
    if kind == "door" and point == "center":
        return np.array([0.0, 0.0, p["floor_z"]])
    if kind == "knob" and point == "grip":
        return np.array([0.0, 0.0, p["grip_z"]])
    if kind == "knob" and point == "top":
        return np.array([0.0, 0.0, p["top_z"]])
    if kind == "knob" and point == "center":
        return np.array([0.0, 0.0, p["top_z"] / 2])
    raise ValueError(f"unknown point {point!r} of a {kind} fixture")
