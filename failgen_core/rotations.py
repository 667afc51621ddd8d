"""Gimbal-safe rotation arithmetic on unit quaternions (x, y, z, w).

Angles the project states or checks are never differences of Euler angles: near a pitch of 90
degrees roll and yaw trade places and an Euler difference can read 105 degrees for a 93 degree
turn. Instead:

* the size of a rotation between two orientations is the geodesic angle (:func:`geodesic_angle`);
* the part of it about a named axis is the twist of a swing-twist decomposition (:func:`twist_about`),
  the rest is the swing.

The named axes of the rotation failure types (:data:`AXIS_FRAMES`): roll (x) and pitch (y) are the
gripper's own x and y axes (the axes an Euler roll or pitch offset turns about whenever the hand
is not pitched sideways), yaw (z) is the world's vertical axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: Which frame each rotation axis is taken in: "local" (the gripper's own axis) or "world".
AXIS_FRAMES: dict[str, str] = {"x": "local", "y": "local", "z": "world"}
_UNIT = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}

Quat = np.ndarray | Sequence[float]


def _unit(q: Quat) -> np.ndarray:
    a = np.asarray(q, dtype=float)
    return a / np.linalg.norm(a)


def quat_mul(a: Quat, b: Quat) -> np.ndarray:
    """The Hamilton product ``a * b`` (apply ``b`` first, then ``a``)."""
    x1, y1, z1, w1 = (float(v) for v in a)
    x2, y2, z2, w2 = (float(v) for v in b)
    return np.array([
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
    ])


def quat_conj(q: Quat) -> np.ndarray:
    """The inverse of a unit quaternion."""
    x, y, z, w = (float(v) for v in q)
    return np.array([-x, -y, -z, w])


def axis_angle(axis: Sequence[float] | np.ndarray, angle: float) -> np.ndarray:
    """The quaternion of a rotation by ``angle`` radians about ``axis`` (right-hand rule)."""
    u = np.asarray(axis, dtype=float)
    u = u / np.linalg.norm(u)
    s = math.sin(angle / 2)
    return np.array([u[0] * s, u[1] * s, u[2] * s, math.cos(angle / 2)])


def geodesic_angle(a: Quat, b: Quat) -> float:
    """The angle of the smallest rotation taking orientation ``a`` to ``b``, in [0, pi]."""
    dot = abs(float(np.dot(_unit(a), _unit(b))))
    return 2.0 * math.acos(min(1.0, dot))


def twist_about(q: Quat, axis: Sequence[float] | np.ndarray) -> float:
    """Signed angle of the twist of rotation ``q`` about ``axis`` (swing-twist decomposition), in (-pi, pi]."""
    u = np.asarray(axis, dtype=float)
    u = u / np.linalg.norm(u)
    r = _unit(q)
    p = float(np.dot(r[:3], u))
    w = float(r[3])
    if abs(p) < 1e-12 and abs(w) < 1e-12:  # a half turn about an axis perpendicular to ``axis``: no twist
        return 0.0
    angle = 2.0 * math.atan2(p, w)
    return float((angle + math.pi) % (2 * math.pi) - math.pi) if abs(angle) > math.pi else float(angle)


def relative_rotation(reached: Quat, expected: Quat, axis: str) -> np.ndarray:
    """The rotation from ``expected`` to ``reached`` in the frame ``AXIS_FRAMES[axis]`` names."""
    if AXIS_FRAMES[axis] == "local":
        return quat_mul(quat_conj(_unit(expected)), _unit(reached))
    return quat_mul(_unit(reached), quat_conj(_unit(expected)))


def twist_between(reached: Quat, expected: Quat, axis: str) -> float:
    """Signed twist about the named axis ("x", "y", "z") of the turn from ``expected`` to ``reached``."""
    return twist_about(relative_rotation(reached, expected, axis), _UNIT[axis])


def swing_between(reached: Quat, expected: Quat, axis: str) -> float:
    """The rest of the turn from ``expected`` to ``reached`` once its twist about the named axis is removed."""
    r = relative_rotation(reached, expected, axis)
    twist = axis_angle(_UNIT[axis], twist_about(r, _UNIT[axis]))
    return geodesic_angle(quat_mul(r, quat_conj(twist)), (0.0, 0.0, 0.0, 1.0))


def rotate_about(q: Quat, axis: str, angle: float) -> np.ndarray:
    """Orientation ``q`` turned by ``angle`` about the named axis (its twist from ``q`` is ``angle``)."""
    turn = axis_angle(_UNIT[axis], angle)
    out = quat_mul(_unit(q), turn) if AXIS_FRAMES[axis] == "local" else quat_mul(turn, _unit(q))
    return out / np.linalg.norm(out)


__all__ = ["AXIS_FRAMES", "axis_angle", "geodesic_angle", "quat_conj", "quat_mul", "relative_rotation",
           "rotate_about", "swing_between", "twist_about", "twist_between"]
