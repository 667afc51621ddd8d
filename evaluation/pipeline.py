"""The evaluation workflow over a store: predict into a run, evaluate a run, or both after training.

Typical use::

    from evaluation.pipeline import predict_run, evaluate_run, train_predict_eval

    with Store.open(root / "store.duckdb") as st:
        result = train_predict_eval(st, split="demo", train_part="train", test_part="test", epochs=3,
                                    run_name="baseline-demo")
        print(result.evaluation.summary()["overall"])
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from evaluation.answers import answer_parser, dataset_templates
from evaluation.items import EvalItem, EvaluationError, SplitPart, load_items
from evaluation.metrics import (
    DECISIVE,
    METRICS,
    REFERENCES,
    aggregate,
    decisive_rows,
    items_frame,
    memo_embedder,
    reference_rows,
    score_items,
)
from evaluation.metrics.cosine import Embedder
from evaluation.metrics.judge import LLMJudge
from evaluation.predictors import make_predictor
from evaluation.predictors.baseline import BaselineSettings, TrainReport, train_baseline
from store import Store
from store.predictions import MetricRow, RunInfo

__all__ = ["EvalResult", "PredictResult", "PipelineResult", "evaluate_run", "predict_run", "train_predict_eval"]


@dataclass(frozen=True)
class PredictResult:
    """A finished predict step."""

    run: RunInfo
    stored: int  # predictions stored
    problems: list[str]  # what the predictor could not use (with locations)
    counts: dict[str, int]
    seconds: float


@dataclass(frozen=True)
class EvalResult:
    """A finished evaluation of one run."""

    run: RunInfo
    n: int  # items evaluated
    missing: int  # items without a prediction (scored as the empty answer)
    rows: list[MetricRow]  # aggregates (stored in the metric table)
    settings: dict[str, Any] = field(default_factory=dict)
    seconds: float = 0.0

    def summary(self) -> dict[str, Any]:
        """The JSON of ``failatlas eval --json``: overall, by_failure_type, by_task, by_split_part, n.

        Also ``decisive`` (the metrics on the decisive items, with their ``n``) and ``references``:
        per reference (``always_no``, ``always_yes``, ``majority``) its ``overall``, ``decisive``,
        ``by_failure_type`` and ``by_task`` on the same items (see :mod:`evaluation.metrics`).
        """
        def scope(kind: str) -> dict[str, dict[str, Any]]:
            out: dict[str, dict[str, Any]] = {}
            for r in self.rows:
                if r.scope_kind == kind:
                    out.setdefault(r.scope_value, {"n": 0})[r.metric] = r.value
                    if r.metric == "binary":
                        out[r.scope_value]["n"] = r.n
            return out

        overall = scope("overall").get("all", {"n": self.n})
        overall.pop("n", None)
        references = {
            name: {"overall": _without_n(scope(f"ref:{name}:overall").get("all", {})),
                   "decisive": scope(f"ref:{name}:{DECISIVE}").get("all", {"n": 0}),
                   "by_failure_type": scope(f"ref:{name}:failure_type"), "by_task": scope(f"ref:{name}:task")}
            for name in REFERENCES
        }
        return {
            "run": self.run.name,
            "predictor": self.run.predictor,
            "model": self.run.model,
            "n": self.n,
            "missing_predictions": self.missing,
            "overall": overall,
            "by_failure_type": scope("failure_type"),
            "by_failure_mode": scope("failure_mode"),
            "by_task": scope("task"),
            "by_split_part": scope("split_part"),
            # The same metrics on the decisive items, and for answers that look at no image.
            "decisive": scope(DECISIVE).get("all", {"n": 0}),
            "references": references,
            "settings": self.settings,
        }


def _without_n(row: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in row.items() if k != "n"}


@dataclass(frozen=True)
class PipelineResult:
    """What :func:`train_predict_eval` did."""

    training: TrainReport
    prediction: PredictResult
    evaluation: EvalResult


def predict_run(
    store: Store, *, predictor: str, split: SplitPart | None, name: str,
    options: Mapping[str, Any] | None = None, progress: bool = False, items: Sequence[EvalItem] | None = None,
) -> PredictResult:
    """Run a predictor over a split part and store its answers as run ``name``.

    Raises:
        EvaluationError: an unknown split, a bad predictor spec or an unreadable input.
    """
    start = time.perf_counter()
    if items is None:
        items = load_items(store, split)
    if not items:
        raise EvaluationError(f"no QA items in {split.name + ':' + (split.part or '*') if split else 'the store'}")
    pred = make_predictor(predictor, root=store.root, options=options)
    model, settings = pred.identity()
    outcome = pred.predict(items, progress=progress)
    settings = {**settings, "split": None if split is None else {"name": split.name, "part": split.part},
                "items": len(items), "counts": outcome.counts}
    run = store.create_prediction_run(name, predictor=predictor, model=model, settings=settings)
    stored = store.add_predictions(run.run_id, outcome.predictions)
    return PredictResult(run=run, stored=stored, problems=outcome.problems, counts=outcome.counts,
                         seconds=time.perf_counter() - start)


def _run_split(run: RunInfo) -> SplitPart | None:
    split = run.settings.get("split")
    if isinstance(split, dict) and split.get("name"):
        return SplitPart(split["name"], split.get("part"))
    return None


def evaluate_run(
    store: Store, run_name: str, *, split: SplitPart | None = None, judge: LLMJudge | None = None,
    cosine: bool = True, embedder: Embedder | None = None,
) -> EvalResult:
    """Score run ``run_name`` on a split part (default: the part it predicted), store scores and aggregates.

    Raises:
        EvaluationError: the run does not exist, or the split part has no items.
    """
    start = time.perf_counter()
    run = store.prediction_run(run_name)
    if run is None:
        known = ", ".join(r["name"] for r in store.prediction_runs()) or "none"
        raise EvaluationError(f"no prediction run {run_name!r} in {store.path} (runs: {known})")
    split = split or _run_split(run)
    items = load_items(store, split)
    frame = store.prediction_frame(run.run_id)
    predictions = {
        r.qa_id: {"text": r.text, "label": r.label, "failure_type": r.failure_type}
        for r in frame.itertuples(index=False)
    }
    if split is None:  # whole store: only the QA pairs the run answered
        items = [it for it in items if it.qa_id in predictions]
    if not items:
        raise EvaluationError(f"run {run_name!r}: no QA items to evaluate")
    parser = answer_parser(dataset_templates(store.root))
    shared = memo_embedder(embedder) if cosine else None  # the references reuse the run's embeddings
    scored = score_items(items, predictions, cosine=cosine, embedder=shared, judge=judge, parser=parser)
    store.save_prediction_scores(run.run_id, scored.scores)
    metrics = [m for m in METRICS if m in scored.scores]
    frame = items_frame(items, scored.scores)
    references, ref_settings = reference_rows(items, metrics, cosine=cosine, embedder=shared, parser=parser)
    rows = [*aggregate(frame, metrics), *decisive_rows(frame, metrics), *references]
    settings = {**scored.settings, "split": None if split is None else {"name": split.name, "part": split.part},
                "references": ref_settings}
    store.save_metrics(run.run_id, rows, settings=settings)
    return EvalResult(run=run, n=len(items), missing=scored.missing, rows=rows, settings=settings,
                      seconds=time.perf_counter() - start)


def train_predict_eval(
    store: Store, *, split: str, train_part: str = "train", test_part: str = "test", epochs: int = 3,
    run_name: str = "baseline", checkpoint: str | Path | None = None, seed: int = 0, cosine: bool = True,
    progress: bool = False,
) -> PipelineResult:
    """Train the baseline on ``split:train_part``, predict ``split:test_part`` as ``run_name``, evaluate it.

    The checkpoint goes to ``checkpoint`` (default ``<store folder>/models/<run_name>.pt``).
    """
    train_items = load_items(store, SplitPart(split, train_part))
    out = Path(checkpoint) if checkpoint else store.path.parent / "models" / f"{run_name}.pt"
    templates = dataset_templates(store.root)
    training = train_baseline(train_items, out, settings=BaselineSettings(epochs=epochs, seed=seed),
                              templates_name=templates.name, split=f"{split}:{train_part}", progress=progress)
    test = SplitPart(split, test_part)
    prediction = predict_run(store, predictor=f"baseline:{out}", split=test, name=run_name, progress=progress)
    evaluation = evaluate_run(store, run_name, split=test, cosine=cosine)
    return PipelineResult(training=training, prediction=prediction, evaluation=evaluation)
