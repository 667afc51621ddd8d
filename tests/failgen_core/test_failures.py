"""Failure injection checked from recorded physics, not from flags (issue 3, "Must show")."""

from __future__ import annotations

import numpy as np
import pytest

from failgen_core.episode import run_episode
from failgen_core.failures.config import default_config, enumerate_variants, sample_params
from failgen_core.failures.types import FAILURE_TYPES, make_injection
from failgen_core.sim.world import World
from failgen_core.tasks.library import get_task


@pytest.fixture(scope="module")
def world() -> World:
    w = World()
    yield w
    w.close()


def _track(rollout, name: str) -> tuple[np.ndarray, np.ndarray]:
    obj = rollout.objects
    sel = np.array(obj["object"]) == name
    return obj["step"][sel], obj["pos"][sel]


def test_all_eleven_types_are_registered() -> None:
    assert len(FAILURE_TYPES) == 11
    assert {"grasp", "slip", "no_rotation", "wrong_sequence", "wrong_object"} <= set(FAILURE_TYPES)


def test_slip_object_ends_lower_than_nominal(world: World) -> None:
    task = get_task("pick_and_lift")
    nominal = run_episode(world, task, 0)
    n_steps, n_pos = _track(nominal, "red_bar")
    nominal_end_z = float(n_pos[-1, 2])
    nominal.release()
    slip = run_episode(world, task, 0, make_injection("slip", 2, {"fail_after": 5, "object": None}))
    s_steps, s_pos = _track(slip, "red_bar")
    start = slip.keyframes[2]["step_index"]
    after = s_pos[s_steps >= start]
    assert slip.success is False and nominal.success is True
    assert float(after[-1, 2]) < nominal_end_z - 0.08  # it fell back towards the table
    assert slip.keyframes[2]["gripper_action"] == "none"
    slip.release()


def test_grasp_failure_never_lifts_the_object(world: World) -> None:
    task = get_task("pick_and_lift")
    rollout = run_episode(world, task, 1, make_injection("grasp", 1, {"object": "red_bar"}))
    _, pos = _track(rollout, "red_bar")
    assert float(pos[:, 2].max()) < float(pos[0, 2]) + 0.01
    assert rollout.keyframes[1]["gripper_action"] == "none"
    assert rollout.success is False
    rollout.release()


@pytest.mark.parametrize(("axis", "delta"), [("z", 0.05), ("x", -0.04), ("y", 0.045)])
def test_translation_keyframe_reached_at_recorded_offset(world: World, axis: str, delta: float) -> None:
    task = get_task("pick_and_lift")
    rollout = run_episode(world, task, 2, make_injection(f"translation_{axis}", 0,
                                                         {"axis": axis, "delta_m": delta, "object": "red_bar"}))
    kf = rollout.keyframes[0]
    offset = np.array(kf["reached_pos"]) - np.array(kf["nominal_pos"])
    expected = np.zeros(3)
    expected["xyz".index(axis)] = delta
    assert np.all(np.abs(offset - expected) <= 0.005), (offset, expected)
    assert kf["perturbed"] is True
    rollout.release()


def test_wrong_object_moves_the_distractor_not_the_original(world: World) -> None:
    task = get_task("pick_and_lift")
    params = {"original": "red_bar", "alternative": "blue_bar", "keyframes": [0, 1, 2]}
    rollout = run_episode(world, task, 3, make_injection("wrong_object", 0, params))
    _, red = _track(rollout, "red_bar")
    _, blue = _track(rollout, "blue_bar")
    assert np.linalg.norm(red[-1] - red[0]) < 0.01
    assert float(blue[-1, 2] - blue[0, 2]) > 0.08
    assert rollout.success is False
    assert {kf["anchor"] for kf in rollout.keyframes} == {"blue_bar"}
    rollout.release()


