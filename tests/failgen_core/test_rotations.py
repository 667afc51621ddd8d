"""Gimbal-safe angles: twists about the named axis, also at a pitch of 85-95 degrees."""

from __future__ import annotations

import math

import numpy as np
import pytest

from failgen_core.episode import Target
from failgen_core.failures.types import FAILURE_CLASSES, make_injection
from failgen_core.rotations import geodesic_angle, rotate_about, swing_between, twist_between
from failgen_core.sim.motion import euler_to_quat, quat_to_euler


@pytest.mark.parametrize("pitch_deg", [85.0, 88.0, 90.0, 92.0, 95.0])
@pytest.mark.parametrize("axis", ["x", "y", "z"])
@pytest.mark.parametrize("delta_deg", [-93.0, -39.0, 30.0, 54.0, 89.0])
def test_the_injected_turn_is_the_measured_twist_near_gimbal_lock(pitch_deg: float, axis: str,
                                                                   delta_deg: float) -> None:
    expected = euler_to_quat((0.3, math.radians(pitch_deg), 1.1))
    delta = math.radians(delta_deg)
    injection = make_injection(f"rotation_{axis}", 0, {"axis": axis, "delta_rad": delta})
    target = injection.modify_target(0, Target(np.zeros(3), expected, "none"), None)
    assert twist_between(target.quat, expected, axis) == pytest.approx(delta, abs=1e-6)
    assert geodesic_angle(target.quat, expected) == pytest.approx(abs(delta), abs=1e-6)
    assert swing_between(target.quat, expected, axis) == pytest.approx(0.0, abs=1e-6)
    described = FAILURE_CLASSES[f"rotation_{axis}"].describe_outcome(np.zeros(3), target.quat, expected)
    assert described["delta_rad"] == pytest.approx(delta, abs=1e-4)


def test_an_euler_difference_would_have_misread_the_pitch_turn() -> None:
    """The case the twist replaces: near pitch 90 the Euler difference of a pure pitch turn is not the turn."""
    expected = euler_to_quat((0.0, math.radians(88.0), 0.0))
    target = rotate_about(expected, "y", math.radians(39.0))
    euler = quat_to_euler(target) - quat_to_euler(expected)
    wrapped = (euler + math.pi) % (2 * math.pi) - math.pi
    assert not np.allclose(np.degrees(wrapped), [0.0, 39.0, 0.0], atol=2.0)
    assert math.degrees(twist_between(target, expected, "y")) == pytest.approx(39.0, abs=1e-6)


def test_the_twist_ignores_the_swing_about_other_axes() -> None:
    expected = euler_to_quat((math.pi, 0.0, 0.4))
    turned = rotate_about(rotate_about(expected, "z", 0.5), "x", 0.3)
    assert twist_between(turned, expected, "z") == pytest.approx(0.5, abs=0.05)
    assert swing_between(turned, expected, "z") == pytest.approx(0.3, abs=0.05)
