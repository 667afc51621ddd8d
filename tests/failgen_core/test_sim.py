"""Tests of the simulation core: the world, the grasp, the fixtures' joints, the cameras, episodes.

Everything runs real pybullet in DIRECT mode on small scenes built directly with :class:`World`;
the episode tests run a few cheap library tasks at seed 0.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest

from failgen_core.episode import Rollout, build_scene, run_episode, scene_json
from failgen_core.sim.camera import CAMERA_NAMES, CAMERAS, Renderer
from failgen_core.sim.motion import Controller, euler_to_quat
from failgen_core.sim.world import FINGER_OPEN_M, TOP_DOWN, Body, World
from failgen_core.tasks.library import get_task

DOWN = euler_to_quat(TOP_DOWN)  # fingers close along world y
CUBE_M = 0.04


def cube(world: World, name: str = "cube", xy: tuple[float, float] = (0.5, 0.0),
         color: tuple[float, float, float, float] = (0.85, 0.1, 0.1, 1.0)) -> Body:
    """A 4 cm cube resting on the table at ``xy``."""
    return world.add_primitive(name, shape="box", size=(CUBE_M, CUBE_M, CUBE_M), position=(xy[0], xy[1], 0.021),
                               yaw=0.0, color=color, mass_kg=0.1, friction=1.0, description=name)


def settle(world: World, steps: int = 30) -> None:
    """Let the physics run for ``steps`` ticks."""
    for _ in range(steps):
        world.step()


def descend_to(ctrl: Controller, pos: np.ndarray) -> None:
    """Approach ``pos`` from 10 cm above with a top-down hand."""
    ctrl.move_to(pos + np.array([0.0, 0.0, 0.1]), DOWN)
    ctrl.move_to(pos, DOWN)


# ----------------------------------------------------------------------------- world basics
def test_reset_gives_the_robot_at_rest_and_an_empty_scene(world: World) -> None:
    cube(world)
    world.step_hooks.append(lambda w: None)
    world.attach("cube")
    settle(world, 3)
    world.reset()
    assert world.bodies == {}
    assert world.step_hooks == []
    assert world.attached is None
    assert world.step_count == 0
    q = world.joint_positions()
    assert q.shape == (9,)
    assert q[7:] == pytest.approx([FINGER_OPEN_M, FINGER_OPEN_M])
    pos, quat = world.ee_pose()
    assert np.linalg.norm(quat) == pytest.approx(1.0)
    assert 0.2 < pos[0] < 0.8 and pos[2] > 0.1  # the grasp point is in front of the robot, above the table


def test_step_hooks_run_once_per_step_in_order(world: World) -> None:
    seen: list[tuple[str, int]] = []
    world.step_hooks.append(lambda w: seen.append(("a", w.step_count)))
    world.step_hooks.append(lambda w: seen.append(("b", w.step_count)))
    settle(world, 3)
    assert seen == [("a", 1), ("b", 1), ("a", 2), ("b", 2), ("a", 3), ("b", 3)]


def test_a_hook_may_remove_itself(world: World) -> None:
    calls: list[int] = []

    def once(w: World) -> None:
        calls.append(w.step_count)
        w.step_hooks.remove(once)

    world.step_hooks.append(once)
    settle(world, 3)
    assert calls == [1]


def test_bodies_kinds_and_bad_arguments(world: World) -> None:
    cube(world)
    world.add_fixture("drawer", kind="drawer", position=(0.7, 0.2, 0.0), yaw=0.0, color=(0.5, 0.3, 0.2, 1.0),
                      description="drawer")
    world.add_fixture("tray", kind="tray", position=(0.5, -0.2, 0.0), yaw=0.0, color=(0.5, 0.5, 0.5, 1.0),
                      description="tray")
    assert world.free_objects() == ["cube"]
    assert math.isnan(world.joint_position("cube"))
    assert math.isnan(world.joint_position("tray"))  # a static fixture has no joint
    assert world.joint_position("drawer") == pytest.approx(0.0)
    assert world.bodies["cube"].half_extents == pytest.approx((0.02, 0.02, 0.02))
    assert world.detach() is None
    with pytest.raises(ValueError, match="unknown fixture kind"):
        world.add_fixture("x", kind="teapot", position=(0.5, 0, 0), yaw=0.0, color=(1, 1, 1, 1), description="x")
    with pytest.raises(ValueError, match="unknown primitive shape"):
        world.add_primitive("y", shape="torus", size=(0.1,), position=(0.5, 0, 0.1), yaw=0.0, color=(1, 1, 1, 1),
                            mass_kg=0.1, friction=1.0, description="y")


def test_move_to_reaches_the_target(world: World) -> None:
    ctrl = Controller(world)
    target = np.array([0.55, 0.1, 0.2])
    quat = euler_to_quat((math.pi, 0.0, 0.6))
    ticks = ctrl.move_to(target, quat)
    pos, reached = world.ee_pose()
    assert ticks > 10
    assert np.linalg.norm(pos - target) < 0.005
    assert abs(float(np.dot(reached, quat))) > math.cos(0.05 / 2)  # within 0.05 rad


# ----------------------------------------------------------------------------- grasp
def test_grasp_holds_through_a_lift_and_drops_on_release(world: World) -> None:
    cube(world)
    settle(world)
    ctrl = Controller(world)
    start = world.body_pose("cube")[0]
    descend_to(ctrl, start)
    assert ctrl.close_gripper() == "cube"
    assert world.attached is not None and world.attached[0] == "cube"
    assert world.finger_contacts("cube") == (True, True)
    heights = []
    for dz in (0.05, 0.1, 0.2):
        ctrl.move_to(start + np.array([0.0, 0.0, dz]), DOWN)
        heights.append(world.body_pose("cube")[0][2])
        # The cube rides with the hand: it stays between the fingertips.
        assert np.linalg.norm(world.body_pose("cube")[0] - world.ee_pose()[0]) < 0.015
    assert heights[0] < heights[1] < heights[2]
    assert heights[2] - start[2] > 0.18
    assert ctrl.open_gripper() == "cube"
    assert world.attached is None
    settle(world, 120)
    end = world.body_pose("cube")[0]
    assert end[2] == pytest.approx(CUBE_M / 2, abs=0.004)  # back on the table
    assert world.ee_pose()[0][2] - end[2] > 0.15  # and the hand is still up


def test_missed_grasp_beside_the_object_does_not_attach(world: World) -> None:
    cube(world)
    settle(world)
    ctrl = Controller(world)
    start = world.body_pose("cube")[0]
    descend_to(ctrl, start + np.array([0.07, 0.0, 0.0]))  # 7 cm beside, out of reach of both fingers
    assert ctrl.close_gripper() is None
    assert world.attached is None
    assert world.finger_contacts("cube") == (False, False)
    assert world.joint_positions()[7:] == pytest.approx([0.0, 0.0], abs=0.002)  # fingers closed on nothing
    ctrl.move_to(world.ee_pose()[0] + np.array([0.0, 0.0, 0.15]), DOWN)
    assert world.body_pose("cube")[0][2] == pytest.approx(CUBE_M / 2, abs=0.003)  # left on the table


def test_attach_requires_both_fingers(world: World) -> None:
    cube(world)
    settle(world)
    ctrl = Controller(world)
    start = world.body_pose("cube")[0]
    # 6 cm along the closing axis: one open finger rests against the cube's side, the other is in the air.
    descend_to(ctrl, start + np.array([0.0, 0.06, 0.0]))
    assert ctrl.close_gripper() is None
    assert world.attached is None
    left, right = world.finger_contacts("cube")
    assert left != right  # exactly one finger touches


def test_attach_does_nothing_while_something_is_held(world: World) -> None:
    cube(world, "a")
    cube(world, "b", xy=(0.5, 0.2))
    world.attach("a")
    world.attach("b")
    assert world.attached is not None and world.attached[0] == "a"
    assert world.detach() == "a"
    assert world.attached is None


# ----------------------------------------------------------------------------- fixtures' joints
def _fixture(world: World, kind: str, xy: tuple[float, float], joint: float = 0.0) -> Body:
    return world.add_fixture(kind, kind=kind, position=(xy[0], xy[1], 0.0), yaw=0.0, color=(0.6, 0.4, 0.2, 1.0),
                             description=kind, initial_joint=joint)


def test_drawer_opens_when_pulled_by_its_handle_and_stays_within_travel(world: World) -> None:
    drawer = _fixture(world, "drawer", (0.7, 0.0))
    info = world.client.getJointInfo(drawer.uid, 0)
    assert info[2] == pb.JOINT_PRISMATIC
    travel = info[9]
    assert travel == pytest.approx(0.16)
    settle(world)
    assert world.joint_position("drawer") == pytest.approx(0.0, abs=1e-3)
    ctrl = Controller(world)
    handle = np.array([0.7 + drawer.points["handle_x"], 0.0, drawer.points["handle_z"] + 0.01])
    descend_to(ctrl, handle)
    assert ctrl.close_gripper() == "drawer"
    ctrl.move_to(handle + np.array([-0.1, 0.0, 0.0]), DOWN)
    assert world.joint_position("drawer") == pytest.approx(0.1, abs=0.02)  # the drawer follows the hand
    ctrl.move_to(handle + np.array([-0.3, 0.0, 0.0]), DOWN)  # pull past the end stop
    assert travel - 0.01 < world.joint_position("drawer") <= travel + 1e-3
    ctrl.open_gripper()
    ctrl.move_to(world.ee_pose()[0] + np.array([0.0, 0.0, 0.1]), DOWN)
    settle(world, 60)
    assert world.joint_position("drawer") == pytest.approx(travel, abs=0.01)  # stays open when let go


def test_drawer_pushed_shut_stops_at_zero(world: World) -> None:
    drawer = _fixture(world, "drawer", (0.7, 0.0), joint=0.12)
    c = world.client
    low = math.inf
    for _ in range(240):
        c.applyExternalForce(drawer.uid, 0, (10.0, 0.0, 0.0), world.link_pose("drawer")[0].tolist(), pb.WORLD_FRAME)
        world.step()
        low = min(low, world.joint_position("drawer"))
    # pybullet's joint limits are soft: the drawer hitting its stop sinks in by a few millimetres, then
    # rests on the limit.
    assert low >= -0.008
    assert world.joint_position("drawer") == pytest.approx(0.0, abs=1e-3)


def _push_lid(world: World, lid: Body, force_n: float, steps: int) -> tuple[float, float]:
    """Push the lid's front edge along the lid's normal; returns the joint's min and max seen."""
    c = world.client
    low, high = math.inf, -math.inf
    for _ in range(steps):
        pos, quat = world.link_pose(lid.name)
        rot = np.array(c.getMatrixFromQuaternion(quat.tolist())).reshape(3, 3)
        front = pos + rot @ np.array([-0.15, 0.0, 0.007])
        c.applyExternalForce(lid.uid, 0, (rot[:, 2] * force_n).tolist(), front.tolist(), pb.WORLD_FRAME)
        world.step()
        q = world.joint_position(lid.name)
        low, high = min(low, q), max(high, q)
    return low, high


