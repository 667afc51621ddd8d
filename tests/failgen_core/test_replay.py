"""The pybullet-free replay model: read back a tiny generated dataset and compare with its files."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from failgen_core.dataset.replay import (
    ReplayError,
    divergence_step,
    find_shard,
    read_episode,
)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """open_drawer (a fixture) and pick_and_lift, one seed, a few failure types, 64 px, three cameras."""
    from failgen_core.generation import GenerationOptions, run_generation

    root = tmp_path_factory.mktemp("replay") / "ds"
    run = run_generation(GenerationOptions(
        root=root, tasks=("open_drawer", "pick_and_lift"), seeds=1, types=("translation_x", "grasp", "wrong_sequence"),
        cameras=("front", "overhead", "wrist"), image_size=64))
    assert run.kept >= 4 and run.shards_failed == 0
    return root


def episodes(root: Path) -> list[dict]:
    rows: list[dict] = []
    for shard in sorted((root / "shards").iterdir()):
        rows += pq.read_table(shard / "episodes.parquet").to_pylist()
    return rows


def shard_rows(root: Path, episode_id: str, name: str) -> list[dict]:
    shard = root / "shards" / find_shard(root, episode_id)
    return pq.read_table(shard / name, filters=[("episode_id", "=", episode_id)]).to_pylist()


def test_import_does_not_import_pybullet() -> None:
    code = ("import sys, failgen_core.dataset.replay; "
            "bad = [m for m in ('pybullet', 'pybullet_data', 'failgen_core.sim') if m in sys.modules]; "
            "print(bad); raise SystemExit(1 if bad else 0)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_joint_configs_and_ee_poses_equal_steps_parquet(dataset: Path) -> None:
    for ep in episodes(dataset):
        replay = read_episode(dataset, ep["episode_id"])
        rows = shard_rows(dataset, ep["episode_id"], "steps.parquet")
        rows.sort(key=lambda r: r["step"])
        assert replay.num_steps == len(rows) == ep["num_steps"]
        assert np.array_equal(replay.steps, [r["step"] for r in rows])
        assert np.array_equal(replay.q, np.array([r["q"] for r in rows], dtype=np.float32).astype(float))
        assert np.array_equal(replay.ee_pos, np.array([r["ee_pos"] for r in rows], dtype=np.float32).astype(float))
        assert np.array_equal(replay.active_keyframe, [r["active_keyframe"] for r in rows])


def test_forward_kinematics_reproduces_the_recorded_end_effector(dataset: Path) -> None:
    ep = episodes(dataset)[0]
    replay = read_episode(dataset, ep["episode_id"])
    for i in range(0, replay.num_steps, 37):
        world_from_ee = replay.robot.link_poses(replay.q[i])["panda_grasptarget"]
        assert np.allclose(world_from_ee[:3, 3], replay.ee_pos[i], atol=2e-4)


def test_body_poses_equal_objects_parquet_and_interpolate_between(dataset: Path) -> None:
    for ep in episodes(dataset):
        replay = read_episode(dataset, ep["episode_id"])
        rows = shard_rows(dataset, ep["episode_id"], "objects.parquet")
        scene = json.loads(ep["scene"])
        names = {r["object"] for r in rows}
        assert {b.name for b in replay.bodies} == names == {n for n, v in scene.items() if isinstance(v, dict) and "kind" in v}
        for body in replay.bodies:
            mine = sorted((r for r in rows if r["object"] == body.name), key=lambda r: r["step"])
            for r in mine:
                i = replay.row_of_step(r["step"])
                assert replay.steps[i] == r["step"]
                assert np.array_equal(body.positions[i], np.float32(r["pos"]).astype(float))
                assert np.array_equal(body.quats[i], np.float32(r["quat"]).astype(float))
                if body.is_fixture:
                    assert body.joint[i] == np.float32(r["joint"])
            # Between two samples the pose lies between them (linear position).
            a, b = mine[len(mine) // 2], mine[len(mine) // 2 + 1]
            if b["step"] - a["step"] > 1:
                mid = replay.row_of_step(a["step"] + 1)
                lo, hi = np.minimum(a["pos"], b["pos"]), np.maximum(a["pos"], b["pos"])
                assert np.all(body.positions[mid] >= lo - 1e-7) and np.all(body.positions[mid] <= hi + 1e-7)
            assert np.allclose(np.linalg.norm(body.quats, axis=1), 1.0, atol=1e-5)


def test_geometry_and_colours_come_from_the_scene(dataset: Path) -> None:
    eps = {e["task"]: e for e in episodes(dataset) if e["failure_type"] == "none"}
    drawer_ep = read_episode(dataset, eps["open_drawer"]["episode_id"])
    drawer = drawer_ep.body("drawer")
    assert drawer.is_fixture and [link.name for link in drawer.links] == ["cabinet", "drawer"]
    slide = drawer.links[1].joint
    assert slide is not None and slide.type == "prismatic" and slide.upper == pytest.approx(0.16)
    assert drawer.rgba == tuple(json.loads(eps["open_drawer"]["scene"])["drawer"]["color"])
    assert all(len(link.visuals) >= 5 for link in drawer.links)
    # The drawer was pulled open: its link moved towards the robot relative to the cabinet.
    first, last = drawer.link_poses(0), drawer.link_poses(drawer_ep.num_steps - 1)
    moved = (np.linalg.inv(last["cabinet"]) @ last["drawer"])[:3, 3] - (np.linalg.inv(first["cabinet"]) @ first["drawer"])[:3, 3]
    assert moved[0] < -0.09 and drawer.joint[-1] > 0.09
    pick = read_episode(dataset, eps["pick_and_lift"]["episode_id"])
    scene = json.loads(eps["pick_and_lift"]["scene"])
    for body in pick.bodies:
        visual = body.links[0].visuals[0]
        assert visual.shape == scene[body.name]["kind"]
        assert visual.rgba == tuple(scene[body.name]["color"])
        if visual.shape == "box":
            assert visual.size == tuple(scene[body.name]["size"])
    assert pick.table.links[0].visuals[0].size == pytest.approx((1.1, 1.5, 0.05))


def test_frame_to_step_map_is_consistent(dataset: Path) -> None:
    for ep in episodes(dataset):
        replay = read_episode(dataset, ep["episode_id"])
        kfs = sorted(shard_rows(dataset, ep["episode_id"], "keyframes.parquet"), key=lambda r: r["k"])
        assert replay.num_frames == ep["num_keyframes"] + 1
        assert replay.frame_steps[0] == kfs[0]["step_index"] - 1
        assert list(replay.frame_steps[1:-1]) == [r["end_step"] for r in kfs[:-1]]
        assert replay.frame_steps[-1] == int(replay.steps[-1])
        assert list(replay.frame_steps) == sorted(replay.frame_steps)
        for f, i in enumerate(replay.frame_rows):
            assert replay.steps[i] == replay.frame_steps[f] and replay.frame_of_row(i) == f
        assert set(replay.images) == {(c, f) for c in replay.cameras for f in range(replay.num_frames)}


def test_cameras_round_trip(dataset: Path) -> None:
    ep = episodes(dataset)[0]
    replay = read_episode(dataset, ep["episode_id"])
    assert list(replay.cameras) == ["front", "overhead", "wrist"]
    stored = json.loads((dataset / "images" / ep["task"] / ep["episode_id"] / "cameras.json").read_text())
    for name, cam in replay.cameras.items():
        assert (cam.width, cam.height) == (64, 64)
        assert cam.fx == pytest.approx(stored[name]["fx"]) and cam.cx == pytest.approx(stored[name]["cx"])
        assert cam.world_from_camera.shape == (replay.num_frames, 4, 4)
        assert np.allclose(cam.at_frame(0), np.array(stored[name]["world_from_camera"]))
        assert np.allclose(cam.at_frame(0)[:3, :3].T @ cam.at_frame(0)[:3, :3], np.eye(3), atol=1e-9)
    front = replay.cameras["front"]
    assert all(np.array_equal(front.at_frame(f), front.at_frame(0)) for f in range(replay.num_frames))
    # The front camera looks at (0.5, 0, 0.06): that point projects to the image centre.
    camera_from_world = np.linalg.inv(front.at_frame(0))
    p = camera_from_world @ np.array([0.5, 0.0, 0.06, 1.0])
    u, v, _ = front.intrinsics @ (p[:3] / p[2])
    assert (u, v) == (pytest.approx(32.0, abs=1e-6), pytest.approx(32.0, abs=1e-6))
    # The wrist camera moves with the hand: frames differ.
    wrist = replay.cameras["wrist"]
    assert not np.allclose(wrist.at_frame(0), wrist.at_frame(replay.num_frames - 1))


def test_keyframes_labels_and_divergence(dataset: Path) -> None:
    eps = episodes(dataset)
    translation = next(e for e in eps if e["failure_type"] == "translation_x")
    replay = read_episode(dataset, translation["episode_id"])
    assert replay.source_episode_id is not None
    nominal = read_episode(dataset, replay.source_episode_id)
    assert nominal.failure_type == "none" and not any(k.perturbed for k in nominal.keyframes)
    (kf,) = [k for k in replay.keyframes if k.perturbed]
    delta_cm = json.loads(translation["params"])["delta_m"] * 100
    assert kf.k == translation["failure_keyframe"] and kf.failure_type == "translation_x"
    assert re.fullmatch(rf"k{kf.k} translation_x [+-]\d+\.\d cm", kf.label)
    assert kf.label.endswith(f"{delta_cm:+.1f} cm")
    assert kf.target_pos[0] - kf.nominal_pos[0] == pytest.approx(delta_cm / 100, abs=1e-5)
    step = divergence_step(replay, nominal)
    assert step is not None and kf.step_index <= step <= kf.end_step
    assert divergence_step(nominal, nominal) is None


def test_urdf_paths_and_joint_names_for_the_ui(dataset: Path) -> None:
    replay = read_episode(dataset, episodes(dataset)[0]["episode_id"])
    robot = replay.robot
    assert robot.urdf_path.name == "panda.urdf" and robot.urdf_path.exists()
    text = robot.urdf_path.read_text()
    meshes = re.findall(r'filename="([^"]+)"', text)
    assert len(meshes) >= 20 and all(Path(robot.mesh_path(m)).exists() for m in meshes)
    import xml.etree.ElementTree as ET

    joints = ET.parse(robot.urdf_path).getroot().findall("joint")
    movable = [j.get("name") for j in joints if j.get("type") != "fixed"]
    assert tuple(movable) == robot.joint_names
    visual = robot.mesh_files(kind="visual")
    assert {"panda_link1", "panda_hand", "panda_leftfinger"} <= set(visual)


def test_missing_or_corrupt_files_name_the_file(dataset: Path, tmp_path: Path) -> None:
    copy = tmp_path / "ds"
    shutil.copytree(dataset, copy)
    ep = episodes(copy)[0]
    eid = ep["episode_id"]
    shard = copy / "shards" / find_shard(copy, eid)
    with pytest.raises(ReplayError, match="is in none of the"):
        read_episode(copy, "0000000000000000")
    scene = copy / "images" / ep["task"] / eid / "scene.json"
    scene.write_text("{not json")
    with pytest.raises(ReplayError, match=re.escape(str(scene))):
        read_episode(copy, eid)
    scene.unlink()
    with pytest.raises(ReplayError, match=re.escape(str(scene)) + ".*missing"):
        read_episode(copy, eid)
    (shard / "steps.parquet").write_bytes(b"PAR1 garbage")
    with pytest.raises(ReplayError, match=re.escape(str(shard / "steps.parquet"))):
        read_episode(copy, eid)
    (shard / "objects.parquet").unlink()
    with pytest.raises(ReplayError, match=re.escape(str(shard / "steps.parquet"))):
        read_episode(copy, eid)  # the first problem found is reported
    other = next(e for e in episodes(copy) if e["episode_id"] != eid and find_shard(copy, e["episode_id"]) != shard.name)
    assert read_episode(copy, other["episode_id"]).num_steps > 0  # the rest still reads


@pytest.mark.parametrize("task_name", ["open_lid", "push_button"])
def test_fixture_link_poses_match_pybullet(world, task_name: str) -> None:  # noqa: ANN001 - the conftest World
    from failgen_core.dataset.replay import body_tracks
    from failgen_core.episode import run_episode
    from failgen_core.generation.keep import _objects_table
    from failgen_core.generation.scene_record import build_scene_record
    from failgen_core.tasks.library import get_task

    rollout = run_episode(world, get_task(task_name), 0)
    try:
        last = int(rollout.steps["step"][-1])
        record = json.loads(json.dumps(build_scene_record(world, rollout.scene, rollout.keyframes, last, {})))
        bodies, _ = body_tracks(record, _objects_table("e", rollout.objects), rollout.steps["step"])
        for body in bodies:
            if not body.is_fixture or len(body.links) < 2:
                continue
            mine = body.link_poses(len(rollout.steps["step"]) - 1)[body.links[1].name]
            pos, quat = world.link_pose(body.name)
            assert np.allclose(mine[:3, 3], pos, atol=1e-5), body.name
            from failgen_core.dataset.replay import quat_to_matrix

            assert np.allclose(mine[:3, :3], quat_to_matrix(quat), atol=1e-5), body.name
            assert abs(body.joint[-1] - world.joint_position(body.name)) < 1e-5
    finally:
        rollout.release()


def test_vectorised_poses_equal_per_step_poses(dataset: Path) -> None:
    ep = next(e for e in episodes(dataset) if e["task"] == "open_drawer")
    replay = read_episode(dataset, ep["episode_id"])
    batch = replay.robot.link_poses_batch(replay.q)
    bodies = {b.name: b.link_poses_all() for b in replay.bodies}
    for i in (0, replay.num_steps // 2, replay.num_steps - 1):
        single = replay.robot.link_poses(replay.q[i])
        assert all(np.allclose(batch[name][i], single[name], atol=1e-9) for name in single)
        for body in replay.bodies:
            one = body.link_poses(i)
            assert all(np.allclose(bodies[body.name][name][i], one[name], atol=1e-9) for name in one)
