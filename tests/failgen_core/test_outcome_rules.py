"""Each outcome rule on hand-built recordings of library tasks: the state it expects passes, the failure
it describes fails at the right sub-task with the measured words.

Keyframe k spans steps ``k*STEPS+1 .. (k+1)*STEPS``; the recording starts at step 0 (frame 0) and ends
``SETTLE`` steps after the last keyframe. Every keyframe reaches its target unless a test moves it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from failgen_core.outcomes import Recording, invalid_reason, measure
from failgen_core.tasks.library import get_task

STEPS = 20
SETTLE = 30
UP = (1.0, 0.0, 0.0, 0.0)
IDENTITY = (0.0, 0.0, 0.0, 1.0)
ROLLED = (math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4))  # 90 degrees about x: a block on its side
NAN = float("nan")


def start(k: int) -> int:
    """First step of keyframe k."""
    return k * STEPS + 1


def end(k: int) -> int:
    """Last step of keyframe k."""
    return (k + 1) * STEPS


Waypoint = tuple[int, tuple[float, float, float], tuple[float, float, float, float], float]


def _recording(task_name: str, *, held_after: list[str | None], bodies: dict[str, list[Waypoint]],
               press_steps: dict[str, int] | None = None, open_fingers_after: set[int] = frozenset(),  # type: ignore[assignment]
               finger_contacts: dict[str, range] | None = None, slip_step: int | None = None) -> Recording:
    """A recording of ``task_name``.

    Args:
        held_after: the body held at the end of each keyframe (a close attaches at its last step).
        bodies: per body, waypoints (first step, position, quaternion, joint), each holding until the next.
        press_steps: button -> first pressed step.
        open_fingers_after: keyframes at whose end the fingers are open (else closed).
        finger_contacts: body -> the steps at which a finger touches it.
        slip_step: the step a slip fired.
    """
    task = get_task(task_name)
    n_kf = len(task.keyframes)
    assert len(held_after) == n_kf
    total = n_kf * STEPS + SETTLE
    steps = np.arange(0, total + 1)
    held: list[str | None] = []
    q = np.zeros((len(steps), 9), np.float32)
    for i, s in enumerate(steps):
        k = (s - 1) // STEPS
        if s == 0:
            held.append(None)
        elif k >= n_kf:
            held.append(held_after[-1])
        else:
            held.append(held_after[k] if s == end(k) else (held_after[k - 1] if k > 0 else None))
        if min(k, n_kf - 1) in open_fingers_after:
            q[i, 7:9] = 0.04
    objects = {}
    for name in task.body_names:
        waypoints = sorted(bodies[name])
        pos = np.zeros((len(steps), 3), np.float32)
        quat = np.zeros((len(steps), 4), np.float32)
        joint = np.zeros(len(steps), np.float32)
        for i, s in enumerate(steps):
            _, p, r, j = [w for w in waypoints if w[0] <= s][-1]
            pos[i], quat[i], joint[i] = p, r, j
        objects[name] = (steps, pos, quat, joint)
    fingers = [""] * len(steps)
    for body, when in (finger_contacts or {}).items():
        for s in when:
            fingers[s] = body
    target = (0.5, 0.0, 0.2)
    keyframes = [{
        "k": k, "source_k": k, "anchor": kf.anchor, "perturbed": False,
        "nominal_pos": target, "nominal_quat": UP, "target_pos": target, "target_quat": UP,
        "reached_pos": target, "reached_quat": UP, "expected_pos": target, "expected_quat": UP,
        "gripper_action": kf.gripper, "step_index": start(k), "end_step": end(k),
    } for k, kf in enumerate(task.keyframes)]
    return Recording(task=task, keyframes=keyframes, step=steps, q=q, held=held, finger_contacts=fingers,
                     arm_contacts=[""] * len(steps), held_contacts=[""] * len(steps), objects=objects,
                     press_steps=dict(press_steps or {}), slip_step=slip_step)


def _still(xyz: tuple[float, float, float], quat: tuple[float, float, float, float] = IDENTITY,
           joint: float = NAN) -> list[Waypoint]:
    return [(0, xyz, quat, joint)]


# --------------------------------------------------------------------------------------------- push_button
def _push_button(**overrides: Any) -> Recording:
    args: dict[str, Any] = {
        "held_after": [None, None, None],
        "bodies": {"red_button": _still((0.5, 0.1, 0.0), joint=0.0), "blue_button": _still((0.5, -0.1, 0.0), joint=0.0)},
        "press_steps": {"red_button": start(1) + 10},
    }
    args.update(overrides)
    return _recording("push_button", **args)


def test_push_button_nominal_passes_every_rule() -> None:
    outcome = measure(_push_button())
    assert outcome.failed_subtask is None and not outcome.uncomputable


def test_a_close_in_free_space_that_leaves_the_fingers_open_fails_the_closed_rule() -> None:
    outcome = measure(_push_button(open_fingers_after={0}))
    assert outcome.failed_subtask == 0
    assert outcome.failure_message == "the gripper's fingers stayed open"


def test_an_unpressed_button_fails_the_press_and_a_forbidden_press_fails_where_it_happened() -> None:
    unpressed = measure(_push_button(press_steps={}))
    assert unpressed.failed_subtask == 1
    assert unpressed.failure_message == "the red button was not pressed down"
    both = measure(_push_button(press_steps={"red_button": start(1) + 10, "blue_button": start(1) + 12}))
    assert both.failed_subtask == 1
    assert both.failure_message == "the blue button was pressed"
    assert both.subtasks[0].ok  # the invariant held until the press


# --------------------------------------------------------------------------------------------- stack_two_blocks
BAR_REST = (0.5, 0.0, 0.0175)
BLOCK = (0.5, 0.15, 0.02)  # 5 x 5 x 4 cm, top at 4 cm
ON_BLOCK = (0.5, 0.15, 0.04 + 0.0175)
CARRIED = (0.5, 0.0, 0.14)


def _stack(*, held_after: list[str | None] | None = None, bar: list[Waypoint] | None = None,
           block: list[Waypoint] | None = None, **kw: Any) -> Recording:
    return _recording(
        "stack_two_blocks",
        held_after=held_after or [None, "green_bar", "green_bar", "green_bar", None, None],
        bodies={
            "green_bar": bar or [(0, BAR_REST, IDENTITY, NAN), (start(2), CARRIED, IDENTITY, NAN),
                                 (start(4) + 10, ON_BLOCK, IDENTITY, NAN)],
            "yellow_block": block or _still(BLOCK),
            "green_cylinder": _still((0.6, -0.15, 0.02)),
        }, open_fingers_after={0, 4, 5}, **kw)


def test_stack_nominal_passes_every_rule() -> None:
    assert measure(_stack()).failed_subtask is None


def test_an_open_that_keeps_holding_fails_the_release() -> None:
    outcome = measure(_stack(held_after=[None, "green_bar", "green_bar", "green_bar", "green_bar", "green_bar"]))
    assert outcome.failed_subtask == 4
    assert outcome.failure_message == "the gripper still held the green bar after opening"


def test_holding_the_wrong_body_names_both() -> None:
    outcome = measure(_stack(held_after=[None, "green_cylinder", "green_cylinder", "green_cylinder", None, None]))
    assert outcome.failed_subtask == 1
    assert outcome.failure_message == "the gripper held the green cylinder instead of the green bar"


def test_a_body_lost_without_a_slip_fell_out_later_than_the_perturbed_grasp() -> None:
    # A translated grasp (k1) still held the bar; it fell out while lifting (k2): the measured failure is k2.
    rec = _stack(held_after=[None, "green_bar", None, None, None, None],
                 bar=[(0, BAR_REST, IDENTITY, NAN), (start(2) + 5, (0.52, 0.0, 0.0175), IDENTITY, NAN)])
    rec.keyframes[1]["perturbed"] = True
    outcome = measure(rec)
    assert outcome.subtasks[1].ok
    assert outcome.failed_subtask == 2
    assert outcome.failure_message == "the green bar fell out of the gripper"


def test_a_placement_undone_later_fails_the_keeps_rule_at_the_later_subtask() -> None:
    knocked = [(0, BAR_REST, IDENTITY, NAN), (start(2), CARRIED, IDENTITY, NAN), (start(4) + 10, ON_BLOCK, IDENTITY, NAN),
               (start(5) + 5, (0.5, 0.27, 0.0175), IDENTITY, NAN)]
    outcome = measure(_stack(bar=knocked))
    assert outcome.subtasks[4].ok
    assert outcome.failed_subtask == 5
    message = outcome.failure_message or ""
    assert message.startswith("the green bar ended 12 cm from the centre of the yellow block, not on it")
    assert message.endswith(", although an earlier sub-task had achieved it")


def test_a_bar_on_a_toppled_support_is_on_it_in_world_z() -> None:
    # The block lies on its side: 5 cm tall now, top at 5 cm; the bar rests on that top.
    on_side = (0.5, 0.15, 0.025)
    on_toppled = (0.5, 0.15, 0.05 + 0.0175)
    bar = [(0, BAR_REST, IDENTITY, NAN), (start(2), CARRIED, IDENTITY, NAN), (start(4) + 10, on_toppled, IDENTITY, NAN)]
    assert measure(_stack(bar=bar, block=_still(on_side, ROLLED))).failed_subtask is None
    beside = [*bar[:2], (start(4) + 10, (0.5, 0.22, 0.0175), IDENTITY, NAN)]  # put down on the table next to it
    outcome = measure(_stack(bar=beside, block=_still(on_side, ROLLED)))
    assert outcome.failed_subtask == 4
    assert "not on it" in (outcome.failure_message or "")


def test_a_slip_that_fired_while_supported_is_discarded_and_in_the_air_is_kept() -> None:
    rec = _stack(slip_step=start(2) + 3, held_after=[None, "green_bar", None, None, None, None])
    assert invalid_reason(rec, "slip", {"fail_after": 3}, 2) is None
    assert rec.held_contacts is not None
    rec.held_contacts[start(2) + 3] = "table"
    assert invalid_reason(rec, "slip", {"fail_after": 3}, 2) == "slip_before_lift"
    outcome = measure(_stack(slip_step=start(2) + 3, held_after=[None, "green_bar", None, None, None, None]))
    assert outcome.failed_subtask == 2
    assert outcome.failure_message == "the green bar slipped out of the gripper as it moved"


# --------------------------------------------------------------------------------------------- open_drawer
def _drawer(opened: float, *, pushed_back_in_k3: bool = False) -> Recording:
    joint = [(0, (0.6, 0.0, 0.0), IDENTITY, 0.0), (start(2) + 10, (0.6, 0.0, 0.0), IDENTITY, opened)]
    if pushed_back_in_k3:
        joint.append((start(3) + 5, (0.6, 0.0, 0.0), IDENTITY, 0.02))
    return _recording("open_drawer", held_after=[None, "drawer", None, None], bodies={"drawer": joint},
                      open_fingers_after={0, 2, 3})


def test_a_drawer_opened_far_enough_passes_and_a_short_pull_says_how_far() -> None:
    assert measure(_drawer(0.14)).failed_subtask is None
    outcome = measure(_drawer(0.05))
    assert outcome.failed_subtask == 2
    assert outcome.failure_message == "the drawer opened only 5.0 cm (it needed 10 cm)"
    assert outcome.subtasks[2].first_failure().measured["joint"] == pytest.approx(0.05)  # type: ignore[union-attr]


def test_a_drawer_pushed_shut_again_fails_the_retreat() -> None:
    outcome = measure(_drawer(0.14, pushed_back_in_k3=True))
    assert outcome.failed_subtask == 3
    assert "although an earlier sub-task had achieved it" in (outcome.failure_message or "")


# --------------------------------------------------------------------------------------------- close_lid
def _lid(*, touched_again: bool) -> Recording:
    # Pushed to 0.3 rad by the end of k3, the lid falls shut 40 steps later.
    lid = [(0, (0.55, 0.0, 0.0), IDENTITY, 1.2), (start(3) + 5, (0.55, 0.0, 0.0), IDENTITY, 0.3),
           (end(3) + 40, (0.55, 0.0, 0.0), IDENTITY, 0.05)]
    contacts = {"box": range(end(3) + 20, end(3) + 30)} if touched_again else None
    return _recording("close_lid", held_after=[None] * 5, bodies={"box": lid}, finger_contacts=contacts)


def test_a_lid_that_falls_shut_on_its_own_after_the_push_counts_for_the_push() -> None:
    assert measure(_lid(touched_again=False)).failed_subtask is None


def test_a_lid_shut_only_by_a_later_touch_fails_the_push() -> None:
    outcome = measure(_lid(touched_again=True))
    assert outcome.failed_subtask == 3
    assert outcome.failure_message == "the box is still open by 0.30 rad (it needed less than 0.12 rad)"


# --------------------------------------------------------------------------------------------- reach
def _pick(**kw: Any) -> Recording:
    bar = [(0, (0.5, 0.0, 0.0175), IDENTITY, NAN), (start(2), (0.5, 0.0, 0.15), IDENTITY, NAN)]
    return _recording("pick_and_lift", held_after=[None, "red_bar", "red_bar"],
                      bodies={"red_bar": bar, "blue_bar": _still((0.5, 0.2, 0.0175))}, open_fingers_after={0}, **kw)


def test_a_stopped_reach_names_what_stopped_it() -> None:
    def stopped(touching: str | None) -> str | None:
        rec = _pick(finger_contacts={touching: range(start(0), end(0))} if touching else None)
        kf = rec.keyframes[0]
        expected = np.array(kf["expected_pos"])
        kf["target_pos"] = tuple(expected - [0, 0, 0.06])  # commanded 6 cm lower (a translation)
        kf["reached_pos"] = tuple(expected - [0, 0, 0.03])  # but stopped half way
        outcome = measure(rec)
        assert outcome.failed_subtask == 0
        return outcome.failure_message

    assert stopped("table") == "the gripper ended 3.0 cm below its target, stopped by the table"
    assert stopped("blue_bar") == "the gripper ended 3.0 cm below its target, stopped by the blue bar"
    assert stopped(None) == "the gripper ended 3.0 cm below its target"


def test_a_turned_reach_at_the_right_place_says_how_many_degrees() -> None:
    rec = _pick()
    half = math.radians(40) / 2
    rec.keyframes[0]["reached_quat"] = (math.cos(half), 0.0, 0.0, math.sin(half))  # UP turned 40 degrees about x
    outcome = measure(rec)
    assert outcome.failed_subtask == 0
    assert outcome.failure_message == "the gripper was turned 40 degrees from the orientation it needed"


# --------------------------------------------------------------------------------------------- insertion
SOCKET = (0.55, 0.0, 0.0)
PEG_REST = (0.45, 0.1, 0.05)
PEG_CARRIED = (0.55, 0.0, 0.2)
ACROSS = (math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4))  # the peg's axis horizontal


def _peg(final: tuple[float, float, float], quat: tuple[float, float, float, float] = IDENTITY) -> Recording:
    peg = [(0, PEG_REST, IDENTITY, NAN), (start(2), PEG_CARRIED, IDENTITY, NAN), (start(4) + 10, final, quat, NAN)]
    return _recording("insert_red_peg_not_orange", held_after=[None, "red_peg", "red_peg", "red_peg", None, None],
                      bodies={"red_peg": peg, "orange_peg": _still((0.45, -0.15, 0.05)), "socket": _still(SOCKET)},
                      open_fingers_after={0, 4, 5})


def test_a_peg_standing_in_the_hole_is_inserted() -> None:
    assert measure(_peg((0.55, 0.0, 0.056))).failed_subtask is None


def test_a_peg_lying_across_the_socket_is_not_inserted() -> None:
    outcome = measure(_peg((0.55, 0.0, 0.062), ACROSS))
    assert outcome.failed_subtask == 4
    assert (outcome.failure_message or "").startswith("the red peg lay across the white socket, tilted 90 degrees")


def test_a_peg_resting_on_the_rim_is_not_inserted() -> None:
    outcome = measure(_peg((0.55, 0.0, 0.097)))
    assert outcome.failed_subtask == 4
    assert "stopped on the rim of the white socket" in (outcome.failure_message or "")


# --------------------------------------------------------------------------------------------- friction holds
RING_REST = (0.45, 0.1, 0.006)
TRAY = (0.6, 0.0, 0.0)
IN_TRAY = (0.6, 0.0, 0.02)


def _ring(*, hooked: bool) -> Recording:
    """put_orange_ring_in_tray: the ring is lowered into the tray and released at k4; hooked, it rises with the
    retreat (k5) on the open fingers."""
    ring = [(0, RING_REST, IDENTITY, NAN), (start(2), (0.45, 0.1, 0.13), IDENTITY, NAN), (start(4) + 10, IN_TRAY, IDENTITY, NAN)]
    if hooked:
        ring += [(start(5) + 10, (0.6, 0.0, 0.08), IDENTITY, NAN), (end(5), (0.6, 0.0, 0.12), IDENTITY, NAN)]
    rec = _recording("put_orange_ring_in_tray", held_after=[None, "orange_ring", "orange_ring", "orange_ring", None, None],
                     bodies={"orange_ring": ring, "orange_cylinder": _still((0.4, -0.2, 0.015)),
                             "purple_ring": _still((0.4, 0.2, 0.006)), "tray": _still(TRAY)},
                     open_fingers_after={0, 4, 5},
                     finger_contacts={"orange_ring": range(start(4) + 10, len(range(0, 6 * STEPS + SETTLE + 1)))
                                      if hooked else range(start(4) + 10, end(4) + 1)})
    ee = np.zeros((len(rec.step), 3), np.float32)
    for i, s in enumerate(rec.step):
        ee[i] = (0.6, 0.0, 0.04 if s <= end(4) else 0.14)
    rec.ee_pos = ee
    return rec


def test_a_ring_released_into_the_tray_rests_there() -> None:
    outcome = measure(_ring(hooked=False))
    assert outcome.failed_subtask is None
    assert outcome.subtasks[4].checks[0].measured.get("held_by") is None


def test_a_ring_hooked_on_the_open_fingers_was_never_placed() -> None:
    outcome = measure(_ring(hooked=True))
    assert outcome.failed_subtask == 4
    message = outcome.failure_message or ""
    assert message.startswith("the orange ring stayed caught on the gripper's fingers"), message
    released = next(c for c in outcome.subtasks[4].checks if c.rule.startswith("released:"))
    assert released.ok is False and released.measured["held_by"] == "contact"


def test_the_although_clause_is_said_only_when_the_earlier_check_measured_it() -> None:
    knocked = [(0, BAR_REST, IDENTITY, NAN), (start(2), CARRIED, IDENTITY, NAN), (start(4) + 10, ON_BLOCK, IDENTITY, NAN),
               (start(5) + 5, (0.5, 0.27, 0.0175), IDENTITY, NAN)]
    outcome = measure(_stack(bar=knocked))
    check = outcome.subtasks[5].first_failure()
    assert check is not None and check.measured["achieved_at"] == 4