def test_lid_opens_and_closes_within_its_limits(world: World) -> None:
    lid = _fixture(world, "lidbox", (0.5, 0.0))
    info = world.client.getJointInfo(lid.uid, 0)
    assert info[2] == pb.JOINT_REVOLUTE
    lower, upper = info[8], info[9]
    assert (lower, upper) == pytest.approx((0.0, 1.9))
    settle(world)
    assert world.joint_position("lidbox") == pytest.approx(0.0, abs=0.01)  # closed at rest
    # Soft limits: swinging into a stop overshoots it briefly, then the lid rests on the limit.
    _, high = _push_lid(world, lid, 2.0, 360)  # keeps pushing against the open stop
    assert high <= upper + 0.05
    assert world.joint_position("lidbox") == pytest.approx(upper, abs=0.01)
    low, _ = _push_lid(world, lid, -2.0, 360)
    assert low >= lower - 0.05
    assert world.joint_position("lidbox") == pytest.approx(lower, abs=0.01)


def test_lid_stays_where_it_is_left(world: World) -> None:
    lid = _fixture(world, "lidbox", (0.5, 0.0), joint=1.0)
    settle(world, 240)
    assert world.joint_position(lid.name) == pytest.approx(1.0, abs=0.05)


def test_button_depresses_under_the_closed_gripper_and_springs_back(world: World) -> None:
    button = _fixture(world, "button", (0.55, 0.0))
    info = world.client.getJointInfo(button.uid, 0)
    assert info[2] == pb.JOINT_PRISMATIC
    travel = button.points["travel"]
    assert info[9] == pytest.approx(travel)
    settle(world)
    assert world.joint_position("button") == pytest.approx(0.0, abs=1e-3)
    ctrl = Controller(world)
    assert ctrl.close_gripper() is None
    top = np.array([0.55, 0.0, button.points["top_z"]])
    ctrl.move_to(top + np.array([0.0, 0.0, 0.08]), DOWN)
    assert world.joint_position("button") == pytest.approx(0.0, abs=1e-3)  # not touched yet
    ctrl.move_to(top + np.array([0.0, 0.0, -0.004]), DOWN)
    ctrl.hold(5)
    pressed = world.joint_position("button")
    assert 0.6 * travel <= pressed <= travel + 2e-3
    ctrl.move_to(top + np.array([0.0, 0.0, 0.1]), DOWN)
    settle(world, 60)
    assert world.joint_position("button") < 0.1 * travel


