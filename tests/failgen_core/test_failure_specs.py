"""One failure-type spec per type: one phrase table, one mode map, no unfilled answer slot."""

from __future__ import annotations

import re
import string
from pathlib import Path

import pytest

from annotations.checks import type_mismatch
from evaluation.answers import answer_parser, template_answer
from evaluation.items import EvalItem
from evaluation.metrics import score_items
from evaluation.parsing import parse_failure_type
from failgen_core.dataset.vocabulary import (
    FAILURE_MODES,
    FAILURE_TYPES,
    NOMINAL,
    UNKNOWN,
    named_failure_types,
)
from failgen_core.failures.spec import REGISTRY
from failgen_core.importers.model import classify_answer
from failgen_core.importers.model import failure_mode_of as importer_mode_of
from failgen_core.qa import TERSE_ONLY_TEMPLATES_PATH
from failgen_core.qa.templates import PLACEHOLDERS, AnswerContext, load_templates, neutral_values
from store.effective import failure_mode_of as store_mode_of

# AHA's failure explanations (the FailGen templates of the AHA paper), one or more per type.
AHA_SENTENCES: dict[str, tuple[str, ...]] = {
    "grasp": ("The robot gripper fails to close the gripper to grasp the object.",),
    "slip": ("The robot gripper fails to hold the object, the object slips out of the gripper.",),
    "translation_x": ("The robot gripper is moving in the wrong direction along the x axis.",
                      "The robot gripper moved too far along the x-axis."),
    "translation_y": ("The robot gripper is moving in the wrong direction along the y axis.",
                      "The robot gripper moved too far along the y-axis."),
    "translation_z": ("The robot gripper is moving in the wrong direction along the z axis.",
                      "The robot gripper moved too far along the z-axis."),
    "rotation_x": ("The robot gripper rotates in the wrong direction about the x axis.",
                   "The robot gripper rotated in the wrong direction about the x-axis (roll)."),
    "rotation_y": ("The robot gripper rotates in the wrong direction about the y axis.",
                   "The robot gripper rotated in the wrong direction about the y-axis (pitch)."),
    "rotation_z": ("The robot gripper rotates in the wrong direction about the z axis.",
                   "The robot gripper rotated in the wrong direction about the z-axis (yaw)."),
    "no_rotation": ("There is no rotation for the robot gripper.",),
    "wrong_sequence": ("The robot did not perform the right action sequence.",
                       "The robot gripper is not following the right action sequence.",
                       "This is not the right action sequence for the task."),
    "wrong_object": ("The robot gripper grasped the wrong object.",),
}


def test_aha_sentences_cover_every_type() -> None:
    assert set(AHA_SENTENCES) == set(FAILURE_TYPES) and len(FAILURE_TYPES) == 11


@pytest.mark.parametrize("ftype", sorted(AHA_SENTENCES))
def test_aha_sentences_parse_to_their_type_in_import_check_and_eval(ftype: str) -> None:
    parser = answer_parser(load_templates())
    for sentence in AHA_SENTENCES[ftype]:
        answer = f"No, {sentence[0].lower()}{sentence[1:]}"
        # import: the label and the one type the answer names
        assert classify_answer(answer)[:2] == ("no", ftype), answer
        # check: names its own type and no other; flagged against every other type
        assert named_failure_types(sentence, mask_subtasks=True) == {ftype}, sentence
        assert type_mismatch(sentence, ftype) is None
        assert all(type_mismatch(sentence, other) for other in FAILURE_TYPES if other != ftype), sentence
        # eval: with the dataset's templates and with the phrases alone
        assert parser.failure_type(answer) == ftype, answer
        assert parse_failure_type(answer) == ftype, answer


@pytest.mark.parametrize(("text", "expected"), [
    ("No, the gripper went too far to the left.", "translation_y"),
    ("No, the robot rolled the mug off the table.", None),
    ("No, the gripper never closed on the cube.", "grasp"),
    ("No, the robot failed to let go of the cube.", None),  # a sub-task clause, masked
])
def test_check_import_and_eval_read_the_same_type(text: str, expected: str | None) -> None:
    named = named_failure_types(text, mask_subtasks=True)
    assert named == ({expected} if expected else set()), text
    assert classify_answer(text)[1] == (expected or UNKNOWN)
    assert parse_failure_type(text) == expected


def test_one_mode_map_for_store_importers_and_vocabulary() -> None:
    for ftype in (*FAILURE_TYPES, NOMINAL, UNKNOWN, "not_a_type", None):
        assert store_mode_of(ftype) == importer_mode_of(ftype)
    assert store_mode_of is importer_mode_of
    assert FAILURE_MODES == {name: spec.mode for name, spec in REGISTRY.items()}
    assert store_mode_of(NOMINAL) == NOMINAL and store_mode_of(UNKNOWN) == UNKNOWN
    assert store_mode_of("not_a_type") is None


# ------------------------------------------------------------------------ no unfilled slot
_SUBTASKS = ["pick up the red block", "open the drawer", "lift the mug"]
# Names a leaked placeholder would show as ("outcome", "fail_after" or "fail after"); single words
# such as "object" or "axis" are also ordinary words of the answers.
_PLACEHOLDER_WORDS = {"outcome"} | {form for names in PLACEHOLDERS.values() for name in names if "_" in name
                                    for form in (name, name.replace("_", " "))}


def _unfilled(text: str) -> list[str]:
    problems = [f"brace in {text!r}"] if re.search(r"[{}]", text) else []
    if re.search(r":\s*,|,\s*,|\s{2,}|\s[,.:]", text):
        problems.append(f"empty slot or double space in {text!r}")
    problems += [f"placeholder name {word!r} in {text!r}" for word in sorted(_PLACEHOLDER_WORDS)
                 if re.search(rf"\b{re.escape(word)}\b", text)]
    return problems


