"""Outcome rules on hand-built recordings: each rule passes on the state it expects and fails otherwise."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from failgen_core.episode import Target
from failgen_core.failures.config import enumerate_variants, failure_config_for
from failgen_core.failures.types import MIN_TARGET_Z_M, make_injection
from failgen_core.outcomes import (
    RecordedScene,
    Recording,
    body_geometry,
    expected_effects,
    invalid_reason,
    measure,
)
from failgen_core.tasks.library import get_task
from failgen_core.tasks.predicates import PredicateContext, on_top

UP = (1.0, 0.0, 0.0, 0.0)  # top-down gripper (roll pi)
BAR_Z = 0.0175  # centre height of a resting 3.5 cm bar
STEPS_PER_KF = 20


def _pick_and_lift(*, grasp_offset_m: float = 0.0, held_after_close: str | None = "red_bar",
                   lift_m: float = 0.15, slip_step: int | None = None, support_at_slip: str = "",
                   blue_moves_m: float = 0.0) -> Recording:
    """A recording of pick_and_lift: hover (k0), close on the bar (k1), lift (k2), then settling.

    The bar rests at (0.5, 0, BAR_Z); the distractor blue bar at (0.5, 0.2, BAR_Z).
    """
    task = get_task("pick_and_lift")
    bar = np.array([0.5, 0.0, BAR_Z])
    targets = [bar + [0, 0, 0.1], bar, bar + [0, 0, lift_m]]
    reached = [targets[0], bar + [grasp_offset_m, 0, 0], bar + [grasp_offset_m, 0, lift_m]]
    n_kf = len(targets)
    total = n_kf * STEPS_PER_KF + 30
    steps = np.arange(1, total + 1)
    held: list[str | None] = []
    support: list[str] = []
    red = np.tile(bar, (total, 1)).astype(np.float32)
    for i, s in enumerate(steps):
        k = (s - 1) // STEPS_PER_KF
        carrying = held_after_close is not None and (k >= 2 or (k == 1 and s == 2 * STEPS_PER_KF))
        if slip_step is not None and s > slip_step:
            carrying = False
        held.append(held_after_close if carrying else None)
        support.append(support_at_slip if s == slip_step else ("" if carrying and k >= 2 else ("table" if carrying else "")))
        if carrying and k >= 2:
            red[i] = reached[2]
    blue = np.tile([0.5, 0.2, BAR_Z], (total, 1)).astype(np.float32)
    blue[total // 2:, 0] += blue_moves_m
    keyframes = []
    for k in range(n_kf):
        keyframes.append({
            "k": k, "source_k": k, "anchor": "red_bar", "perturbed": k == 1 and grasp_offset_m != 0,
            "nominal_pos": tuple(targets[k]), "nominal_quat": UP, "target_pos": tuple(reached[k]), "target_quat": UP,
            "reached_pos": tuple(reached[k]), "reached_quat": UP, "expected_pos": tuple(targets[k]), "expected_quat": UP,
            "gripper_action": task.keyframes[k].gripper, "step_index": k * STEPS_PER_KF + 1,
            "end_step": (k + 1) * STEPS_PER_KF,
        })
    quat = np.tile([0, 0, 0, 1], (total, 1)).astype(np.float32)
    nan = np.full(total, np.nan, np.float32)
    return Recording(
        task=task, keyframes=keyframes, step=steps, q=np.zeros((total, 9), np.float32), held=held,
        finger_contacts=[""] * total, arm_contacts=[""] * total, held_contacts=support,
        objects={"red_bar": (steps, red, quat, nan), "blue_bar": (steps, blue, quat, nan)},
        press_steps={}, slip_step=slip_step,
    )


def test_rules_of_pick_and_lift_come_from_the_task_file() -> None:
    rules = expected_effects(get_task("pick_and_lift"))
    kinds = [[(r.kind, r.body) for r in kf if r.kind != "undisturbed"] for kf in rules]
    assert kinds == [[("reach", None)], [("holds", "red_bar")], [("holds", "red_bar"), ("term", None)]]
    assert rules[2][1].expr == {"lifted": {"object": "red_bar", "height_m": 0.1}}
    assert ("undisturbed", "blue_bar") in [(r.kind, r.body) for r in rules[0]]


def test_nominal_recording_has_no_failed_subtask() -> None:
    outcome = measure(_pick_and_lift())
    assert outcome.failed_subtask is None and all(s.ok for s in outcome.subtasks)


def test_a_held_grasp_after_a_translation_is_yes() -> None:
    # The grasp keyframe was translated 1.5 cm, the fingers still closed on the bar and it was lifted.
    outcome = measure(_pick_and_lift(grasp_offset_m=0.015))
    assert outcome.failed_subtask is None
    assert outcome.subtasks[1].ok


def test_a_grasp_that_holds_nothing_fails_at_the_grasp() -> None:
    outcome = measure(_pick_and_lift(held_after_close=None))
    assert outcome.failed_subtask == 1
    assert "without holding the red bar" in (outcome.failure_message or "")


def test_reach_fails_beyond_tolerance_and_says_how_far() -> None:
    rec = _pick_and_lift()
    rec.keyframes[0]["reached_pos"] = tuple(np.array(rec.keyframes[0]["expected_pos"]) + [0, 0, 0.04])
    outcome = measure(rec)
    assert outcome.failed_subtask == 0
    assert outcome.failure_message == "the gripper ended 4.0 cm above its target"


def test_a_slip_in_the_air_drops_the_bar_and_fails_the_lift() -> None:
    rec = _pick_and_lift(slip_step=2 * STEPS_PER_KF + 5)
    assert invalid_reason(rec, "slip", {"fail_after": 5}, 2) is None
    outcome = measure(rec)
    assert outcome.failed_subtask == 2
    assert "slipped out of the gripper" in (outcome.failure_message or "")


def test_a_slip_before_lift_is_discarded() -> None:
    rec = _pick_and_lift(slip_step=2 * STEPS_PER_KF + 2, support_at_slip="table")
    assert invalid_reason(rec, "slip", {"fail_after": 2}, 2) == "slip_before_lift"


def test_a_slip_with_nothing_held_is_discarded() -> None:
    rec = _pick_and_lift(held_after_close=None, slip_step=2 * STEPS_PER_KF + 5)
    assert invalid_reason(rec, "slip", {"fail_after": 5}, 2) == "slip_nothing_held"
    assert invalid_reason(_pick_and_lift(), "slip", {"fail_after": 5}, 2) == "slip_not_fired"


def test_wrong_object_onto_the_held_body_is_discarded() -> None:
    rec = _pick_and_lift()
    params = {"original": "blue_bar", "alternative": "red_bar", "keyframes": [2]}
    assert invalid_reason(rec, "wrong_object", params, 2) == "wrong_object_held"
    assert invalid_reason(rec, "wrong_object", {**params, "alternative": "blue_bar"}, 2) is None


def test_unexplained_motion_is_discarded_but_a_blocked_one_is_not() -> None:
    rec = _pick_and_lift()
    kf = rec.keyframes[0]
    kf["perturbed"] = True
    kf["reached_pos"] = tuple(np.array(kf["expected_pos"]) + [0.0, 0.15, 0.0])
    assert invalid_reason(rec, "rotation_x", {}, 0) == "unexplained_motion"
    assert rec.finger_contacts is not None
    rec.finger_contacts[5] = "blue_bar"
    assert invalid_reason(rec, "rotation_x", {}, 0) is None


def test_a_knocked_distractor_fails_the_subtask_where_it_moved() -> None:
    outcome = measure(_pick_and_lift(blue_moves_m=0.05))
    assert outcome.failed_subtask is not None
    assert "knocked the blue bar 5.0 cm" in (outcome.failure_message or "")


def test_lift_too_low_fails_the_lifted_term() -> None:
    outcome = measure(_pick_and_lift(lift_m=0.06))
    assert outcome.failed_subtask == 2
    assert "only 6.0 cm above where it started" in (outcome.failure_message or "")


def test_older_recordings_without_held_body_say_what_cannot_be_computed() -> None:
    rec = _pick_and_lift()
    rec.held = None
    rec.held_contacts = None
    outcome = measure(rec)
    assert "holds:red_bar" in outcome.uncomputable
    assert outcome.failed_subtask is None


def _stack_scene(support_quat: tuple[float, float, float, float], support_z: float, top_z: float) -> RecordedScene:
    task = get_task("stack_three_blocks")
    steps = np.array([1])
    nan = np.full(1, np.nan, np.float32)

    def pose(xyz: tuple[float, float, float], quat: tuple[float, ...] = (0, 0, 0, 1)) -> tuple:
        return steps, np.array([xyz], np.float32), np.array([quat], np.float32), nan

    rec = Recording(task=task, keyframes=[], step=steps, q=np.zeros((1, 9), np.float32), held=[None],
                    finger_contacts=[""], arm_contacts=[""], held_contacts=[""],
                    objects={"blue_block": pose((0.5, 0.0, support_z), support_quat),
                             "red_block": pose((0.5, 0.0, top_z)), "green_block": pose((0.6, 0.2, 0.02))},
                    press_steps={})
    return RecordedScene(rec, body_geometry(task), 1)


def test_on_top_of_a_toppled_support_is_measured_in_world_z() -> None:
    # The 5 x 5 x 4 cm blue block lies on its side (rolled 90 degrees): 5 cm tall now, its top at 5 cm.
    s = math.sin(math.pi / 4)
    toppled = _stack_scene((s, 0.0, 0.0, s), 0.025, 0.05 + 0.02)
    ctx = PredicateContext(toppled, {}, {})  # type: ignore[arg-type]
    assert on_top(ctx, object="red_block", support="blue_block")
    upright = _stack_scene((0, 0, 0, 1), 0.02, 0.04 + 0.02)
    assert on_top(PredicateContext(upright, {}, {}), object="red_block", support="blue_block")  # type: ignore[arg-type]
    beside = _stack_scene((s, 0.0, 0.0, s), 0.025, 0.02)  # the red block on the table next to it
    assert not on_top(PredicateContext(beside, {}, {}), object="red_block", support="blue_block")  # type: ignore[arg-type]


def test_translation_never_commands_a_target_below_the_table() -> None:
    injection = make_injection("translation_z", 1, {"axis": "z", "delta_m": -0.08, "object": "red_bar"})
    target = injection.modify_target(1, Target(np.array([0.5, 0.0, BAR_Z]), np.array(UP), "close"), None)
    assert target.pos[2] >= MIN_TARGET_Z_M
    assert target.pos[2] == pytest.approx(BAR_Z + 0.08)
    assert injection.params["delta_m"] == pytest.approx(0.08) and injection.params["flipped_from_below_table"]


@pytest.mark.parametrize("task_name", ["stack_three_blocks", "sort_blocks_into_trays", "put_in_box_and_close"])
def test_wrong_object_alternatives_are_never_carried_and_prefer_lookalikes(task_name: str) -> None:
    from failgen_core.outcomes import holding

    task = get_task(task_name)
    held = holding(task)
    distractors = {o.name for o in task.objects if o.distractor}
    for variant in enumerate_variants(failure_config_for(task), task, {"wrong_object"}):
        listed = variant.entry.keyframes or [k for k, kf in enumerate(task.keyframes) if kf.anchor == variant.entry.original]
        first = min(listed)
        assert variant.alternative != (held[first - 1] if first > 0 else None)
        if distractors & set(variant.entry.alternatives):
            assert variant.alternative in distractors


def test_every_nominal_demo_passes_its_outcome_rules_and_reaches_its_targets(world: Any) -> None:
    """Seed 0 of every library task: no measured failure, every keyframe within 1 cm and 5 degrees of
    its target (or of the tolerances its task file gives, with the reason)."""
    from failgen_core.episode import run_episode
    from failgen_core.outcomes import recording_from_rollout
    from failgen_core.rotations import geodesic_angle
    from failgen_core.tasks.library import sampled_task_names

    for name in sampled_task_names():  # the hand-written tasks and one composed task per family
        task = get_task(name)
        rollout = run_episode(world, task, 0)
        outcome = measure(recording_from_rollout(rollout))
        assert rollout.success and outcome.failed_subtask is None, (name, outcome.failure_message)
        for kf in rollout.keyframes:
            spec = task.keyframes[kf["k"]]
            tolerance = spec.reach_tolerance_m or 0.01
            miss = float(np.linalg.norm(np.array(kf["reached_pos"]) - np.array(kf["expected_pos"])))
            assert miss <= tolerance, (name, kf["k"], miss)
            turned = math.degrees(geodesic_angle(np.array(kf["reached_quat"]), np.array(kf["expected_quat"])))
            assert turned <= (spec.reach_tolerance_deg or 5.0), (name, kf["k"], turned)
            assert (spec.reach_tolerance_m is None and spec.reach_tolerance_deg is None) or spec.reach_why
        rollout.release()


def test_the_recorder_stores_what_the_world_accessors_return(world: Any) -> None:
    """The per-step recorder reads the client directly; its last row equals World's own accessors."""
    from failgen_core.episode import run_episode

    rollout = run_episode(world, get_task("push_button"), 0)
    pos, quat = world.ee_pose()
    assert np.array_equal(rollout.steps["q"][-1], world.joint_positions().astype(np.float32))
    assert np.array_equal(rollout.steps["ee_pos"][-1], pos.astype(np.float32))
    assert np.array_equal(rollout.steps["ee_quat"][-1], quat.astype(np.float32))
    names = rollout.objects["object"]
    last = {n: i for i, n in enumerate(names)}  # the last row of each body
    for name in world.bodies:
        i = last[name]
        assert np.array_equal(rollout.objects["pos"][i], world.body_pose(name)[0].astype(np.float32))
        assert np.array_equal(rollout.objects["joint"][i], np.float32(world.joint_position(name)), equal_nan=True)
    assert set(rollout.scene["press_steps"]) == {"red_button"}
    rollout.release()