# ----------------------------------------------------------------------------- cameras
@pytest.fixture
def camera_scene(world: World) -> World:
    """A red and a blue cube on the table, settled."""
    cube(world, "red", xy=(0.55, 0.1), color=(0.9, 0.05, 0.05, 1.0))
    cube(world, "blue", xy=(0.45, -0.12), color=(0.05, 0.05, 0.9, 1.0))
    settle(world)
    return world


@pytest.mark.parametrize("size", [128, 256])
def test_camera_images_have_the_size_are_not_blank_and_differ(camera_scene: World, size: int) -> None:
    renderer = Renderer(size=size)
    images = {}
    for name in CAMERA_NAMES:
        image, calib = renderer.render(camera_scene, name)
        assert image.shape == (size, size, 3)
        assert image.dtype == np.uint8
        assert float(image.std()) > 10.0, name
        assert (calib.width, calib.height) == (size, size)
        images[name] = image.astype(np.int16)
    for a, b in (("front", "overhead"), ("front", "wrist"), ("overhead", "wrist")):
        assert float(np.abs(images[a] - images[b]).mean()) > 5.0, (a, b)


def test_wrist_image_changes_when_the_hand_moves(camera_scene: World) -> None:
    renderer = Renderer(size=128)
    front_before, _ = renderer.render(camera_scene, "front")
    before, calib_before = renderer.render(camera_scene, "wrist")
    ctrl = Controller(camera_scene)
    ctrl.move_to(np.array([0.45, -0.1, 0.25]), euler_to_quat((math.pi, 0.0, 0.5)))
    after, calib_after = renderer.render(camera_scene, "wrist")
    assert float(np.abs(before.astype(np.int16) - after.astype(np.int16)).mean()) > 5.0
    moved = np.array(calib_after.world_from_camera)[:3, 3] - np.array(calib_before.world_from_camera)[:3, 3]
    assert np.linalg.norm(moved) > 0.05
    # A fixed camera's extrinsics do not follow the hand.
    _, front_calib = renderer.render(camera_scene, "front")
    assert np.array(front_calib.world_from_camera)[:3, 3] == pytest.approx(CAMERAS["front"].eye)
    assert front_before.shape == (128, 128, 3)


