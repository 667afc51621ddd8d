"""Tests of the generated mesh shapes (mug, ring, L) and the revolute fixtures (door, knob): a golden
composed task using both runs nominally with no measured failure, the scene record and the replay
model carry the meshes, and broken specs name their file and key."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from failgen_core.episode import build_scene, run_episode
from failgen_core.outcomes import measure, recording_from_rollout
from failgen_core.sim import assets, shapes
from failgen_core.sim.world import World
from failgen_core.tasks.compose import dump_failures, dump_task, load_spec, write_tasks
from failgen_core.tasks.library import get_task
from failgen_core.tasks.schema import TaskFileError, load_task
from tests.failgen_core.test_compose import broken_spec_message

DATA = Path(__file__).with_name("data") / "compose"
SPEC = DATA / "spec_new_kinds.yaml"


def test_composed_mesh_and_knob_task_matches_its_golden_files() -> None:
    (task,) = load_spec(SPEC)
    assert dump_task(task) == (DATA / "golden_dial_and_mug.yaml").read_text()
    assert dump_failures(task) == (DATA / "golden_dial_and_mug.failures.yaml").read_text()


def test_composed_mesh_and_knob_task_runs_nominally(tmp_path: Path, world: World) -> None:
    (path,) = write_tasks(load_spec(SPEC), tmp_path)
    task = get_task(str(path))
    rollout = run_episode(world, task, 0)
    try:
        assert rollout.success
        assert world.joint_position("dial") > 0.7  # turned by the gripper, not set
        assert rollout.grasped[1] == "dial" and "green_mug" in rollout.grasped
        outcome = measure(recording_from_rollout(rollout))
        assert outcome.failed_subtask is None, outcome.failure_message
    finally:
        rollout.release()


@pytest.mark.parametrize("name", ["open_crate_door", "close_crate_door"])
def test_door_tasks_run_nominally(world: World, name: str) -> None:
    task = get_task(name)
    rollout = run_episode(world, task, 0)
    try:
        assert rollout.success
        q = world.joint_position("crate")
        assert (q > 0.75) if name.startswith("open") else (q < 0.15)
    finally:
        rollout.release()


def test_a_wrong_object_swap_onto_the_look_alike_mug_breaks_the_task(world: World) -> None:
    """The look-alike is graspable: the swapped demonstration lifts the blue mug instead."""
    from failgen_core.failures.config import default_config, enumerate_variants, sample_params
    from failgen_core.failures.types import make_injection

    task = get_task("lift_red_mug")
    (variant,) = [v for v in enumerate_variants(default_config(task), task, {"wrong_object"})
                  if v.entry.original == "red_mug" and v.alternative == "blue_mug"]
    injection = make_injection(variant.failure_type, variant.keyframe, sample_params(variant, task, 0))
    rollout = run_episode(world, task, 0, injection)
    try:
        assert not rollout.success
        assert "blue_mug" in rollout.grasped
    finally:
        rollout.release()


@pytest.mark.parametrize(("kind", "size"), [("mug", (0.03, 0.08)), ("ring", (0.04, 0.012)),
                                            ("lshape", (0.12, 0.07, 0.03, 0.03))])
def test_mesh_shapes_are_closed_meshes_with_collision_parts(kind: str, size: tuple[float, ...]) -> None:
    mesh = shapes.mesh_shape(kind, size)
    assert mesh.faces.max() < len(mesh.vertices) and len(mesh.parts) >= 2
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    assert np.allclose(hi[2], -lo[2]) and hi[2] == pytest.approx(mesh.half_extents[2], abs=5e-4)
    vertices, faces = shapes.record_mesh(kind, size)
    assert len(vertices) <= len(mesh.vertices) and max(max(f) for f in faces) < len(vertices)


def test_scene_record_and_replay_carry_meshes_and_revolute_fixtures(world: World) -> None:
    from failgen_core.dataset.replay import _links
    from failgen_core.generation.scene_record import _fixture_links, build_scene_record

    task = load_task(DATA / "golden_dial_and_mug.yaml")
    scene = build_scene(world, task, 0)
    record = build_scene_record(world, scene, [], 0, {})
    bodies = {b["name"]: b for b in record["bodies"]}
    (visual,) = bodies["green_mug"]["links"][0]["visuals"]
    assert visual["shape"] == "mesh" and len(visual["faces"]) > 100
    (link,) = _links(bodies["green_ring"]["links"])
    assert link.visuals[0].shape == "mesh" and link.visuals[0].vertices.shape[1] == 3
    for kind in ("door", "knob"):
        links = _fixture_links(kind, assets.rgba("red"))
        assert links[1]["joint"]["type"] == "revolute"


def test_mesh_sizes_and_new_recipes_are_checked(tmp_path: Path) -> None:
    bad = tmp_path / "bad_task.yaml"
    data = yaml.safe_load((DATA / "golden_dial_and_mug.yaml").read_text())
    data["name"] = "bad_task"
    data["objects"][0]["size"] = [0.03]
    bad.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(TaskFileError, match=r"bad_task.yaml: objects\[0\]: .*a mug needs 2 size values"):
        load_task(bad)


@pytest.mark.parametrize(("change", "expected"), [
    (lambda d: d["tasks"][0]["steps"][0]["turn_knob"].update(turn_rad=0.1),
     "tasks[0].steps[0].turn_knob.turn_rad: expected a turn of at least 0.5 rad"),
    (lambda d: d["tasks"][0]["steps"][0].__setitem__("turn_knob", {"fixture": "plate"}),
     "tasks[0].steps[0].turn_knob.fixture: 'plate' is a plate; expected one of knob"),
    (lambda d: d["tasks"][0]["steps"].append({"open_door": {"fixture": "dial"}}),
     "tasks[0].steps[2].open_door.fixture: 'dial' is a knob; expected one of door"),
    (lambda d: d["tasks"][0]["objects"][0].update(shape="teapot"),
     "tasks[0].steps[1].pick_place_on.object: 'green_mug' is a teapot; expected one of box, cylinder, sphere, mug"),
])
def test_a_broken_spec_with_new_kinds_names_its_file_and_key(tmp_path: Path, change: Any, expected: str) -> None:
    assert expected in broken_spec_message(tmp_path, change, yaml.safe_load(SPEC.read_text()))


def test_the_library_uses_the_new_shapes_and_fixtures() -> None:
    from failgen_core.tasks.library import all_tasks

    tasks = all_tasks()
    with_shape = {s: [t.name for t in tasks if any(o.shape == s and not o.distractor for o in t.objects)]
                  for s in shapes.MESH_SHAPES}
    assert sum(len(v) for v in with_shape.values()) >= 4 and all(len(v) >= 2 for v in with_shape.values())
    for kind in ("door", "knob"):
        assert len([t for t in tasks if any(f.kind == kind for f in t.fixtures)]) >= 2, kind
    # every mesh-shape task offers wrong_object a look-alike: same shape other colour, or same colour other shape
    for names in with_shape.values():
        for name in names:
            task = get_task(name)
            target = next(o for o in task.objects if o.shape in shapes.MESH_SHAPES and not o.distractor)
            looks = [o for o in task.objects if o.distractor and (o.shape == target.shape or o.color == target.color)]
            assert looks, name
