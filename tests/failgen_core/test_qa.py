"""Tests of the QA text: questions, labels and answer templates."""

from __future__ import annotations

import hashlib
import math
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from failgen_core.qa import (
    DEFAULT_TEMPLATES_PATH,
    FAILURE_TYPES,
    PLACEHOLDERS,
    TERSE_ONLY_TEMPLATES_PATH,
    AnswerContext,
    TemplateError,
    answer_label,
    build_question,
    choose_paraphrase,
    describe_object,
    format_angle,
    format_distance,
    label_for,
    load_templates,
    placeholder_values,
)

SUBTASK_TEXTS = [
    "Reach above the red block.",
    "grasp the red block",
    "lift the red block",
    "place it in the tray",
]
DESCRIPTIONS = {"red_block": "red block", "blue_cube": "small blue cube"}

# Parameters as the generator passes them (the failure-type table of docs/ARCHITECTURE.md); the failure is at sub-task 1.
REALISTIC_PARAMS: dict[str, dict[str, Any]] = {
    "grasp": {"object": "red_block"},
    "slip": {"fail_after": 15, "object": "red_block"},
    "translation_x": {"axis": "x", "delta_m": 0.043, "object": "red_block"},
    "translation_y": {"axis": "y", "delta_m": -0.12, "object": "red_block"},
    "translation_z": {"axis": "z", "delta_m": 0.3, "object": None},
    "rotation_x": {"axis": "x", "delta_rad": 0.61},
    "rotation_y": {"axis": "y", "delta_rad": -1.2},
    "rotation_z": {"axis": "z", "delta_rad": 0.35},
    "no_rotation": {"previous_keyframe": 0},
    "wrong_sequence": {"pair": [1, 3]},
    "wrong_object": {"original": "red_block", "alternative": "blue_cube", "keyframes": [0, 1, 2]},
}

# Words the descriptive default answer must contain, proving the parameters were used.
EXPECTED_WORDS: dict[str, list[str]] = {
    "grasp": ["red block"],
    "slip": ["15 steps", "red block"],
    "translation_x": ["4.3 cm", "forward (away from the robot)", "red block"],
    "translation_y": ["12 cm", "to the right", "red block"],
    "translation_z": ["30 cm", "up"],
    "rotation_x": ["35 degrees", "counter-clockwise"],
    "rotation_y": ["69 degrees", "clockwise"],
    "rotation_z": ["20 degrees", "counter-clockwise"],
    "no_rotation": ['"reach above the red block"'],
    "wrong_sequence": ['"place it in the tray"', '"grasp the red block"'],
    "wrong_object": ["small blue cube", "red block"],
}

TEMPLATE_FILES = [DEFAULT_TEMPLATES_PATH, TERSE_ONLY_TEMPLATES_PATH]


def failure_context(failure_type: str, **overrides: Any) -> AnswerContext:
    values: dict[str, Any] = {
        "subtask_text": SUBTASK_TEXTS[1],
        "object": "red_block",
        "params": REALISTIC_PARAMS[failure_type],
        "object_descriptions": DESCRIPTIONS,
        "subtask_texts": SUBTASK_TEXTS,
        "subtask": 1,
        "failed_subtask": 1,
    }
    values.update(overrides)
    return AnswerContext(**values)


# ------------------------------------------------------------------------------- answers


def test_default_set_covers_every_failure_type() -> None:
    templates = load_templates()
    assert templates.name == "default"
    assert set(templates.failures) == set(FAILURE_TYPES) == set(REALISTIC_PARAMS)
    assert len(FAILURE_TYPES) == 11


@pytest.mark.parametrize("path", TEMPLATE_FILES, ids=lambda p: p.name)
@pytest.mark.parametrize("variant", ["terse", "descriptive"])
@pytest.mark.parametrize("failure_type", FAILURE_TYPES)
def test_every_failure_type_renders(path: Path, variant: str, failure_type: str) -> None:
    templates = load_templates(path)
    text = templates.answer(
        label="no", failure_type=failure_type, context=failure_context(failure_type), variant=variant
    )
    assert "{" not in text and "}" not in text
    assert text.startswith("No, ")
    assert answer_label(text) == "no"
    assert text.endswith(".")
    assert "_" not in text, "object names must be turned into words"