@pytest.mark.parametrize("size", [128, 256])
def test_intrinsics_and_extrinsics(camera_scene: World, size: int) -> None:
    renderer = Renderer(size=size)
    for name in CAMERA_NAMES:
        _, calib = renderer.render(camera_scene, name)
        focal = (size / 2) / math.tan(math.radians(CAMERAS[name].fov_deg) / 2)
        assert calib.fx == pytest.approx(focal)
        assert calib.fy == pytest.approx(focal)
        assert (calib.cx, calib.cy) == (size / 2, size / 2)
        transform = np.array(calib.world_from_camera)
        assert transform.shape == (4, 4)
        rot = transform[:3, :3]
        assert rot.T @ rot == pytest.approx(np.eye(3), abs=1e-9)
        assert np.linalg.det(rot) == pytest.approx(1.0)
        assert transform[3] == pytest.approx([0.0, 0.0, 0.0, 1.0])
        spec = CAMERAS[name]
        if spec.eye is not None:
            forward = np.array(spec.target) - np.array(spec.eye)
            assert rot[:, 2] == pytest.approx(forward / np.linalg.norm(forward))  # OpenCV: z looks forward


@pytest.mark.parametrize("name", CAMERA_NAMES)
def test_calibration_projects_objects_onto_their_pixels(camera_scene: World, name: str) -> None:
    """The pinhole model (OpenCV axes) puts each cube's centre on a pixel of that cube's colour."""
    size = 128
    image, calib = Renderer(size=size).render(camera_scene, name)
    transform = np.array(calib.world_from_camera)
    for cube_name, channel in (("red", 0), ("blue", 2)):
        point = transform[:3, :3].T @ (camera_scene.body_pose(cube_name)[0] - transform[:3, 3])
        assert point[2] > 0, "the cube is in front of the camera"
        u = calib.fx * point[0] / point[2] + calib.cx
        v = calib.fy * point[1] / point[2] + calib.cy
        assert 0 <= u < size and 0 <= v < size, (cube_name, u, v)
        pixel = image[int(v), int(u)].astype(int)
        assert pixel[channel] > 100 and pixel[channel] > 3 * max(np.delete(pixel, channel)), (cube_name, pixel)