@pytest.mark.parametrize("path", [None, TERSE_ONLY_TEMPLATES_PATH])
def test_no_baseline_answer_has_an_unfilled_slot(path: Path | None) -> None:
    templates = load_templates(path)
    question = "Did the robot successfully lift the red mug? Answer yes or no."
    for predicted in ("yes", "after_failure", *FAILURE_TYPES):
        text = template_answer(templates, predicted, question)
        assert not _unfilled(text), _unfilled(text)
        assert parse_failure_type(text) in ((predicted,) if predicted in FAILURE_TYPES else (None,)) or \
            answer_parser(templates).failure_type(text) == (predicted if predicted in FAILURE_TYPES else None)


def test_every_placeholder_has_a_neutral_value() -> None:
    for key, names in PLACEHOLDERS.items():
        values = neutral_values(key)
        assert set(values) == set(names) - {"subtask_text"}, key
        for name, value in values.items():
            assert value.strip() and "{" not in value and (value != name or name == "object"), (key, name, value)


def test_every_template_and_placeholder_fills_without_a_slot() -> None:
    """Each template key, each variant, both packaged sets: every placeholder used is filled with text."""
    params = {"fail_after": 7, "delta_m": -0.05, "delta_rad": 0.7, "previous_keyframe": 0, "pair": [0, 1],
              "original": "red_block", "alternative": "blue_block", "object": "red_block"}
    for path in (None, TERSE_ONLY_TEMPLATES_PATH):
        templates = load_templates(path)
        for ftype in ("success", "after_failure", *FAILURE_TYPES):
            for measured in ({}, {"outcome": "the red block stayed on the table"}):
                ctx = AnswerContext(subtask_text=_SUBTASKS[1], object="red_block", params=params,
                                    object_descriptions={"red_block": "red block", "blue_block": "blue block"},
                                    subtask_texts=_SUBTASKS, subtask=2 if ftype == "after_failure" else 1,
                                    failed_subtask=None if ftype == "success" else 1, measured=measured)
                label = "yes" if ftype == "success" else "no"
                for variant in ("terse", "descriptive"):
                    key_type = "slip" if ftype == "after_failure" else ftype
                    text = templates.answer(label=label, failure_type=key_type, context=ctx, variant=variant)
                    used = {n for _, n, _, _ in string.Formatter().parse(templates.template(ftype, variant)) if n}
                    assert used <= PLACEHOLDERS[ftype]
                    assert not _unfilled(text), _unfilled(text)


def test_failure_type_accuracy_leaves_out_unknown_references(tmp_path: Path) -> None:
    def item(qa_id: str, failure_type: str) -> EvalItem:
        return EvalItem(qa_id=qa_id, episode_id="e" + qa_id, task="t", subtask=0, question="q", label="no",
                        failure_type=failure_type, explanation="No, it failed.", image_path=tmp_path / "g.png",
                        camera_order=(), split_part=None, names_failure=True)

    items = [item("1", "slip"), item("2", UNKNOWN), item("3", "grasp")]
    predictions = {"1": {"text": "No, the cube slipped out of the gripper."},
                   "2": {"text": "No, the cube slipped out of the gripper."},
                   "3": {"text": "No, the gripper never closed on the cube."}}
    scored = score_items(items, predictions, cosine=False)
    assert scored.scores["failure_type_acc"] == {"1": 1.0, "2": None, "3": 1.0}


def test_derived_tables_behave_as_the_tuples_and_dicts_they_replace() -> None:
    import pickle

    from failgen_core.dataset.vocabulary import STORED_MODES, STORED_TYPES

    names = tuple(REGISTRY)
    assert FAILURE_TYPES == names and hash(FAILURE_TYPES) == hash(names) and FAILURE_TYPES[:2] == names[:2]
    assert ("yes", *FAILURE_TYPES) == ("yes", *names) and FAILURE_TYPES + ("x",) == (*names, "x")
    assert pickle.loads(pickle.dumps(FAILURE_TYPES)) == names and "slip" in FAILURE_TYPES and "none" not in FAILURE_TYPES
    assert pickle.loads(pickle.dumps(FAILURE_MODES)) == dict(FAILURE_MODES) and {**FAILURE_MODES} == FAILURE_MODES
    assert STORED_TYPES == (NOMINAL, *names, UNKNOWN) and STORED_MODES[UNKNOWN] == UNKNOWN
    assert repr(FAILURE_TYPES) == repr(names)


def test_a_sweep_config_lists_each_site_the_way_its_spec_says() -> None:
    from failgen_core.failures.config import default_config, enumerate_variants
    from failgen_core.sweep import _config_of
    from failgen_core.tasks.library import get_task

    task = get_task("pick_and_lift")
    variants = enumerate_variants(default_config(task), task)
    assert {REGISTRY[v.failure_type].site for v in variants} == {"keyframes", "pairs", "alternatives"}
    rows = [{"break_rate": 1.0 if i % 2 == 0 else 0.0, "trials": 2} for i in range(len(variants))]
    config = _config_of(task, variants, rows, 0.5)
    kept = [v.key() for i, v in enumerate(variants) if i % 2 == 0]
    assert [v.key() for v in enumerate_variants(config, task)] == sorted(
        kept, key=lambda k: [e.type for e in config.failures].index(k["type"]))
    for entry in config.failures:
        site = REGISTRY[entry.type].site
        assert bool(entry.pairs) == (site == "pairs") and bool(entry.alternatives) == (site == "alternatives")
