"""Every failure answer describes the asked sub-task: measured there, or naming the earlier sub-task
where the perturbation acted; the seed picks among paraphrases with the same measured slots."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from failgen_core.dataset.vocabulary import FAILURE_TYPES
from failgen_core.outcomes import measure, realised_perturbation
from failgen_core.qa import AnswerContext, load_templates
from failgen_core.qa.labels import answer_label
from failgen_core.rotations import rotate_about
from failgen_core.sim.motion import euler_to_quat
from tests.failgen_core.test_outcomes import _pick_and_lift
from tests.failgen_core.test_qa import REALISTIC_PARAMS, failure_context

OUTCOME = "the red block ended 9 cm from the centre of the tray, not inside it"


@pytest.mark.parametrize("failure_type", list(FAILURE_TYPES))
def test_a_later_failure_names_the_earlier_cause_and_the_asked_outcome(failure_type: str) -> None:
    templates = load_templates()
    context = failure_context(failure_type, subtask_text="place it in the tray", subtask=3, failed_subtask=3,
                              measured={"keyframe": 1, "outcome": OUTCOME, "reached_offset_m": [0.05, 0.0, 0.0]})
    text, template_id = templates.answer_choice(label="no", failure_type=failure_type, context=context)
    assert template_id.startswith("earlier_cause."), template_id
    assert answer_label(text) == "no"
    assert OUTCOME in text and "place it in the tray" in text and "grasp the red block" in text, text


@pytest.mark.parametrize("failure_type", list(FAILURE_TYPES))
def test_a_failure_before_the_perturbation_says_only_what_the_frames_show(failure_type: str) -> None:
    templates = load_templates()
    context = failure_context(failure_type, measured={"keyframe": 3, "outcome": OUTCOME})
    text, template_id = templates.answer_choice(label="no", failure_type=failure_type, context=context)
    assert template_id.startswith("observed.") and OUTCOME in text


@pytest.mark.parametrize("pitch_deg", [85.0, 90.0, 95.0])
def test_the_stated_twist_is_the_measured_twist_at_the_asked_subtask(pitch_deg: float) -> None:
    """A recording whose grasp (k1) reached a pitch turned 93 degrees from an expected pitch near 90."""
    rec = _pick_and_lift()
    expected = euler_to_quat((0.0, math.radians(pitch_deg), 0.4))
    reached = rotate_about(expected, "y", math.radians(93.0))
    rec.keyframes[1].update(expected_quat=tuple(expected), reached_quat=tuple(reached), perturbed=True)
    measured = realised_perturbation(rec, "rotation_y", 1)
    measured["outcome"] = "the red bar slipped out of the gripper as it moved"
    templates = load_templates()
    at_grasp = failure_context("rotation_y", measured=measured)
    text = templates.answer(label="no", failure_type="rotation_y", context=at_grasp)
    assert re.search(r"\bpitch(?:ed| was)? 93 degrees", text), text
    later = dataclasses.replace(at_grasp, subtask=2, failed_subtask=2, subtask_text="lift the red block")
    text = templates.answer(label="no", failure_type="rotation_y", context=later)
    assert "grasp the red block" in text and "93 degrees" in text and "lift the red block" in text, text


def test_a_translation_stopped_short_is_stated_as_commanded() -> None:
    templates = load_templates()
    params = {**REALISTIC_PARAMS["translation_x"], "delta_m": 0.06}
    blocked = failure_context("translation_x", params=params,
                              measured={"keyframe": 1, "outcome": OUTCOME, "delta_m": 0.004,
                                        "reached_offset_m": [0.004, 0.0, 0.03]})
    text, template_id = templates.answer_choice(label="no", failure_type="translation_x", context=blocked)
    assert template_id.startswith("translation_x.commanded.") and "6 cm" in text and "4 mm" not in text, text
    shown = dataclasses.replace(blocked, measured={"keyframe": 1, "outcome": OUTCOME, "delta_m": 0.058,
                                                   "reached_offset_m": [0.058, 0.0, 0.002]})
    text, template_id = templates.answer_choice(label="no", failure_type="translation_x", context=shown)
    assert template_id.startswith("translation_x.descriptive.") and "5.8 cm" in text


def test_the_seed_picks_among_paraphrases_and_the_choice_is_stable() -> None:
    templates = load_templates()
    base = failure_context("rotation_z", measured={"keyframe": 1, "outcome": OUTCOME, "delta_rad": 0.7})
    ids = {templates.answer_choice(label="no", failure_type="rotation_z",
                                   context=dataclasses.replace(base, seed=s))[1] for s in range(40)}
    assert len(ids) == len(templates.failures["rotation_z"].all_descriptive()) >= 3
    again = dataclasses.replace(base, seed=7)
    assert templates.answer_choice(label="no", failure_type="rotation_z", context=again) == \
        templates.answer_choice(label="no", failure_type="rotation_z", context=again)


def test_no_packaged_answer_repeats_a_grasp_phrase_or_claims_an_unmeasured_approach() -> None:
    templates = load_templates()
    for failure_type in FAILURE_TYPES:
        for text in templates.failures[failure_type].all_descriptive():
            assert "approaching" not in text and "off its support" not in text, text
    outcome = measure(_pick_and_lift(held_after_close=None)).failure_message or ""
    context = failure_context("grasp", measured={"keyframe": 1, "outcome": outcome})
    for seed in range(10):
        text = templates.answer(label="no", failure_type="grasp", context=dataclasses.replace(context, seed=seed))
        assert len(re.findall(r"never closed|stayed open|without holding", text)) == 1, text


def test_a_close_that_was_never_commanded_is_not_called_a_close() -> None:
    rec = _pick_and_lift(held_after_close=None)
    rec.keyframes[1]["gripper_action"] = "open"  # a swapped step ran here instead
    message = measure(rec).failure_message or ""
    assert "closed" not in message and "did not hold the red bar" in message


def test_answer_context_without_seed_still_picks_deterministically() -> None:
    context = AnswerContext(subtask_text="lift the red block", subtask=0, failed_subtask=None,
                            subtask_texts=["lift the red block"])
    templates = load_templates()
    assert templates.answer(label="yes", failure_type="none", context=context) == \
        templates.answer(label="yes", failure_type="none", context=context)


@pytest.mark.parametrize("failure_type", list(FAILURE_TYPES))
def test_successive_seeds_of_one_failure_write_different_sentences(failure_type: str) -> None:
    """Seeds 0..n-1 of the same failure (same slots) use n different paraphrases; two tasks that share
    a sub-task start at different paraphrases for most body sets."""
    templates = load_templates()
    count = len(templates.failures[failure_type].all_descriptive())
    base = failure_context(failure_type, measured={"keyframe": 1, "outcome": OUTCOME})
    ids = [templates.answer_choice(label="no", failure_type=failure_type,
                                   context=dataclasses.replace(base, seed=s))[1] for s in range(count)]
    assert len(set(ids)) == count, ids
    starts = {templates.answer_choice(label="no", failure_type=failure_type, context=dataclasses.replace(
        base, seed=0, object_descriptions={f"body_{i}": "a body", "red_block": "red block"}))[1] for i in range(12)}
    assert len(starts) > 1