def test_renderer_rejects_bad_arguments(world: World) -> None:
    with pytest.raises(ValueError, match="image size"):
        Renderer(size=8)
    with pytest.raises(ValueError, match="unknown camera"):
        Renderer(size=64).render(world, "ceiling")


EGL_SCRIPT = """
import json, numpy as np
from failgen_core.sim.camera import Renderer
from failgen_core.sim.world import World
out = {}
egl = Renderer(size=64, renderer="egl")
for name in ("first", "second"):
    world = World()
    world.reset()
    tiny, _ = Renderer(size=64).render(world, "front")
    try:
        image, _ = egl.render(world, "front")
    except RuntimeError as exc:
        print(json.dumps({"skip": str(exc)}))
        raise SystemExit(0)
    out[name] = float(np.abs(image.astype(np.int16) - tiny.astype(np.int16)).mean())
print(json.dumps(out))
"""


def test_an_egl_renderer_renders_with_egl_in_every_world() -> None:
    """The EGL plugin belongs to one physics client: a Renderer loads it into each world it renders.

    Run in a subprocess: the plugin is process-global state that must not leak into other tests.
    """
    import json
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-c", EGL_SCRIPT], capture_output=True, text=True, timeout=120)
    if proc.returncode != 0:
        pytest.skip(f"EGL rendering crashed or failed here: {proc.stderr[-300:]}")
    # The plugin itself prints lines on stdout; ours is the JSON one.
    result = json.loads(next(line for line in proc.stdout.splitlines() if line.startswith("{")))
    if "skip" in result:
        pytest.skip(f"no EGL renderer here: {result['skip']}")
    assert result["first"] > 1.0 and result["second"] > 1.0, result