@pytest.mark.parametrize("failure_type", FAILURE_TYPES)
def test_descriptive_default_uses_the_parameters(failure_type: str) -> None:
    text = load_templates().answer(
        label="no", failure_type=failure_type, context=failure_context(failure_type)
    )
    for word in EXPECTED_WORDS[failure_type]:
        assert word in text, (word, text)
    # The failed sub-task is named as a clause: lower-case start, no inner full stop.
    assert "grasp the red block" in text or failure_type == "wrong_sequence"


def test_terse_is_shorter_than_descriptive() -> None:
    templates = load_templates()
    for failure_type in FAILURE_TYPES:
        descriptive, terse = templates.answer_pair(
            label="no", failure_type=failure_type, context=failure_context(failure_type)
        )
        assert len(terse) < len(descriptive), failure_type
        assert terse == templates.terse(
            label="no", failure_type=failure_type, context=failure_context(failure_type)
        )


def test_variants_differ_between_types() -> None:
    templates = load_templates()
    texts = {
        t: templates.answer(label="no", failure_type=t, context=failure_context(t), variant="terse")
        for t in FAILURE_TYPES
    }
    assert len(set(texts.values())) == len(FAILURE_TYPES)


@pytest.mark.parametrize("path", TEMPLATE_FILES, ids=lambda p: p.name)
def test_success_answer_parses_yes(path: Path) -> None:
    templates = load_templates(path)
    context = AnswerContext(subtask_text="Lift the red block.", subtask=0, failed_subtask=None)
    descriptive, terse = templates.answer_pair(label="yes", failure_type="none", context=context)
    assert answer_label(descriptive) == answer_label(terse) == "yes"
    if path == DEFAULT_TEMPLATES_PATH:
        options = {t.format(subtask_text="lift the red block") for t in templates.success.all_descriptive()}
        assert "Yes, the robot managed to lift the red block." in options and descriptive in options


def test_after_failure_blames_the_earlier_sub_task() -> None:
    templates = load_templates()
    context = failure_context("grasp", subtask_text=SUBTASK_TEXTS[3], subtask=3, failed_subtask=1)
    assert context.after_failure
    descriptive, terse = templates.answer_pair(label="no", failure_type="grasp", context=context)
    options = {t.format(subtask_text="place it in the tray", failed_subtask_text="grasp the red block")
               for t in templates.after_failure.all_descriptive()}
    assert "No, the robot could not place it in the tray because it had already failed to grasp the red block." in options
    assert descriptive in options
    assert answer_label(terse) == "no"
    # At the failed sub-task itself the failure type's own answer is used.
    own = templates.answer(label="no", failure_type="grasp", context=failure_context("grasp"))
    assert "never closed" in own


@pytest.mark.parametrize(
    ("axis", "delta", "direction"),
    [
        ("x", 0.05, "forward (away from the robot)"),
        ("x", -0.05, "backward (toward the robot)"),
        ("y", 0.05, "to the left"),
        ("y", -0.05, "to the right"),
        ("z", 0.05, "up"),
        ("z", -0.05, "down"),
    ],
)
def test_translation_direction_words(axis: str, delta: float, direction: str) -> None:
    context = AnswerContext(
        subtask_text="grasp it", params={"axis": axis, "delta_m": delta, "object": "red_block"}
    )
    values = placeholder_values(f"translation_{axis}", context)
    assert values["direction"] == direction
    assert values["distance"] == "5 cm"
    assert values["object"] == "red_block".replace("_", " ")


@pytest.mark.parametrize(
    ("axis", "delta", "name", "sense"),
    [
        ("x", 0.5, "roll", "counter-clockwise"),
        ("x", -0.5, "roll", "clockwise"),
        ("y", 0.5, "pitch", "counter-clockwise"),
        ("y", -0.5, "pitch", "clockwise"),
        ("z", 0.5, "yaw", "counter-clockwise"),
        ("z", -0.5, "yaw", "clockwise"),
    ],
)
def test_rotation_words(axis: str, delta: float, name: str, sense: str) -> None:
    values = placeholder_values(
        f"rotation_{axis}", AnswerContext(subtask_text="grasp it", params={"delta_rad": delta})
    )
    assert values["angle_name"] == name
    assert values["rotation_direction"] == sense
    assert values["angle"] == "29 degrees"
    assert values["axis"] == axis


