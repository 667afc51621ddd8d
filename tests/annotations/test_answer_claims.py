"""The answer-claim rules of ``failatlas check`` on hand-built recordings: each fires on a contradicting
answer and stays quiet on a consistent one."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from annotations.physics_checks import CLAIM_RULES, RULES, Claim, answer_claims
from failgen_core.outcomes import Recording, measure
from failgen_core.rotations import rotate_about
from failgen_core.tasks.library import get_task

UP = (1.0, 0.0, 0.0, 0.0)  # top-down gripper (roll pi), x y z w
BAR_Z = 0.0175  # centre height of a resting 3.5 cm bar
STEPS_PER_KF = 20


def _recording(*, reached_offset: tuple[float, float, float] = (0.0, 0.0, 0.0), turn: tuple[str, float] | None = None,
               at: int = 1) -> Recording:
    """pick_and_lift (hover k0, close k1, lift k2) that never lifts the bar; keyframe ``at`` ends
    ``reached_offset`` from its target and turned by ``turn`` (axis, radians) from its orientation."""
    task = get_task("pick_and_lift")
    bar = np.array([0.5, 0.0, BAR_Z])
    targets = [bar + [0, 0, 0.1], bar, bar + [0, 0, 0.15]]
    total = len(targets) * STEPS_PER_KF + 30
    steps = np.arange(1, total + 1)
    keyframes = []
    for k, target in enumerate(targets):
        reached = target + (np.array(reached_offset) if k == at else 0.0)
        quat = tuple(rotate_about(UP, turn[0], turn[1])) if turn is not None and k == at else UP
        keyframes.append({
            "k": k, "source_k": k, "anchor": "red_bar", "perturbed": k == at,
            "nominal_pos": tuple(target), "nominal_quat": UP, "target_pos": tuple(reached), "target_quat": quat,
            "reached_pos": tuple(reached), "reached_quat": quat, "expected_pos": tuple(target), "expected_quat": UP,
            "gripper_action": task.keyframes[k].gripper, "step_index": k * STEPS_PER_KF + 1,
            "end_step": (k + 1) * STEPS_PER_KF,
        })
    still = np.tile(bar, (total, 1)).astype(np.float32)
    quat = np.tile([0, 0, 0, 1], (total, 1)).astype(np.float32)
    nan = np.full(total, np.nan, np.float32)
    return Recording(
        task=task, keyframes=keyframes, step=steps, q=np.zeros((total, 9), np.float32), held=[None] * total,
        finger_contacts=[""] * total, arm_contacts=[""] * total, held_contacts=[""] * total,
        objects={"red_bar": (steps, still, quat, nan),
                 "blue_bar": (steps, np.tile([0.5, 0.2, BAR_Z], (total, 1)).astype(np.float32), quat, nan)},
        press_steps={},
    )


def _claims(rec: Recording, text: str, *, failure_type: str, keyframe: int, failed: int, subtask: int,
            params: str = "{}") -> list[Claim]:
    ep: dict[str, Any] = {"failure_type": failure_type, "failure_keyframe": keyframe, "failed_subtask": failed,
                          "params": params}
    qa = {"qa_id": "q1", "subtask": subtask, "label": "no", "explanation": text}
    return answer_claims(rec, measure(rec), ep, [qa])


def _verdicts(claims: list[Claim], kind: str) -> list[bool]:
    return [c.contradicted for c in claims if c.kind == kind]


def test_every_claim_kind_reports_under_a_check_rule() -> None:
    assert set(CLAIM_RULES.values()) <= set(RULES)
    assert {"physics_angle_claim", "physics_cause_not_named", "physics_unmeasured_clause",
            "physics_offset_claim"} == set(CLAIM_RULES.values())


@pytest.mark.parametrize("pitch_deg", [40.0, 88.0])
def test_angle_claim_is_the_twist_about_the_named_axis(pitch_deg: float) -> None:
    rec = _recording(turn=("y", math.radians(pitch_deg)))
    ok = _claims(rec, f"No, the gripper was pitched {pitch_deg:.0f} degrees clockwise: the red bar was only 0.0 cm "
                      "above where it started, so it failed to grasp the red bar.",
                 failure_type="rotation_y", keyframe=1, failed=1, subtask=1)
    wrong = _claims(rec, f"No, the gripper was pitched {pitch_deg + 25:.0f} degrees clockwise, so it failed to grasp "
                         "the red bar.", failure_type="rotation_y", keyframe=1, failed=1, subtask=1)
    assert _verdicts(ok, "stated_angle") == [False]
    assert _verdicts(wrong, "stated_angle") == [True]
    assert "twist about y" in next(c.message for c in wrong if c.kind == "stated_angle")


def test_angle_claim_reads_the_keyframe_the_answer_describes() -> None:
    """A head about a later sub-task than the perturbed one states the asked sub-task's twist (0 here)."""
    rec = _recording(turn=("y", math.radians(54)), at=1)
    head_of_k1 = ("No, the gripper was pitched 54 degrees clockwise: the red bar was only 0.0 cm above where it started, so "
                  "it failed to lift the red bar.")
    # Perturbed at k1, asked at k2, named as the cause: the stated angle is the cause's, measured at k1.
    assert _verdicts(_claims(rec, head_of_k1 + " The cause came earlier, when the robot was to grasp the red bar.",
                             failure_type="rotation_y", keyframe=1, failed=2, subtask=2), "stated_angle") == [False]
    # Perturbed at k2 and failed at k1 (before it): the answer describes k1, whose twist is 54.
    rec_late = _recording(turn=("y", math.radians(54)), at=2)
    assert _verdicts(_claims(rec_late, head_of_k1, failure_type="rotation_y", keyframe=2, failed=1, subtask=1),
                     "stated_angle") == [True]


