"""Every paraphrase a seed can pick parses back to its failure type (eval, check and import)."""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from pathlib import Path

import pytest

from annotations.checks import type_mismatch
from evaluation.answers import answer_parser, failure_sentences
from evaluation.parsing import parse_failure_type
from failgen_core.dataset.vocabulary import FAILURE_TYPES, named_failure_types
from failgen_core.importers.model import classify_answer
from failgen_core.qa import TERSE_ONLY_TEMPLATES_PATH
from failgen_core.qa.templates import load_templates

# Sub-task clauses, some holding failure words that the parsers must mask ("let go", "turn", "rotate").
SUBTASKS = ("pick up the red block", "let go of the cube", "turn the knob", "rotate the handle",
            "put the bar in the open drawer", "insert the red peg into the socket")
# Measured outcomes of the shape the outcome code writes; none names a failure type.
PLAIN_OUTCOMES = (
    "the red block ended 4.5 cm from the centre of the tray, not on it",
    "the peg lay across the socket, tilted 40 degrees from its axis, not inserted",
    "the drawer opened only 2.0 cm (it needed 10 cm)",
    "the gripper was turned 40 degrees from the orientation it needed",
    "the red block was only 3 mm above where it started",
)
# Measured outcomes whose words name another type: the templates' own wording must still decide.
NAMING_OUTCOMES = (
    "the cube fell over",  # slip's words
    "the gripper's fingers stayed open",  # grasp's words
    "the gripper ended 3.0 cm to the left of its target",  # translation_y's words
    "the gripper held the blue block instead of the red block",
    "the gripper still held the cube after opening",
)
_DIRECTIONS = {"x": ("forward (away from the robot)", "backward (toward the robot)"),
               "y": ("to the left", "to the right"), "z": ("up", "down")}
_ANGLE_NAMES = {"x": "roll", "y": "pitch", "z": "yaw"}


def _slots(failure_type: str, outcomes: tuple[str, ...]) -> Iterator[dict[str, str]]:
    """Hand-built slot values of one type's answers (both signs of each axis type)."""
    for subtask, outcome in itertools.product(SUBTASKS, outcomes):
        base = {"subtask_text": subtask, "outcome": outcome, "object": "red block",
                "failed_subtask_text": "open the drawer", "cause_subtask_text": "pick up the red block"}
        if failure_type.startswith("translation_"):
            axis = failure_type[-1]
            for direction in _DIRECTIONS[axis]:
                for distance in ("4.5 cm", "7 mm", "12 cm"):
                    yield {**base, "axis": axis, "distance": distance, "direction": direction}
        elif failure_type.startswith("rotation_"):
            axis = failure_type[-1]
            for direction in ("clockwise", "counter-clockwise"):
                yield {**base, "axis": axis, "angle_name": _ANGLE_NAMES[axis], "angle": "35 degrees",
                       "rotation_direction": direction}
        else:
            yield {**base, "fail_after": "7", "fail_after_steps": "7 steps", "previous_keyframe": "0",
                   "previous_subtask": "move above the cube", "first_subtask": "open the drawer",
                   "second_subtask": "put the cube in the drawer", "original": "red block",
                   "alternative": "blue block"}


def _answers(path: Path | None, failure_type: str, outcomes: tuple[str, ...]) -> Iterator[tuple[str, str]]:
    for template in failure_sentences(load_templates(path), failure_type):
        for slots in _slots(failure_type, outcomes):
            yield template, template.format_map(slots)


def test_every_sentence_kind_is_rendered() -> None:
    """The default set has several paraphrases, commanded answers and cause clauses: all are in the parser."""
    templates = load_templates()
    for ftype in FAILURE_TYPES:
        variants = templates.variants(ftype)
        assert variants is not None
        sentences = failure_sentences(templates, ftype)
        assert len(variants.all_descriptive()) >= 2
        assert set(variants.all_descriptive()) | set(variants.commanded) | {variants.terse} <= set(sentences)
        if variants.cause:
            spliced = {answer.replace("{cause}", variants.cause) for answer in templates.earlier_cause}
            assert len(spliced) >= 2 and spliced <= set(sentences)


def test_outcome_fixtures_name_what_they_claim() -> None:
    assert all(not named_failure_types(o, mask_subtasks=True) for o in PLAIN_OUTCOMES)
    assert all(named_failure_types(o, mask_subtasks=True) for o in NAMING_OUTCOMES[:3])


@pytest.mark.parametrize("path", [None, TERSE_ONLY_TEMPLATES_PATH], ids=["default", "terse_only"])
@pytest.mark.parametrize("ftype", list(FAILURE_TYPES))
def test_the_dataset_parser_reads_every_paraphrase(path: Path | None, ftype: str) -> None:
    """With the dataset's templates, whatever words fill the slots."""
    parser = answer_parser(load_templates(path))
    wrong = [(got, text) for _, text in _answers(path, ftype, PLAIN_OUTCOMES + NAMING_OUTCOMES)
             if (got := parser.failure_type(text)) != ftype]
    assert not wrong, wrong[:3]


@pytest.mark.parametrize("path", [None, TERSE_ONLY_TEMPLATES_PATH], ids=["default", "terse_only"])
@pytest.mark.parametrize("ftype", list(FAILURE_TYPES))
def test_the_phrase_table_reads_every_paraphrase(path: Path | None, ftype: str) -> None:
    """Without templates (eval's fallback, ``failatlas check``, the importers), when the outcome names no type."""
    wrong = []
    for template, text in _answers(path, ftype, PLAIN_OUTCOMES):
        if parse_failure_type(text) != ftype or classify_answer(text)[:2] != ("no", ftype):
            wrong.append((template, text, parse_failure_type(text)))
        if type_mismatch(text, ftype, SUBTASKS) is not None:
            wrong.append((template, text, type_mismatch(text, ftype, SUBTASKS)))
    assert not wrong, wrong[:3]


@pytest.mark.parametrize("ftype", list(FAILURE_TYPES))
def test_check_accepts_every_paraphrase_whatever_the_outcome_names(ftype: str) -> None:
    """An outcome naming another type adds a name; the answer still names its own, so check finds no mismatch."""
    wrong = [text for _, text in _answers(None, ftype, NAMING_OUTCOMES) if type_mismatch(text, ftype, SUBTASKS)]
    assert not wrong, wrong[:3]
