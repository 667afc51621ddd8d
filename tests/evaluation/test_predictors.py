"""Predictors over a real store: JSONL import (bad lines reported), the CPU baseline, the CLI verbs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from evaluation.items import EvaluationError, SplitPart, load_items
from evaluation.pipeline import evaluate_run, predict_run, train_predict_eval
from evaluation.predictors.baseline import BaselineSettings, train_baseline
from evaluation.predictors.jsonl import JsonlPredictor, normalise_id
from store import Store


def test_id_normalisation() -> None:
    known = {"00aa11bb22cc33dd", "5", "0"}
    assert normalise_id("00aa11bb22cc33dd", known=known) == "00aa11bb22cc33dd"
    assert normalise_id(5, known=known) == "5" and normalise_id("5", known=known) == "5"
    assert normalise_id(" 0 ", known=known) == "0" and normalise_id(5.0, known=known) == "5"
    # An integer is the id it spells, never a position in some order.
    assert normalise_id(1, known=known) is None and normalise_id(2, known=known) is None
    assert normalise_id(True, known=known) is None and normalise_id(5.5, known=known) is None
    assert normalise_id("zz", known=known) is None and normalise_id(None, known=known) is None


def test_bad_jsonl_reported_with_line_numbers_rest_imported(eval_store: Store, tmp_path: Path) -> None:
    items = load_items(eval_store, SplitPart("ev", "test"))
    ids = sorted(it.qa_id for it in items)
    lines = [
        json.dumps({"question_id": ids[0], "text": "Yes, ok."}),         # 1: model_vqa id
        json.dumps({"question_id": ids[1], "text": "No, the cube slipped."}),  # 2
        "{not json",                                                     # 3: malformed
        json.dumps({"qa_id": ids[2], "answer": "No, wrong order."}),     # 4: our format
        json.dumps({"question_id": 10_000, "text": "Yes"}),              # 5: unknown id
        json.dumps({"question_id": ids[1], "text": "Yes, again"}),       # 6: duplicate
        "",
        json.dumps({"question_id": ids[3]}),                             # 8: no text
        json.dumps([1, 2]),                                              # 9: not an object
        json.dumps({"question_id": 1, "text": "Yes"}),                   # 10: a position is no id
    ]
    path = tmp_path / "answers.jsonl"
    path.write_text("\n".join(lines) + "\n")
    outcome = JsonlPredictor(path).predict(items)
    got = {p.qa_id: p for p in outcome.predictions}
    assert set(got) == {ids[0], ids[1], ids[2]}
    assert got[ids[1]].text == "No, the cube slipped." and got[ids[1]].failure_type == "slip"
    assert got[ids[2]].failure_type == "wrong_sequence" and got[ids[0]].label == "yes"
    text = "\n".join(outcome.problems)
    assert "answers.jsonl:3: malformed JSON" in text
    assert "answers.jsonl:5: unknown id 10000" in text and "answers.jsonl:10: unknown id 1 " in text
    assert "answers.jsonl:6: duplicate answer" in text and "first at line 2" in text
    assert "answers.jsonl:8: no answer text" in text and "answers.jsonl:9: expected a JSON object" in text
    assert f"{len(ids) - 3} QA pair(s) of the part got no answer" in text
    assert outcome.counts == {"lines": 9, "imported": 3, "malformed": 3, "unknown": 2, "duplicate": 1,
                              "missing": len(ids) - 3}
    # Through the pipeline: stored, then evaluated over the whole part (missing items score 0).
    result = predict_run(eval_store, predictor=f"jsonl:{path}", split=SplitPart("ev", "test"), name="file")
    assert result.stored == 3 and result.run.settings["counts"]["malformed"] == 3
    ev = evaluate_run(eval_store, "file", cosine=False)
    assert ev.n == len(ids) and ev.missing == len(ids) - 3


def test_a_file_whose_ids_match_no_item_is_refused_naming_its_lines(eval_store: Store, tmp_path: Path) -> None:
    items = load_items(eval_store, SplitPart("ev", "test"))
    path = tmp_path / "positions.jsonl"  # model_vqa output of an export that numbered its questions 0, 1, ...
    path.write_text("".join(json.dumps({"question_id": i, "text": "Yes."}) + "\n" for i in range(len(items))))
    with pytest.raises(EvaluationError) as info:
        JsonlPredictor(path).predict(items)
    message = str(info.value)
    assert "positions.jsonl" in message and "line 1 id 0" in message and "line 2 id 1" in message
    assert "never as a position" in message
    junk = tmp_path / "junk.jsonl"
    junk.write_text("{not json\n[1]\n")
    with pytest.raises(EvaluationError, match="each is malformed"):
        JsonlPredictor(junk).predict(items)


def test_baseline_deterministic_and_learns(eval_store: Store, tmp_path: Path) -> None:
    train = load_items(eval_store, SplitPart("ev", "train"))
    settings = BaselineSettings(epochs=8, seed=3, cell_px=16, width=8, batch_size=16, lr=1e-2)
    a = train_baseline(train, tmp_path / "a.pt", settings=settings)
    b = train_baseline(train, tmp_path / "b.pt", settings=settings)
    import torch

    sa = torch.load(a.path, weights_only=True)["state_dict"]
    sb = torch.load(b.path, weights_only=True)["state_dict"]
    assert all(torch.equal(sa[k], sb[k]) for k in sa), "same seed must give the same weights"
    c = train_baseline(train, tmp_path / "c.pt", settings=BaselineSettings(**{**settings.__dict__, "seed": 4}))
    sc = torch.load(c.path, weights_only=True)["state_dict"]
    assert not all(torch.equal(sa[k], sc[k]) for k in sa)
    assert a.train_accuracy > 0.6  # the grid colours encode the class
    result = predict_run(eval_store, predictor=f"baseline:{a.path}", split=SplitPart("ev", "test"), name="base")
    frame = eval_store.prediction_frame(result.run.run_id)
    assert len(frame) == result.stored > 0
    assert set(frame.label) <= {"yes", "no"} and frame.text.str.match(r"^(Yes|No), ").all()
    ev = evaluate_run(eval_store, "base", cosine=False).summary()
    assert ev["overall"]["binary"] > 0.6 and ev["n"] == result.stored
    assert ev["run"] == "base" and "by_failure_type" in ev


def test_train_predict_eval_pipeline(eval_store: Store, tmp_path: Path) -> None:
    result = train_predict_eval(eval_store, split="ev", train_part="train", test_part="test", epochs=2,
                                run_name="demo-baseline", checkpoint=tmp_path / "m.pt", cosine=False)
    assert result.training.path.is_file() and result.prediction.stored == result.evaluation.n
    from evaluation.report import load_metrics, write_report

    table = load_metrics(eval_store, "demo-baseline")
    assert table.scope("overall")[0]["n"] == result.evaluation.n and "binary" in table.metrics
    md, png = write_report(eval_store, "demo-baseline")
    assert md.read_text().startswith("# Evaluation of run `demo-baseline`")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_unknown_split_and_run(eval_store: Store) -> None:
    from evaluation.items import EvaluationError

    with pytest.raises(EvaluationError, match="unknown split 'nope'"):
        load_items(eval_store, SplitPart("nope", "test"))
    with pytest.raises(EvaluationError, match="no prediction run 'ghost'"):
        evaluate_run(eval_store, "ghost")