def test_cause_not_named_fires_when_the_earlier_subtask_is_missing() -> None:
    rec = _recording(reached_offset=(0.05, 0.0, 0.0))
    named = ("No, the red bar was only 0.0 cm above where it started. The cause came earlier, when the robot was to "
             "grasp the red bar: the gripper ended up 5 cm forward of where it should have been. So it failed to "
             "lift the red bar.")
    silent = ("No, the gripper ended up 5 cm forward (away from the robot) of where it should have been, so it "
              "failed to lift the red bar.")
    assert _verdicts(_claims(rec, named, failure_type="translation_x", keyframe=1, failed=2, subtask=2),
                     "asked_subtask") == [False]
    assert _verdicts(_claims(rec, silent, failure_type="translation_x", keyframe=1, failed=2, subtask=2),
                     "asked_subtask") == [True]
    # Perturbed and failed at the same sub-task: there is no earlier cause to name.
    assert _verdicts(_claims(rec, silent, failure_type="translation_x", keyframe=1, failed=1, subtask=1),
                     "asked_subtask") == []


def test_unmeasured_clause_a_close_that_was_not_commanded() -> None:
    rec = _recording()
    text = "No, the gripper closed without holding the red bar, so it failed to {}."
    # k1 commands a close, k2 (the lift) does not.
    assert _verdicts(_claims(rec, text.format("grasp the red bar"), failure_type="grasp", keyframe=1, failed=1,
                             subtask=1), "close_commanded") == [False]
    assert _verdicts(_claims(rec, text.format("lift the red bar"), failure_type="grasp", keyframe=1, failed=1,
                             subtask=2), "close_commanded") == [True]
    assert _verdicts(_claims(rec, "No, the fingers never closed on the red bar, so it failed to grasp the red bar.",
                             failure_type="grasp", keyframe=1, failed=1, subtask=1), "close_commanded") == []


def test_unmeasured_clause_approaching_and_off_its_support() -> None:
    rec = _recording()
    approaching = _claims(rec, "No, the gripper was approaching the red bar tilted, so it failed to grasp the red bar.",
                          failure_type="rotation_y", keyframe=1, failed=1, subtask=1)
    assert _verdicts(approaching, "fixture_support") == [True]
    off_support = _claims(rec, "No, the gripper let go of the red bar once it was off its support, so it failed to "
                               "lift the red bar.", failure_type="slip", keyframe=2, failed=2, subtask=2,
                          params='{"object": "red_bar"}')
    assert _verdicts(off_support, "fixture_support") == [False]  # a movable bar does rest on a support


