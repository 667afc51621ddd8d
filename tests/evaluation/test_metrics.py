"""Metrics: ROUGE-L against rouge-score, AHA's composite, binary, parsing, aggregation, cosine."""

from __future__ import annotations

import random

import pytest
from rouge_score import rouge_scorer

from evaluation.answers import answer_parser, template_answer
from evaluation.metrics import aggregate, items_frame, score_items
from evaluation.metrics.cosine import cosine_similarities
from evaluation.metrics.rouge import aha_rouge_l, lcs_length, rouge_l_f1, tokenize
from evaluation.parsing import parse_failure_type, parse_label
from failgen_core.dataset.vocabulary import FAILURE_TYPES
from failgen_core.qa.templates import load_templates

PAIRS = [
    ("No, the gripper's target was shifted 4 cm along the x axis.", "No, the gripper's target was shifted 3.5 cm along the y axis."),
    ("Yes, the robot managed to pick up the red block.", "Yes, it succeeded."),
    ("No, the cube slipped out of the gripper!!", "No, the red cube SLIPPED out of the gripper, falling."),
    ("", "No, something."),
    ("No", "No, it failed."),
    ("running runs ran runner", "run running runs"),
    ("The robot's fingers closed -- then opened; ok?", "fingers closing, then opening"),
    ("Ünïcödé façade naïve café", "facade naive cafe"),
    ("a b c d e f g h i j k l m n o p q r s t u v w x y z " * 3, "z y x w v u t s r q p o n m l k j i h g f e d c b a"),
    ("No, the gripper was rolled 35 degrees counter-clockwise from the right orientation.",
     "No, the gripper's roll was off by 35 degrees."),
]


def _random_pairs(n: int) -> list[tuple[str, str]]:
    rng = random.Random(7)
    words = "the gripper robot cube red block moved slipped running runs closed closing never a of to 35 cm x".split()
    return [(" ".join(rng.choice(words) for _ in range(rng.randint(0, 40))),
             " ".join(rng.choice(words) for _ in range(rng.randint(0, 40)))) for _ in range(n)]


def test_rouge_l_equals_rouge_score_exactly() -> None:
    scorer = rouge_scorer.RougeScorer(["rougeL"], use_stemmer=True)
    templates = load_templates(None)
    tpl_pairs = [(template_answer(templates, a, "Did the robot successfully open the drawer? Answer yes or no"),
                  template_answer(templates, b, "Did the robot successfully pick up the cube? Answer yes or no"))
                 for a in FAILURE_TYPES[:6] for b in FAILURE_TYPES[5:]]
    for pred, ref in [*PAIRS, *tpl_pairs, *_random_pairs(400)]:
        assert rouge_l_f1(pred, ref) == scorer.score(ref, pred)["rougeL"].fmeasure, (pred, ref)


def test_lcs_and_tokens() -> None:
    assert lcs_length(list("abcbdab"), list("bdcaba")) == 4
    assert lcs_length([], ["a"]) == 0
    assert tokenize("Running, the ROBOT's fingers!") == ("run", "the", "robot", "s", "finger")


def test_aha_composite_and_binary_labels() -> None:
    assert aha_rouge_l("Yes, whatever", "Yes, it worked", pred_label="yes", ref_label="yes") == 1.0
    assert aha_rouge_l("Yes, x", "No, y", pred_label="yes", ref_label="no") == 0.0
    # both "no": ROUGE-L of the text after the first comma only
    assert aha_rouge_l("No, the cube slipped", "No, the cube slipped", pred_label="no", ref_label="no") == 1.0
    assert aha_rouge_l("No, cube", "No, the cube slipped", pred_label="no", ref_label="no") == pytest.approx(0.5)
    assert parse_label("Yes, it worked") == "yes" and parse_label(" NO , bad") == "no"
    assert parse_label("Yes.") is None and parse_label("Maybe, no") is None


def test_failure_type_parsing() -> None:
    templates = load_templates(None)
    parser = answer_parser(templates)
    for ftype in FAILURE_TYPES:
        text = template_answer(templates, ftype, "Did the robot successfully lift the lid? Answer yes or no")
        assert parser.failure_type(text) == ftype, (ftype, text)
        assert parser.failure_type(templates.template(ftype, "terse").format_map(
            {"object": "cube", "distance": "3 cm", "angle": "20 degrees"})) == ftype
    assert parse_failure_type("No, the cube slipped out of the gripper.") == "slip"
    assert parse_failure_type("No, the gripper's yaw was off.") == "rotation_z"
    assert parse_failure_type("No, it failed to let go of the cube.") is None  # sub-task clause masked
    assert parse_failure_type("Yes, the gripper slipped a little but worked.") is None


def test_score_and_aggregate(eval_store) -> None:
    from evaluation.items import SplitPart, load_items

    items = load_items(eval_store, SplitPart("ev", "test"))
    assert items and all(it.split_part == "test" for it in items)
    preds = {}
    for i, it in enumerate(items):
        if i % 4 == 3:
            continue  # a missing prediction scores as the empty answer
        preds[it.qa_id] = {"text": f"{it.label.capitalize()}, as given." if i % 2 == 0 else "Yes, fine."}
    scored = score_items(items, preds, cosine=False)
    assert scored.missing == len(items) - len(preds)
    b = scored.scores["binary"]
    for i, it in enumerate(items):
        expected = 0.0 if i % 4 == 3 else (1.0 if i % 2 == 0 else float(it.label == "yes"))
        assert b[it.qa_id] == expected
    ft = scored.scores["failure_type_acc"]
    assert all((ft[it.qa_id] is None) == (not it.names_failure) for it in items)
    rows = aggregate(items_frame(items, scored.scores), ["binary", "failure_type_acc"])
    overall = next(r for r in rows if r.metric == "binary" and r.scope_kind == "overall")
    assert overall.n == len(items) and overall.value == pytest.approx(sum(b.values()) / len(items))
    per_type = [r for r in rows if r.metric == "binary" and r.scope_kind == "failure_type"]
    assert sum(r.n for r in per_type) == len(items)


def test_cosine_dedupes_and_orders() -> None:
    sims = cosine_similarities(["Yes, it worked.", "No, the cube slipped.", "Yes, it worked."],
                               ["Yes, it worked.", "No, the gripper let go of the cube.", "No, it failed."])
    assert sims[0] == pytest.approx(1.0, abs=1e-5)
    assert 0.3 < sims[1] < 0.99 and sims[2] < sims[0]
    with pytest.raises(ValueError):
        cosine_similarities(["a"], [])
