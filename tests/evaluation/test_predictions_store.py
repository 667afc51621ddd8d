"""The prediction write side of the store: runs, bulk idempotent predictions, scores, metrics."""

from __future__ import annotations

import pytest

from store import Store
from store.predictions import MetricRow, PredictionError, PredictionRecord, run_id_for


def _ids(st: Store, n: int) -> list[str]:
    return [r[0] for r in st.sql(f"SELECT qa_id FROM qa ORDER BY qa_id LIMIT {n}").rows]


def test_run_create_and_idempotent_predictions(eval_store: Store) -> None:
    st = eval_store
    run = st.create_prediction_run("r1", predictor="jsonl:x.jsonl", model="m", settings={"a": 1})
    assert run.run_id == run_id_for("r1") and run.settings == {"a": 1} and run.predictor == "jsonl:x.jsonl"
    ids = _ids(st, 30)
    labels = {r[0]: r[1] for r in st.sql("SELECT qa_id, label FROM qa").rows}
    recs = [PredictionRecord(q, "Yes, fine.", "yes") for q in ids]
    assert st.add_predictions(run.run_id, recs, batch_size=7) == 30
    # Adding again (with new text for some) replaces per (run, qa_id): still 30 rows.
    assert st.add_predictions(run.run_id, [PredictionRecord(ids[0], "No, slipped.", "no", "slip")]) == 1
    frame = st.prediction_frame(run.run_id)
    assert len(frame) == 30
    first = frame[frame.qa_id == ids[0]].iloc[0]
    assert first.text == "No, slipped." and first.failure_type == "slip"
    assert bool(first.correct) == (labels[ids[0]] == "no")
    assert st.prediction_runs()[0]["predictions"] == 30
    # Recreating the run under the same name keeps its predictions (same run id).
    assert st.create_prediction_run("r1", predictor="jsonl:y.jsonl").run_id == run.run_id
    assert len(st.prediction_frame(run.run_id)) == 30


def test_bad_label_and_unknown_run(eval_store: Store) -> None:
    st = eval_store
    with pytest.raises(PredictionError, match="no prediction run"):
        st.add_predictions("nope", [PredictionRecord("a", "Yes", "yes")])
    run = st.create_prediction_run("r2", predictor="p")
    with pytest.raises(PredictionError, match="label must be"):
        st.add_predictions(run.run_id, [PredictionRecord("a", "Maybe", "maybe")])
    with pytest.raises(PredictionError, match="non-empty"):
        st.create_prediction_run(" ", predictor="p")


def test_scores_and_metrics_round_trip(eval_store: Store) -> None:
    st = eval_store
    run = st.create_prediction_run("r3", predictor="p")
    ids = _ids(st, 3)
    st.add_predictions(run.run_id, [PredictionRecord(q, "Yes, ok", "yes") for q in ids])
    st.save_prediction_scores(run.run_id, {"binary": {ids[0]: 1.0, ids[1]: 0.0, ids[2]: None}, "cosine": {ids[0]: 0.5}})
    scores = st.score_frame(run.run_id)
    assert list(scores.columns) == ["qa_id", "binary", "cosine"] and len(scores) == 2
    # binary scores drive prediction.correct
    frame = st.prediction_frame(run.run_id).set_index("qa_id")
    assert bool(frame.loc[ids[0], "correct"]) and not bool(frame.loc[ids[1], "correct"])
    per_qa = st.qa_predictions(ids[0])
    assert per_qa[0]["scores"] == {"binary": 1.0, "cosine": 0.5} and per_qa[0]["run_name"] == "r3"
    st.save_metrics(run.run_id, [MetricRow("binary", "overall", "all", 0.5, 2)], settings={"x": 1})
    st.save_metrics(run.run_id, [MetricRow("binary", "overall", "all", 0.75, 4)])  # replaces
    assert st.metrics(run.run_id) == [MetricRow("binary", "overall", "all", 0.75, 4)]