def test_wrong_sequence_visits_swapped_keyframes_in_swapped_order(world: World) -> None:
    task = get_task("push_buttons_in_order")
    nominal = run_episode(world, task, 0)
    presses = nominal.scene["press_steps"]
    assert presses["yellow_button"] < presses["purple_button"]
    nominal.release()
    rollout = run_episode(world, task, 0, make_injection("wrong_sequence", 1, {"pair": [1, 4]}))
    assert [kf["source_k"] for kf in rollout.keyframes] == [0, 4, 2, 3, 1, 5]
    # The executed keyframe 1 targets the purple button (task keyframe 4), so purple is pressed first.
    swapped = rollout.scene["press_steps"]
    assert "purple_button" in swapped
    assert swapped["purple_button"] < swapped.get("yellow_button", 10**9)
    assert rollout.success is False
    rollout.release()


def test_no_rotation_keeps_previous_orientation(world: World) -> None:
    task = get_task("pick_and_lift")
    rollout = run_episode(world, task, 4, make_injection("no_rotation", 1, {"previous_keyframe": 0}))
    k0, k1 = rollout.keyframes[0], rollout.keyframes[1]
    assert np.allclose(k1["target_quat"], k0["target_quat"])
    rollout.release()


def test_rotation_turns_the_commanded_orientation_about_the_named_axis(world: World) -> None:
    from failgen_core.rotations import geodesic_angle, twist_between

    task = get_task("pick_and_lift")
    rollout = run_episode(world, task, 0, make_injection("rotation_z", 0, {"axis": "z", "delta_rad": 0.5}))
    kf = rollout.keyframes[0]
    target, nominal = np.array(kf["target_quat"]), np.array(kf["nominal_quat"])
    assert abs(twist_between(target, nominal, "z") - 0.5) < 1e-3
    assert abs(geodesic_angle(target, nominal) - 0.5) < 1e-3
    rollout.release()


def test_sampled_params_are_deterministic_and_in_range() -> None:
    task = get_task("stack_two_blocks")
    variants = enumerate_variants(default_config(task), task)
    assert {v.failure_type for v in variants} >= {"grasp", "slip", "translation_x", "wrong_sequence"}
    for v in variants:
        a, b = sample_params(v, task, 7), sample_params(v, task, 7)
        assert a == b
        if "delta_m" in a:
            assert 0.04 <= abs(a["delta_m"]) <= 0.1
        if "delta_rad" in a:
            assert 0.5 <= abs(a["delta_rad"]) <= 1.571
        if "fail_after" in a:
            assert 5 <= a["fail_after"] <= 30


def test_every_registered_type_is_complete() -> None:
    """One class per type attaches to its spec (mode, config fields, patterns); templates exist for it."""
    import re

    from failgen_core.dataset.vocabulary import FAILURE_MODES
    from failgen_core.failures.config import FailureEntry
    from failgen_core.failures.types import FAILURE_CLASSES, FailureType
    from failgen_core.qa import TERSE_ONLY_TEMPLATES_PATH, load_templates

    assert list(FAILURE_CLASSES) == list(FAILURE_TYPES)
    template_sets = [load_templates(), load_templates(TERSE_ONLY_TEMPLATES_PATH)]
    for name, cls in FAILURE_CLASSES.items():
        assert issubclass(cls, FailureType) and cls.name == name
        assert cls.mode == FAILURE_MODES[name]
        assert cls.spec.patterns and all(re.compile(p) for p in cls.spec.patterns)
        assert set(cls.config_fields) <= set(FailureEntry.model_fields), name
        assert cls.__doc__ and name in cls.__doc__
        for templates in template_sets:
            assert templates.template(name, "terse") and templates.template(name, "descriptive")
        injection = make_injection(name, 0, {})
        assert injection.failure_type == name and isinstance(injection, cls)


def test_every_type_samples_from_its_class() -> None:
    from failgen_core.failures.types import FAILURE_CLASSES

    task = get_task("stack_two_blocks")
    seen = set()
    for v in enumerate_variants(default_config(task), task):
        params = sample_params(v, task, 3)
        assert isinstance(params, dict)
        assert set(v.key()) >= {"type", "keyframe"}
        seen.add(v.failure_type)
    assert seen == set(FAILURE_CLASSES)