@pytest.mark.parametrize(
    ("metres", "text"),
    [
        (0.0004, "less than 1 mm"),
        (0.007, "7 mm"),
        (-0.012, "1.2 cm"),
        (0.04, "4 cm"),
        (-0.045, "4.5 cm"),
        (0.12, "12 cm"),
        (0.5, "50 cm"),
        (0.9996, "1 m"),
        (1.25, "1.25 m"),
    ],
)
def test_format_distance(metres: float, text: str) -> None:
    assert format_distance(metres) == text


@pytest.mark.parametrize(
    ("radians", "text"),
    [
        (0.001, "less than 1 degree"),
        (math.radians(1.2), "1 degree"),
        (-math.pi / 2, "90 degrees"),
        (0.61, "35 degrees"),
    ],
)
def test_format_angle(radians: float, text: str) -> None:
    assert format_angle(radians) == text


def test_placeholder_values_cover_exactly_the_allowed_names() -> None:
    for failure_type in FAILURE_TYPES:
        assert (
            set(placeholder_values(failure_type, failure_context(failure_type))) == PLACEHOLDERS[failure_type]
        )
    assert set(placeholder_values("success", failure_context("grasp"))) == PLACEHOLDERS["success"]
    context = failure_context("grasp", subtask=2)
    assert set(placeholder_values("after_failure", context)) == PLACEHOLDERS["after_failure"]


def test_object_words() -> None:
    assert describe_object("red_block", DESCRIPTIONS) == "red block"
    assert describe_object("green_mug_2", DESCRIPTIONS) == "green mug 2"
    assert describe_object(None, DESCRIPTIONS) is None
    # No object anywhere: templates say "the {object}", which reads "the object".
    context = AnswerContext(subtask_text="grasp it", params={"object": None})
    assert placeholder_values("grasp", context)["object"] == "object"
    # The params object wins over the context object for grasp/slip/translation.
    context = AnswerContext(subtask_text="grasp it", object="blue_cube", params={"object": "red_block"})
    assert placeholder_values("grasp", context)["object"] == "red block"
    assert (
        placeholder_values(
            "rotation_z", AnswerContext(subtask_text="x", object="blue_cube", params={"delta_rad": 1})
        )["object"]
        == "blue cube"
    )