def test_unmeasured_clause_although_only_when_an_earlier_subtask_measured_it() -> None:
    rec = _recording()  # the bar is never lifted: no sub-task measured the lift true
    claims = _claims(rec, "No, the red bar was only 0.0 cm above where it started, although an earlier sub-task had "
                          "achieved it, so it failed to lift the red bar.", failure_type="slip", keyframe=2, failed=2,
                     subtask=2)
    assert _verdicts(claims, "although_clause") == [True]


def test_offset_claim_a_realised_head_needs_a_shown_offset() -> None:
    realised = ("No, the gripper ended up {} forward (away from the robot) of where it should have been: the red bar "
                "was only 0.0 cm above where it started, so it failed to grasp the red bar.")
    commanded = ("No, the gripper's target was shifted 5 cm forward (away from the robot) along x, and the red bar "
                 "was only 0.0 cm above where it started, so it failed to grasp the red bar.")
    short = _recording(reached_offset=(0.004, 0.0, 0.0))  # stopped 4 mm off: the offset does not show
    sideways = _recording(reached_offset=(0.015, 0.03, 0.0))  # x moved, but y moved more
    shown = _recording(reached_offset=(0.045, 0.005, 0.0))
    kw: dict[str, Any] = {"failure_type": "translation_x", "keyframe": 1, "failed": 1, "subtask": 1}
    assert _verdicts(_claims(short, realised.format("4 mm"), **kw), "translation_head") == [True]
    assert _verdicts(_claims(sideways, realised.format("1.5 cm"), **kw), "translation_head") == [True]
    assert _verdicts(_claims(shown, realised.format("4.5 cm"), **kw), "translation_head") == [False]
    assert _verdicts(_claims(short, commanded, **kw), "translation_head") == [False]


def test_angle_claim_skips_the_measured_tilt_of_the_outcome() -> None:
    """An outcome's own angle ("tilted 90 degrees from its axis") comes first but is not the gripper's turn."""
    rec = _recording(turn=("y", math.radians(53)))
    text = ("No, it failed to lift the red bar: the red peg lay across the white socket, tilted 90 degrees from its "
            "axis, not inserted, because when the robot was to grasp the red bar, the gripper was pitched {} "
            "degrees clockwise.")
    assert _verdicts(_claims(rec, text.format(53), failure_type="rotation_y", keyframe=1, failed=1, subtask=1),
                     "stated_angle") == [False]
    assert _verdicts(_claims(rec, text.format(80), failure_type="rotation_y", keyframe=1, failed=1, subtask=1),
                     "stated_angle") == [True]
    assert _verdicts(_claims(rec, "No, the gripper's pitch was off by 53 degrees.", failure_type="rotation_y",
                             keyframe=1, failed=1, subtask=1), "stated_angle") == [False]


@pytest.mark.parametrize("ftype", ["translation_x", "translation_y", "translation_z"])
def test_offset_claim_knows_every_commanded_paraphrase(ftype: str) -> None:
    """Each packaged "commanded" answer reads as commanded (never blamed on the realised offset); no
    descriptive one does."""
    from failgen_core.qa.templates import load_templates

    variants = load_templates().failures[ftype]
    slots = {"distance": "5 cm", "direction": "up", "outcome": "the red bar was only 0.0 cm above where it started",
             "subtask_text": "grasp the red bar", "object": "red bar", "axis": ftype[-1]}
    short = _recording(reached_offset=(0.0, 0.0, 0.004))
    kw: dict[str, Any] = {"failure_type": ftype, "keyframe": 1, "failed": 1, "subtask": 1}
    for template in variants.commanded:
        assert _verdicts(_claims(short, template.format_map(slots), **kw), "translation_head") == [False], template
    for template in variants.all_descriptive():
        assert _verdicts(_claims(short, template.format_map(slots), **kw), "translation_head") == [True], template
