"""The OpenAI-compatible VLM predictor and the LLM judge, against a stub server on 127.0.0.1."""

from __future__ import annotations

import base64
from pathlib import Path

from evaluation.http import HttpSettings
from evaluation.items import SplitPart, load_items
from evaluation.metrics.judge import LLMJudge, parse_verdict
from evaluation.pipeline import evaluate_run
from evaluation.predictors.openai_http import OpenAIPredictor
from store import Store
from tests.evaluation.stub_server import stub_server


def _key(question: str, image_b64: str) -> str:
    return question + "|" + image_b64


def test_openai_predictor_retries_bounds_and_reports(eval_store: Store) -> None:
    items = load_items(eval_store, SplitPart("ev", "test"))[:12]
    keys = {it.qa_id: _key(it.question.removeprefix("<image>\n"), base64.b64encode(it.image_path.read_bytes()).decode())
            for it in items}
    labels = {keys[it.qa_id]: it.label for it in items}  # same question and grid -> same label (colours)
    bad = keys[items[5].qa_id]
    attempts: dict[str, int] = {}

    def reply(payload: dict, number: int) -> tuple[int, str]:
        content = payload["messages"][1]["content"]
        image = content[0]["image_url"]["url"]
        assert image.startswith("data:image/png;base64,")
        data = image.split(",", 1)[1]
        assert base64.b64decode(data)[:4] == b"\x89PNG"
        key = _key(content[1]["text"], data)
        attempts[key] = attempts.get(key, 0) + 1
        if key == bad:
            return 400, "bad request"
        if attempts[key] == 1 and len(attempts) % 2 == 0:
            return 503, "busy"  # retried
        return 200, "No, the cube slipped out of the gripper." if labels[key] == "no" else "Yes, it worked."

    with stub_server(reply, delay_s=0.02) as (url, state):
        pred = OpenAIPredictor(url, concurrency=3, backoff_s=0.01, timeout_s=5)
        outcome = pred.predict(items)
    assert state.max_in_flight <= 3 and any(v > 1 for v in attempts.values())
    failing = [it.qa_id for it in items if keys[it.qa_id] == bad]
    assert len(outcome.predictions) == len(items) - len(failing)
    assert len(outcome.problems) == len(failing) and all("HTTP 400" in p for p in outcome.problems)
    by_id = {p.qa_id: p for p in outcome.predictions}
    for it in items:
        if it.qa_id not in failing:
            assert by_id[it.qa_id].label == it.label
            assert by_id[it.qa_id].failure_type == ("slip" if it.label == "no" else None)


def test_openai_predictor_gives_up_on_dead_endpoint(eval_store: Store) -> None:
    items = load_items(eval_store, SplitPart("ev", "test"))[:2]
    with stub_server(lambda p, n: (500, "down")) as (url, state):
        outcome = OpenAIPredictor(url, concurrency=1, retries=2, backoff_s=0.0).predict(items)
    assert not outcome.predictions and len(state.requests) == 6
    assert "failed after 3 attempts" in outcome.problems[0]


def test_verdict_parsing() -> None:
    assert parse_verdict("CORRECT") == 1.0 and parse_verdict("Partially correct.") == 0.5
    assert parse_verdict("incorrect: wrong reason") == 0.0 and parse_verdict("I cannot say") is None


def test_judge_cache_and_unparseable(eval_store: Store, tmp_path: Path) -> None:
    run = eval_store.create_prediction_run("j", predictor="test")
    items = load_items(eval_store, SplitPart("ev", "test"))
    from store.predictions import PredictionRecord

    eval_store.add_predictions(run.run_id, [PredictionRecord(it.qa_id, f"{it.label.capitalize()}, x.", it.label)
                                            for it in items])
    verdicts = ["CORRECT", "PARTIAL", "no idea"]

    def reply(payload: dict, number: int) -> tuple[int, str]:
        assert payload["temperature"] == 0
        return 200, verdicts[number % 3]

    cache = tmp_path / "judge-cache"
    with stub_server(reply) as (url, state):
        judge = LLMJudge(url, model="stub-judge", cache_dir=cache, concurrency=2, http=HttpSettings(retries=0))
        first = evaluate_run(eval_store, "j", judge=judge, cosine=False)
        asked = len(state.requests)
        second = evaluate_run(eval_store, "j", judge=judge, cosine=False)
        assert len(state.requests) == asked  # every verdict came from the cache
    unique = len({(it.question, it.explanation, f"{it.label.capitalize()}, x.") for it in items})
    assert asked == unique and len(list(cache.glob("*.json"))) == unique
    assert first.settings["judge"]["unparseable"] == second.settings["judge"]["unparseable"] > 0
    assert second.settings["judge"]["cache_hits"] == len(items)
    overall = first.summary()["overall"]
    assert 0.0 < overall["judge"] < 1.0
    # a different judge model is a different cache key
    with stub_server(reply) as (url2, state2):
        evaluate_run(eval_store, "j", judge=LLMJudge(url2, model="other", cache_dir=cache), cosine=False)
        assert len(state2.requests) == unique
