"""Motion of the Panda: Cartesian interpolation with IK, and the gripper with a contact grasp.

A move interpolates the end-effector pose in a straight line (slerp for orientation) with a
bounded step per tick, solves IK for each waypoint (joint limits respected, joint change per
tick bounded) and drives the arm motors; the physics decides where the arm really ends up.
A close drives the fingers with a limited force, then attaches the object only if both fingers
touch it (as RLBench's grasp does); an open detaches first. Objects can therefore be lost:
released, missed or never between the fingers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from failgen_core.sim.world import ARM_JOINTS, ARM_REST, EE_LINK, FINGER_OPEN_M, TIME_STEP_S, World

LOWER = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
UPPER = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
MAX_JOINT_STEP_RAD = 0.03  # per tick, i.e. 7.2 rad/s at 240 Hz: a safety bound, rarely active


@dataclass(frozen=True)
class MotionLimits:
    """Speed limits of a Cartesian move."""

    linear_speed_mps: float = 0.6  # end-effector speed along the straight line
    angular_speed_radps: float = 2.5
    settle_steps_max: int = 60  # extra ticks allowed to converge at the end of a move
    tolerance_m: float = 0.002
    tolerance_rad: float = 0.03


def quat_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) between two unit quaternions."""
    dot = abs(float(np.dot(a, b)))
    return 2.0 * math.acos(min(1.0, dot))


def slerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """Spherical interpolation between unit quaternions a and b."""
    dot = float(np.dot(a, b))
    if dot < 0.0:
        b = -b
        dot = -dot
    if dot > 0.9995:
        q = a + t * (b - a)
        return q / np.linalg.norm(q)
    theta = math.acos(dot)
    return (math.sin((1 - t) * theta) * a + math.sin(t * theta) * b) / math.sin(theta)


class Controller:
    """Drives the Panda of a :class:`World` through Cartesian moves and gripper actions."""

    def __init__(self, world: World, limits: MotionLimits = MotionLimits()) -> None:
        self.world = world
        self.limits = limits
        self._ranges = [u - lo for lo, u in zip(LOWER, UPPER, strict=True)]

    def ik(self, pos: np.ndarray, quat: np.ndarray) -> np.ndarray:
        """Joint targets (7) reaching ``pos``/``quat``, seeded by the current joints, within limits."""
        c = self.world.client
        current = self.world.joint_positions()
        sol = c.calculateInverseKinematics(
            self.world.robot, EE_LINK, pos.tolist(), quat.tolist(),
            lowerLimits=[*LOWER, 0.0, 0.0], upperLimits=[*UPPER, 0.04, 0.04],
            jointRanges=[*self._ranges, 0.04, 0.04], restPoses=[*ARM_REST, *current[7:]],
            maxNumIterations=20, residualThreshold=1e-4,
        )
        return np.clip(np.array(sol[:7]), LOWER, UPPER)

    def move_to(
        self, pos: np.ndarray, quat: np.ndarray, *, speed_mps: float | None = None,
        stop: Callable[[], bool] | None = None,
    ) -> int:
        """Move the grasp point to ``pos``/``quat`` (world); returns the number of ticks used.

        Args:
            pos: target position (m, world frame).
            quat: target orientation (x, y, z, w).
            speed_mps: linear speed of this move (default: the limits' speed).
            stop: optional predicate checked every tick; the move ends early when it is true.
        """
        world = self.world
        start_pos, start_quat = world.ee_pose()
        dist = float(np.linalg.norm(pos - start_pos))
        ang = quat_angle(start_quat, quat)
        lim = self.limits
        n = max(
            1,
            math.ceil(dist / ((speed_mps or lim.linear_speed_mps) * TIME_STEP_S)),
            math.ceil(ang / (lim.angular_speed_radps * TIME_STEP_S)),
        )
        ticks = 0
        for i in range(1, n + 1):
            t = i / n
            self._tick(start_pos + t * (pos - start_pos), slerp(start_quat, quat, t))
            ticks += 1
            if stop is not None and stop():
                return ticks
        for _ in range(lim.settle_steps_max):
            ee_pos, ee_quat = world.ee_pose()
            if np.linalg.norm(ee_pos - pos) < lim.tolerance_m and quat_angle(ee_quat, quat) < lim.tolerance_rad:
                break
            self._tick(pos, quat)
            ticks += 1
            if stop is not None and stop():
                break
        return ticks

    def _tick(self, pos: np.ndarray, quat: np.ndarray) -> None:
        """One control tick towards a waypoint: IK, a bounded joint step, one physics step."""
        world = self.world
        q = self.ik(pos, quat)
        target = world.arm_target + np.clip(q - world.arm_target, -MAX_JOINT_STEP_RAD, MAX_JOINT_STEP_RAD)
        world.command(arm_target=target)
        world.step()

    def hold(self, ticks: int) -> None:
        """Keep the current targets for ``ticks`` steps."""
        for _ in range(ticks):
            self.world.step()

    def close_gripper(self, *, max_ticks: int = 70) -> str | None:
        """Close the fingers; attach the body pinched between both finger pads, if any. Returns its name."""
        world = self.world
        world.command(finger_target_m=0.0)
        previous = None
        for i in range(max_ticks):
            world.step()
            fingers = world.joint_positions()[7:]
            if previous is not None and i > 10 and np.max(np.abs(fingers - previous)) < 2e-5:
                break
            previous = fingers
        for name in world.bodies:
            left, right = world.finger_contacts(name, pinch_only=True)
            if left and right:
                world.attach(name)
                return name
        return None

    def open_gripper(self, *, ticks: int = 40) -> str | None:
        """Detach whatever is held and open the fingers. Returns the released body's name."""
        released = self.world.detach()
        self.world.command(finger_target_m=FINGER_OPEN_M)
        self.hold(ticks)
        return released


def euler_to_quat(rpy: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) of roll/pitch/yaw (rad), pybullet's convention."""
    return np.array(pb.getQuaternionFromEuler(list(rpy)))


def quat_to_euler(quat: np.ndarray) -> np.ndarray:
    """Roll/pitch/yaw (rad) of a quaternion (x, y, z, w)."""
    return np.array(pb.getEulerFromQuaternion(list(quat)))


ARM_JOINT_COUNT = len(ARM_JOINTS)
