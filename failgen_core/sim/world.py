"""The pybullet world: table, Franka Panda, objects and fixtures, stepping and recording.

One :class:`World` owns one pybullet DIRECT client. Every episode starts from
``resetSimulation`` and rebuilds the scene, so an episode is a pure function of its inputs.
The world frame has the robot base at the origin, facing +x; the table top is at z = 0.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as pb
import pybullet_data
from pybullet_utils import bullet_client

from failgen_core.sim import assets, shapes

TIME_STEP_S = 1.0 / 240.0
ARM_JOINTS = (0, 1, 2, 3, 4, 5, 6)
FINGER_JOINTS = (9, 10)
EE_LINK = 11  # panda_grasptarget: the point between the fingertips
HAND_LINK = 8
ARM_REST = (0.0, -0.55, 0.0, -2.35, 0.0, 1.85, 0.785)
FINGER_OPEN_M = 0.04
FINGER_FORCE_N = 40.0
ARM_FORCE_NM = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
TOP_DOWN = (math.pi, 0.0, 0.0)  # roll, pitch, yaw of a top-down hand with yaw 0
PINCH_COS = 0.7  # a pinch contact's normal is within ~45 degrees of the fingers' closing axis


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Silence the C-level stdout (file descriptor 1) for the duration of the block."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


@dataclass
class Body:
    """A body in the scene, free object or fixture."""

    name: str
    uid: int
    kind: str  # box, cylinder, sphere, drawer, lidbox, button, tray, plate, marker, shelf, socket
    description: str  # words for questions and answers, e.g. "red block"
    half_extents: tuple[float, float, float]  # axis-aligned half size of a free object (m)
    yaw_symmetry_rad: float  # rotational symmetry about z used for the hand's yaw over it (0 = none known)
    points: dict[str, float] = field(default_factory=dict)  # named local points of fixtures
    joint: int | None = None  # the articulated joint of a fixture
    joint_link: int | None = None  # the child link of that joint
    is_fixture: bool = False


def panda_urdf(robot_visual: str = "light") -> str:
    """Path of the Panda URDF to load.

    Args:
        robot_visual: "detailed" is pybullet_data's file as is; "light" draws the seven arm links with
            their collision meshes (20x fewer triangles, about 2x faster TinyRenderer images) and keeps
            the detailed hand and fingers, which the wrist camera sees. Physics is the same in both.
    """
    source = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
    if robot_visual == "detailed":
        return "franka_panda/panda.urdf"
    if robot_visual != "light":
        raise ValueError(f"robot_visual must be 'light' or 'detailed', got {robot_visual!r}")
    text = re.sub(r"package://meshes/visual/(link\d)\.obj", r"package://meshes/collision/\1.obj", source.read_text())
    text = text.replace("package://", f"{source.parent}/")
    return str(assets.write_urdf(text, "panda_light"))


class World:
    """A pybullet DIRECT simulation with the Panda on a table.

    Args:
        gui: connect with a GUI instead of DIRECT (debugging only).
        robot_visual: "light" (default) or "detailed" Panda meshes for rendering; see :func:`panda_urdf`.
    """

    def __init__(self, *, gui: bool = False, robot_visual: str = "light") -> None:
        self.robot_urdf = panda_urdf(robot_visual)
        with quiet_stdout():  # pybullet prints "argv[0]=" on stdout, which would corrupt JSON output
            self.client = bullet_client.BulletClient(connection_mode=pb.GUI if gui else pb.DIRECT)
        self.client.setAdditionalSearchPath(pybullet_data.getDataPath())
        self.bodies: dict[str, Body] = {}
        self.robot = -1
        self.table = -1
        self.step_count = 0
        self.step_hooks: list[Callable[[World], None]] = []
        self.attached: tuple[str, int] | None = None  # (object name, constraint id)
        self.finger_target_m = FINGER_OPEN_M
        self.arm_target = np.array(ARM_REST)
        self.egl_plugin: int | None = None  # set by a Renderer that loads the EGL plugin into this client

    # ----------------------------------------------------------------- scene building
    def reset(self) -> None:
        """Empty the world and rebuild table and robot in their rest state."""
        c = self.client
        c.resetSimulation()
        c.setPhysicsEngineParameter(fixedTimeStep=TIME_STEP_S, numSolverIterations=80, deterministicOverlappingPairs=1)
        c.setGravity(0, 0, -9.81)
        self.bodies = {}
        self.step_count = 0
        self.step_hooks = []
        self.attached = None
        half = (0.55, 0.75, 0.025)
        self.table = c.createMultiBody(
            0,
            c.createCollisionShape(pb.GEOM_BOX, halfExtents=half),
            c.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=(0.82, 0.78, 0.7, 1)),
            basePosition=(0.45, 0, -0.025),
        )
        c.changeDynamics(self.table, -1, lateralFriction=0.8)
        self.robot = c.loadURDF(
            self.robot_urdf, (0, 0, 0), useFixedBase=True, flags=pb.URDF_ENABLE_CACHED_GRAPHICS_SHAPES
        )
        for j, q in zip(ARM_JOINTS, ARM_REST, strict=True):
            c.resetJointState(self.robot, j, q)
        for j in FINGER_JOINTS:
            c.resetJointState(self.robot, j, FINGER_OPEN_M)
            c.changeDynamics(self.robot, j, lateralFriction=1.5, spinningFriction=0.003)
        # Couple the fingers (as the real Panda's rack does) so that the hand closes symmetrically.
        gear = c.createConstraint(self.robot, FINGER_JOINTS[0], self.robot, FINGER_JOINTS[1], pb.JOINT_GEAR,
                                  (1, 0, 0), (0, 0, 0), (0, 0, 0))
        c.changeConstraint(gear, gearRatio=-1, erp=0.1, maxForce=50)
        self.arm_target = np.array(ARM_REST)
        self.finger_target_m = FINGER_OPEN_M
        self._apply_motors()

    def add_primitive(
        self,
        name: str,
        *,
        shape: str,
        size: tuple[float, ...],
        position: tuple[float, float, float],
        yaw: float,
        color: tuple[float, float, float, float],
        mass_kg: float,
        friction: float,
        description: str,
    ) -> Body:
        """Add a free box / cylinder / sphere or generated mesh shape resting at ``position`` (its centre)."""
        c = self.client
        if shape == "box":
            half = (size[0] / 2, size[1] / 2, size[2] / 2)
            col = c.createCollisionShape(pb.GEOM_BOX, halfExtents=half)
            vis = c.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=color)
            symmetry = math.pi / 2 if abs(size[0] - size[1]) < 1e-6 else math.pi
        elif shape == "cylinder":
            radius, height = size[0], size[1]
            half = (radius, radius, height / 2)
            col = c.createCollisionShape(pb.GEOM_CYLINDER, radius=radius, height=height)
            vis = c.createVisualShape(pb.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=color)
            symmetry = 2 * math.pi
        elif shape == "sphere":
            radius = size[0]
            half = (radius, radius, radius)
            col = c.createCollisionShape(pb.GEOM_SPHERE, radius=radius)
            vis = c.createVisualShape(pb.GEOM_SPHERE, radius=radius, rgbaColor=color)
            symmetry = 2 * math.pi
        elif shape in shapes.MESH_SHAPES:
            col, vis, half, symmetry = self._mesh_shape(shape, size, color)
        else:
            raise ValueError(f"unknown primitive shape {shape!r}")
        uid = c.createMultiBody(
            mass_kg, col, vis, basePosition=position, baseOrientation=c.getQuaternionFromEuler((0, 0, yaw))
        )
        c.changeDynamics(uid, -1, lateralFriction=friction, spinningFriction=0.002, rollingFriction=0.0005)
        body = Body(name, uid, shape, description, half, symmetry)
        self.bodies[name] = body
        return body

    def add_fixture(
        self,
        name: str,
        *,
        kind: str,
        position: tuple[float, float, float],
        yaw: float,
        color: tuple[float, float, float, float],
        description: str,
        initial_joint: float = 0.0,
    ) -> Body:
        """Add an articulated or static fixture generated as URDF (fixed base)."""
        builders = assets.FIXTURE_BUILDERS
        if kind not in builders:
            raise ValueError(f"unknown fixture kind {kind!r}; known: {', '.join(sorted(builders))}")
        text, points = builders[kind](color)
        path = assets.write_urdf(text, kind)
        c = self.client
        uid = c.loadURDF(
            str(path), position, c.getQuaternionFromEuler((0, 0, yaw)), useFixedBase=True,
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
        )
        body = Body(name, uid, kind, description, (0.0, 0.0, 0.0), 0.0, points=points, is_fixture=True)
        if c.getNumJoints(uid) > 0:
            body.joint = 0
            body.joint_link = 0
            c.resetJointState(uid, 0, initial_joint)
            # Joint friction / spring: a weak position motor for the button, friction otherwise.
            if kind == "button":
                c.setJointMotorControl2(uid, 0, pb.POSITION_CONTROL, targetPosition=0.0, force=6.0, positionGain=0.2)
            else:
                hold = {"lidbox": 0.1, "door": 0.15, "knob": 0.03}.get(kind, 1.0)
                c.setJointMotorControl2(uid, 0, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=hold)
            # A low-friction lid lets the knob turn between the fingers while the hand pulls it.
            c.changeDynamics(uid, 0, lateralFriction=0.05 if kind == "lidbox" else 1.0)
        c.changeDynamics(uid, -1, lateralFriction=0.8)
        self.bodies[name] = body
        return body

    def _mesh_shape(self, shape: str, size: tuple[float, ...], color: tuple[float, float, float, float]
                    ) -> tuple[int, int, tuple[float, float, float], float]:
        """Collision compound and visual mesh of a generated shape (see :mod:`failgen_core.sim.shapes`)."""
        c = self.client
        mesh = shapes.mesh_shape(shape, tuple(size))
        types, halves, radii, lengths, frames, turns = [], [], [], [], [], []
        for part in mesh.parts:
            if isinstance(part, shapes.CollisionBox):
                types.append(pb.GEOM_BOX)
                halves.append(part.half)
                radii.append(0.0)
                lengths.append(0.0)
                turns.append(c.getQuaternionFromEuler((0, 0, part.yaw)))
            else:
                types.append(pb.GEOM_CYLINDER)
                halves.append((0.0, 0.0, 0.0))
                radii.append(part.radius)
                lengths.append(part.length)
                turns.append((0.0, 0.0, 0.0, 1.0))
            frames.append(part.pos)
        col = c.createCollisionShapeArray(types, radii=radii, halfExtents=halves, lengths=lengths,
                                          collisionFramePositions=frames, collisionFrameOrientations=turns)
        vis = c.createVisualShape(pb.GEOM_MESH, rgbaColor=color, vertices=mesh.vertices.tolist(),
                                  indices=mesh.faces.reshape(-1).tolist(), normals=mesh.normals.tolist())
        return col, vis, mesh.half_extents, mesh.yaw_symmetry_rad

    # ----------------------------------------------------------------- state access
    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion (x, y, z, w) of a body's base."""
        pos, quat = self.client.getBasePositionAndOrientation(self.bodies[name].uid)
        return np.array(pos), np.array(quat)

    def link_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World pose of a fixture's moving link (the base for single-link bodies)."""
        body = self.bodies[name]
        if body.joint_link is None:
            return self.body_pose(name)
        state = self.client.getLinkState(body.uid, body.joint_link, computeForwardKinematics=True)
        return np.array(state[4]), np.array(state[5])

    def joint_position(self, name: str) -> float:
        """Position of a fixture's joint (m or rad); NaN for a free object."""
        body = self.bodies[name]
        if body.joint is None:
            return float("nan")
        return float(self.client.getJointState(body.uid, body.joint)[0])

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World pose of the grasp point between the fingertips."""
        state = self.client.getLinkState(self.robot, EE_LINK, computeForwardKinematics=True)
        return np.array(state[4]), np.array(state[5])

    def joint_positions(self) -> np.ndarray:
        """The 9 joint positions: 7 arm joints and 2 fingers."""
        states = self.client.getJointStates(self.robot, (*ARM_JOINTS, *FINGER_JOINTS))
        return np.array([s[0] for s in states])

    def finger_contacts(self, name: str, *, pinch_only: bool = False) -> tuple[bool, bool]:
        """Whether the left and right finger touch the named body.

        Args:
            name: the body.
            pinch_only: count only contacts whose normal lies along the fingers' closing axis, i.e.
                the body is squeezed between the finger pads (a finger resting on top does not count).
        """
        uid = self.bodies[name].uid
        c = self.client
        axis = None
        if pinch_only:
            _, quat = self.ee_pose()
            axis = np.array(c.getMatrixFromQuaternion(quat.tolist())).reshape(3, 3)[:, 1]

        def touching(link: int) -> bool:
            points = c.getContactPoints(self.robot, uid, link)
            if axis is None:
                return len(points) > 0
            return any(abs(float(np.dot(p[7], axis))) >= PINCH_COS for p in points)

        return touching(FINGER_JOINTS[0]), touching(FINGER_JOINTS[1])

    # ----------------------------------------------------------------- control
    def _apply_motors(self) -> None:
        c = self.client
        c.setJointMotorControlArray(
            self.robot, ARM_JOINTS, pb.POSITION_CONTROL, targetPositions=self.arm_target.tolist(),
            forces=ARM_FORCE_NM, positionGains=[0.3] * 7,
        )
        c.setJointMotorControlArray(
            self.robot, FINGER_JOINTS, pb.POSITION_CONTROL, targetPositions=[self.finger_target_m] * 2,
            forces=[FINGER_FORCE_N] * 2, positionGains=[0.2] * 2,
        )

    def command(self, arm_target: np.ndarray | None = None, finger_target_m: float | None = None) -> None:
        """Set motor targets; they take effect from the next step."""
        if arm_target is not None:
            self.arm_target = np.asarray(arm_target, dtype=float)
        if finger_target_m is not None:
            self.finger_target_m = float(finger_target_m)
        self._apply_motors()

    def step(self) -> None:
        """Advance one fixed time step and run the step hooks (recording, failure triggers)."""
        self.client.stepSimulation()
        self.step_count += 1
        for hook in list(self.step_hooks):
            hook(self)

    def attach(self, name: str) -> None:
        """Hold ``name`` rigidly in the hand (fixtures get a point-to-point joint so they can turn)."""
        if self.attached is not None:
            return
        c = self.client
        body = self.bodies[name]
        hand_pos, hand_quat = self.ee_pose()
        if body.is_fixture and body.joint_link is not None:
            link = body.joint_link
            # Constraint frames are relative to the link's centre of mass, not its URDF frame.
            com = c.getLinkState(body.uid, link, computeForwardKinematics=True)
            obj_pos, obj_quat = np.array(com[0]), np.array(com[1])
        else:
            link = -1
            obj_pos, obj_quat = self.body_pose(name)
        inv_pos, inv_quat = c.invertTransform(hand_pos.tolist(), hand_quat.tolist())
        rel_pos, rel_quat = c.multiplyTransforms(inv_pos, inv_quat, obj_pos.tolist(), obj_quat.tolist())
        if body.is_fixture:
            inv_obj_pos, inv_obj_quat = c.invertTransform(obj_pos.tolist(), obj_quat.tolist())
            child_pos, _ = c.multiplyTransforms(inv_obj_pos, inv_obj_quat, hand_pos.tolist(), hand_quat.tolist())
            cid = c.createConstraint(
                self.robot, EE_LINK, body.uid, link, pb.JOINT_POINT2POINT, (0, 0, 0), (0, 0, 0), child_pos
            )
            c.changeConstraint(cid, maxForce=300)
        else:
            cid = c.createConstraint(
                self.robot, EE_LINK, body.uid, link, pb.JOINT_FIXED, (0, 0, 0), rel_pos, (0, 0, 0),
                parentFrameOrientation=rel_quat,
            )
            c.changeConstraint(cid, maxForce=200)
        self.attached = (name, cid)

    def detach(self) -> str | None:
        """Release whatever the hand holds; returns its name."""
        if self.attached is None:
            return None
        name, cid = self.attached
        self.client.removeConstraint(cid)
        self.attached = None
        return name

    def free_objects(self) -> list[str]:
        """Names of the bodies that can be grasped and carried."""
        return [n for n, b in self.bodies.items() if not b.is_fixture]

    def close(self) -> None:
        """Disconnect the pybullet client."""
        try:
            with quiet_stdout():  # a loaded EGL plugin says goodbye on stdout
                self.client.disconnect()
        except pb.error:
            pass


def yaw_of(quat: np.ndarray | tuple[float, ...]) -> float:
    """Yaw (rotation about world z) of a quaternion (x, y, z, w)."""
    x, y, z, w = quat
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