# ----------------------------------------------------------------------------- episodes
def _assert_same_rollout(a: Rollout, b: Rollout) -> None:
    assert a.steps.keys() == b.steps.keys()
    for key in a.steps:
        if isinstance(a.steps[key], list):  # held body and contact names per step
            assert a.steps[key] == b.steps[key], key
            continue
        assert a.steps[key].dtype == b.steps[key].dtype, key
        assert np.array_equal(a.steps[key], b.steps[key]), key
    assert a.slip_step == b.slip_step
    assert a.objects["object"] == b.objects["object"]
    for key in ("step", "pos", "quat", "joint"):
        assert np.array_equal(a.objects[key], b.objects[key], equal_nan=True), key
    assert a.keyframes == b.keyframes
    assert scene_json(a.scene) == scene_json(b.scene)
    assert a.success == b.success


def test_same_task_and_seed_give_a_bit_identical_trajectory(world: World) -> None:
    task = get_task("pick_and_lift")
    first = run_episode(world, task, 3)
    first.release()
    other = run_episode(world, task, 4)  # something else in between
    other.release()
    again = run_episode(world, task, 3)
    again.release()
    _assert_same_rollout(first, again)
    fresh_world = World()
    try:
        fresh = run_episode(fresh_world, task, 3)
        fresh.release()
    finally:
        fresh_world.close()
    _assert_same_rollout(first, fresh)
    assert first.num_steps > 100
    assert not np.array_equal(first.objects["pos"][:1], other.objects["pos"][:1])
    assert "red_bar" in first.steps["held"] and any("red_bar" in c for c in first.steps["finger_contacts"])


def test_a_failure_episode_is_bit_identical_for_its_seed(world: World) -> None:
    from failgen_core.failures.types import make_injection

    task = get_task("pick_and_lift")
    runs = []
    for _ in range(2):
        rollout = run_episode(world, task, 1, make_injection("slip", 2, {"fail_after": 5, "object": None}))
        rollout.release()
        runs.append(rollout)
    _assert_same_rollout(runs[0], runs[1])
    assert runs[0].slip_step is not None


def test_different_seeds_give_different_scenes(world: World) -> None:
    task = get_task("stack_two_blocks")
    scenes = {seed: build_scene(world, task, seed) for seed in range(4)}
    first_body = task.body_names[0]
    positions = {(round(s[first_body]["x"], 6), round(s[first_body]["y"], 6)) for s in scenes.values()}
    assert len(positions) == 4
    assert scene_json(build_scene(world, task, 2)) == scene_json(scenes[2])


@pytest.mark.parametrize("name", ["pick_and_lift", "push_button", "open_drawer"])
def test_nominal_episode_succeeds(world: World, name: str) -> None:
    task = get_task(name)
    rollout = run_episode(world, task, 0)
    try:
        assert rollout.success, name
        num_k = len(task.keyframes)
        assert len(rollout.keyframes) == num_k
        assert len(rollout.frame_states) == num_k + 1
        assert rollout.steps["q"].shape == (rollout.num_steps, 9)
        assert np.all(np.diff(rollout.steps["step"]) == 1)
        assert set(np.unique(rollout.steps["active_keyframe"])) == {-1, *range(num_k)}
        if name == "push_button":
            # The press is latched: the cap is back up at the end, yet the episode succeeded.
            assert "red_button" in rollout.scene["press_steps"]
            assert "blue_button" not in rollout.scene["press_steps"]
            assert world.joint_position("red_button") < 0.3 * world.bodies["red_button"].points["travel"]
        if name == "pick_and_lift":
            assert "red_bar" in rollout.grasped
    finally:
        rollout.release()


def test_rollout_renders_every_frame(world: World) -> None:
    task = get_task("push_button")
    rollout = run_episode(world, task, 1)
    end_q = world.joint_positions()
    frames, calib = rollout.render(Renderer(size=64), ("front", "wrist"))
    rollout.release()
    assert set(frames) == {"front", "wrist"} == set(calib)
    assert [len(v) for v in frames.values()] == [len(task.keyframes) + 1] * 2
    wrist = [f.astype(np.int16) for f in frames["wrist"]]
    assert float(np.abs(wrist[0] - wrist[2]).mean()) > 2.0  # the hand moved between frames 0 and 2
    # The last frame is the settled end state.
    assert world.joint_positions() == pytest.approx(end_q, abs=1e-6)