@pytest.mark.parametrize(
    ("failure_type", "context_changes", "message"),
    [
        ("slip", {"params": {"object": "red_block"}}, "slip: params lack 'fail_after'"),
        ("translation_x", {"params": {"axis": "y", "delta_m": 0.1}}, "contradicts"),
        ("wrong_sequence", {"params": {"pair": [1]}}, r"pair must be \[a, b\]"),
        ("wrong_sequence", {"subtask_texts": []}, "sub-task 1 has no text"),
        ("no_rotation", {"params": {"previous_keyframe": 9}}, "sub-task 9 has no text"),
    ],
)
def test_answer_errors_name_what_is_missing(failure_type: str, context_changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        load_templates().answer(
            label="no", failure_type=failure_type, context=failure_context(failure_type, **context_changes)
        )


def test_answer_argument_errors() -> None:
    templates = load_templates()
    context = failure_context("grasp")
    with pytest.raises(ValueError, match="needs a failure type"):
        templates.answer(label="no", failure_type="none", context=context)
    with pytest.raises(ValueError, match="label must be"):
        templates.answer(label="No", failure_type="grasp", context=context)
    with pytest.raises(ValueError, match="unknown answer variant"):
        templates.answer(label="no", failure_type="grasp", context=context, variant="long")


# -------------------------------------------------------------------------------- labels


@pytest.mark.parametrize(
    ("subtask", "failed", "label"),
    [(0, None, "yes"), (3, None, "yes"), (0, 1, "yes"), (1, 1, "no"), (2, 1, "no"), (0, 0, "no")],
)
def test_label_for(subtask: int, failed: int | None, label: str) -> None:
    assert label_for(subtask, failed) == label


def test_answer_label_reads_the_word_before_the_first_comma() -> None:
    assert answer_label("No, the gripper slipped, sadly.") == "no"
    assert answer_label(" Yes , fine") == "yes"
    assert answer_label("Yes") == "yes"
    assert answer_label("Yes.") == "yes."


# ------------------------------------------------------------------------ broken YAML files


def write_variant(tmp_path: Path, change) -> Path:
    """Copy default.yaml with one change applied to its parsed content."""
    data = yaml.safe_load(DEFAULT_TEMPLATES_PATH.read_text())
    change(data)
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_missing_key_names_file_and_key(tmp_path: Path) -> None:
    path = write_variant(tmp_path, lambda d: d["failures"]["slip"].pop("terse"))
    with pytest.raises(TemplateError, match=re.escape(f"{path}: failures.slip.terse: missing key")):
        load_templates(path)


def test_missing_failure_type(tmp_path: Path) -> None:
    path = write_variant(tmp_path, lambda d: d["failures"].pop("wrong_object"))
    with pytest.raises(TemplateError, match=r"mine\.yaml: failures\.wrong_object: missing key"):
        load_templates(path)


def test_unknown_failure_type(tmp_path: Path) -> None:
    path = write_variant(tmp_path, lambda d: d["failures"].update(graps=d["failures"]["grasp"]))
    with pytest.raises(
        TemplateError, match=r"failures\.graps: unknown failure type \(expected one of: grasp, slip"
    ):
        load_templates(path)


def test_unknown_variant_key(tmp_path: Path) -> None:
    path = write_variant(tmp_path, lambda d: d["success"].update(verbose="Yes, ok."))
    with pytest.raises(
        TemplateError, match=r"success\.verbose: unknown key \(expected: terse, descriptive\)"
    ):
        load_templates(path)


def test_unknown_placeholder_names_file_key_and_allowed(tmp_path: Path) -> None:
    def change(d: dict) -> None:
        d["failures"]["grasp"]["descriptive"] = "No, the gripper missed the {colour} {object}."

    path = write_variant(tmp_path, change)
    with pytest.raises(TemplateError) as info:
        load_templates(path)
    message = str(info.value)
    assert str(path) in message
    assert "failures.grasp.descriptive" in message
    assert "{colour}" in message
    assert "object, outcome, subtask_text" in message


def test_placeholder_of_another_type_is_refused(tmp_path: Path) -> None:
    def change(d: dict) -> None:
        d["failures"]["grasp"]["terse"] = "No, it was off by {distance}."

    with pytest.raises(TemplateError, match=r"failures\.grasp\.terse: unknown placeholder \{distance\}"):
        load_templates(write_variant(tmp_path, change))


def test_wrong_type_names_key_and_expectation(tmp_path: Path) -> None:
    def change(d: dict) -> None:
        d["failures"]["rotation_y"]["terse"] = 5

    with pytest.raises(
        TemplateError, match=r"mine\.yaml: failures\.rotation_y\.terse: expected a string, got int 5"
    ):
        load_templates(write_variant(tmp_path, change))


def test_wrong_type_for_a_section(tmp_path: Path) -> None:
    path = write_variant(tmp_path, lambda d: d.update(success="Yes, fine."))
    with pytest.raises(TemplateError, match=r"success: expected a mapping, got str"):
        load_templates(path)


@pytest.mark.parametrize(
    ("key", "text", "message"),
    [
        ("success", "Yes.", 'must start with "Yes,"'),
        ("failure", "The gripper missed.", 'must start with "No,"'),
        ("failure", "{object}, no.", 'must start with "No,"'),
        ("failure", "No {object}, missed.", 'must start with "No,"'),
        ("failure", "No, the {object:>10} moved.", "format spec"),
        ("failure", "No, the {object!r} moved.", "format spec"),
        ("failure", "No, the {object moved.", "bad placeholder syntax"),
        ("failure", "No, the {0} moved.", "plain name"),
        ("failure", "No, the {object.name} moved.", "plain name"),
    ],
)
def test_bad_template_text(tmp_path: Path, key: str, text: str, message: str) -> None:
    def change(d: dict) -> None:
        if key == "success":
            d["success"]["terse"] = text
        else:
            d["failures"]["slip"]["descriptive"] = text

    with pytest.raises(TemplateError, match=re.escape(message)):
        load_templates(write_variant(tmp_path, change))


def test_plain_yes_is_a_valid_success_answer(tmp_path: Path) -> None:
    path = write_variant(tmp_path, lambda d: d["success"].update(terse="Yes"))
    assert load_templates(path).success.terse == "Yes"


def test_invalid_yaml_and_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nsuccess: [unclosed\n")
    with pytest.raises(TemplateError, match=r"broken\.yaml: invalid YAML at line \d+"):
        load_templates(path)
    with pytest.raises(TemplateError, match=r"nothing\.yaml: cannot read"):
        load_templates(tmp_path / "nothing.yaml")
    path.write_text("- just\n- a list\n")
    with pytest.raises(TemplateError, match=r"broken\.yaml: <top level>: expected a mapping"):
        load_templates(path)


def test_user_set_loads_without_code_change(tmp_path: Path) -> None:
    def change(d: dict) -> None:
        d["name"] = "lab"
        d["failures"]["slip"]["descriptive"] = "No, it dropped the {object} after {fail_after} steps."

    templates = load_templates(write_variant(tmp_path, change))
    text = templates.answer(label="no", failure_type="slip", context=failure_context("slip"))
    assert (templates.name, text) == ("lab", "No, it dropped the red block after 15 steps.")
    assert load_templates(TERSE_ONLY_TEMPLATES_PATH).name == "terse_only"


# ------------------------------------------------------------------------------ questions


def test_question_describes_the_rows_in_camera_order() -> None:
    for order in (["front", "overhead", "wrist"], ["wrist", "front", "overhead"]):
        question = build_question(["lift the block"], seed=0, subtask=0, camera_order=order, num_frames=4)
        assert f"from top to bottom: {', '.join(order)}." in question
        positions = [question.index(name) for name in order]
        assert positions == sorted(positions)


def test_question_single_camera_and_underscores() -> None:
    question = build_question(
        ["lift the block"], seed=0, subtask=0, camera_order=["left_shoulder"], num_frames=3
    )
    assert "one row, showing the left shoulder camera" in question


def test_question_describes_columns_and_white_cells() -> None:
    question = build_question(["Lift the block."], seed=0, subtask=1, camera_order=["front"], num_frames=5)
    assert "5 columns" in question
    assert "numbered 0 to 4" in question
    assert "frame 0 is the scene before the robot moved" in question
    assert "frame n is the scene after the robot's n-th sub-task" in question
    assert (
        "Frames 0 to 2 have been observed; the white columns (frames 3 to 4) are not observed yet."
        in question
    )
    assert "sub-task 2 of 4, whose result is frame 2" in question
    assert question.endswith(
        "Did the robot successfully lift the block? Answer yes or no, and if not, explain why."
    )
    assert not question.startswith("<image>")


def test_question_white_cell_sentence_by_position() -> None:
    def q(subtask: int) -> str:
        return build_question(["lift it"], seed=0, subtask=subtask, camera_order=["front"], num_frames=4)

    assert "Frames 0 and 1 have been observed; the white columns (frames 2 to 3)" in q(0)
    assert "the white column (frame 3) is not observed yet" in q(1)
    assert "All frames, 0 to 3, have been observed." in q(2)
    assert "white" not in q(2)


def test_paraphrase_choice_is_deterministic_and_uses_them_all() -> None:
    paraphrases = ["lift the red block", "raise the red block", "pick the red block up"]
    chosen = {choose_paraphrase(paraphrases, seed=s, subtask=1) for s in range(40)}
    assert chosen == set(paraphrases)
    for seed in range(10):
        question = build_question(paraphrases, seed=seed, subtask=1, camera_order=["front"], num_frames=3)
        assert question == build_question(
            paraphrases, seed=seed, subtask=1, camera_order=["front"], num_frames=3
        )
        assert f"successfully {choose_paraphrase(paraphrases, seed=seed, subtask=1)}?" in question


def test_paraphrase_choice_is_stable_across_processes() -> None:
    # A digest, not hash(): pin the formula so a change of choice shows up as a failing test.
    paraphrases = ["a", "b", "c", "d", "e"]
    for seed, subtask in ((0, 0), (7, 2), (12345, 5)):
        digest = hashlib.sha256(f"subtask-paraphrase:{seed}:{subtask}".encode()).digest()
        expected = paraphrases[int.from_bytes(digest[:8], "big") % 5]
        assert choose_paraphrase(paraphrases, seed=seed, subtask=subtask) == expected


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"subtask": 2, "num_frames": 3}, "subtask must be in 0..1"),
        ({"subtask": 0, "num_frames": 1}, "num_frames must be >= 2"),
        ({"camera_order": []}, "camera_order must be"),
        ({"camera_order": "front"}, "camera_order must be"),
        ({"paraphrases": []}, "no paraphrases"),
        ({"paraphrases": "lift"}, "got the string"),
    ],
)
def test_question_argument_errors(kwargs: dict, message: str) -> None:
    args: dict[str, Any] = {"seed": 0, "subtask": 0, "camera_order": ["front"], "num_frames": 3}
    paraphrases = kwargs.pop("paraphrases", ["lift it"])
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        build_question(paraphrases, **args)
