"""Metrics of predictions against the effective labels: per item, then aggregated per scope.

Per-item metrics (names as stored in ``prediction_score``):

- ``binary``: 1 when the predicted label (AHA's rule, :func:`evaluation.parsing.parse_label`) equals
  the effective label, else 0 (no label counts as wrong).
- ``rouge_l``: AHA's composite (:func:`evaluation.metrics.rouge.aha_rouge_l`).
- ``rouge_l_plain``: ROUGE-L F1 of the full texts.
- ``cosine``: cosine similarity of MiniLM embeddings of the full texts (report it beside binary).
- ``failure_type_acc``: on the failed sub-task only (whose reference answer names the failure type):
  1 when the prediction names the same failure type, else 0; other items, and references whose
  type is ``unknown`` (imported answers naming no known type), have no value.
- ``judge``: LLM judge 1 / 0.5 / 0 (only when a judge is given); unparseable replies have no value.

An item of the evaluated set with no prediction is scored as the empty answer (0 everywhere), so
a predictor that skips items cannot gain by it; the number of such items is reported.

References (:func:`reference_rows`): every evaluation also scores, on the same items, three answers
that look at no image: always "No" (:data:`REFERENCE_ANSWERS` ``["no"]``), always "Yes"
(``["yes"]``) and the majority label of the items. A figure means something only where it beats
them. The *decisive* items (:func:`is_decisive`) are the "yes" pairs and each failure's first
failed sub-task: the pairs after an earlier failure are "no" by construction and are left out
there, so a constant "No" cannot score on them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from evaluation.items import EvalItem
from evaluation.metrics.cosine import EMBEDDER_NAME, Embedder, cosine_similarities
from evaluation.metrics.judge import JUDGE_PROMPT_VERSION, LLMJudge
from evaluation.metrics.rouge import ROUGE_SETTINGS, aha_rouge_l, rouge_l_f1
from evaluation.parsing import LABEL_RULE, AnswerParser, parse_label
from failgen_core.dataset.vocabulary import FAILURE_TYPES
from store.predictions import MetricRow

__all__ = ["METRICS", "REFERENCES", "REFERENCE_ANSWERS", "Scored", "aggregate", "decisive_rows", "is_decisive",
           "majority_label", "reference_rows", "score_items"]

METRICS = ("binary", "rouge_l", "rouge_l_plain", "cosine", "failure_type_acc", "judge")
SCOPES = ("overall", "failure_type", "failure_mode", "task", "split_part")
REFERENCES = ("always_no", "always_yes", "majority")
# The constant answers of the references: the label word, then a sentence that names no failure
# (so text metrics see an answer of the usual shape that knows nothing about the images).
REFERENCE_ANSWERS = {"no": "No, the robot did not complete the sub-task.",
                     "yes": "Yes, the robot completed the sub-task."}
DECISIVE = "decisive"  # scope kind of the decisive items (overall over them)


@dataclass(frozen=True)
class Scored:
    """Per-item scores of one run over a set of items."""

    scores: dict[str, dict[str, float | None]]  # metric -> qa_id -> value (None: not scored)
    missing: int  # items with no prediction (scored as the empty answer)
    settings: dict[str, Any] = field(default_factory=dict)  # how the metrics were computed
    judge_unparseable: int = 0  # judge replies naming no verdict


def score_items(
    items: Sequence[EvalItem],
    predictions: Mapping[str, Mapping[str, Any]],
    *,
    cosine: bool = True,
    embedder: Embedder | None = None,
    judge: LLMJudge | None = None,
    parser: AnswerParser | None = None,
) -> Scored:
    """Score predictions (qa_id -> {"text", "label", "failure_type"}) against the items' effective answers.

    ``label`` and ``failure_type`` of a prediction are re-parsed from its text when absent.
    """
    parser = parser or AnswerParser()
    texts, labels, types = [], [], []
    missing = 0
    for it in items:
        p = predictions.get(it.qa_id)
        if p is None:
            missing += 1
            p = {"text": ""}
        text = str(p.get("text") or "")
        texts.append(text)
        labels.append(p.get("label") if p.get("label") in ("yes", "no") else parse_label(text))
        types.append(p.get("failure_type") if "failure_type" in p else parser.failure_type(text))
    ids = [it.qa_id for it in items]
    scores: dict[str, dict[str, float | None]] = {
        "binary": {q: float(lab == it.label) for q, lab, it in zip(ids, labels, items, strict=True)},
        "rouge_l": {q: aha_rouge_l(t, it.explanation, pred_label=lab, ref_label=it.label)
                    for q, t, lab, it in zip(ids, texts, labels, items, strict=True)},
        "rouge_l_plain": {q: rouge_l_f1(t, it.explanation) for q, t, it in zip(ids, texts, items, strict=True)},
        # A reference whose type is unknown or none (imported answers) cannot be matched: not scored.
        "failure_type_acc": {q: (float(ft == it.failure_type) if it.names_failure and it.failure_type in FAILURE_TYPES
                                 else None) for q, ft, it in zip(ids, types, items, strict=True)},
    }
    settings: dict[str, Any] = {"label_rule": LABEL_RULE, "rouge": ROUGE_SETTINGS,
                                "failure_type_parser": "dataset templates, then keyword patterns",
                                "missing_predictions": "scored as the empty answer"}
    if cosine:
        sims = cosine_similarities(texts, [it.explanation for it in items], embedder=embedder)
        scores["cosine"] = dict(zip(ids, sims, strict=True))
        settings["embedder"] = EMBEDDER_NAME
    unparseable = 0
    if judge is not None:
        result = judge.score([it.question for it in items], [it.explanation for it in items], texts)
        scores["judge"] = dict(zip(ids, result.scores, strict=True))
        unparseable = result.unparseable
        settings["judge"] = {"url": judge.url, "model": judge.model, "prompt_version": JUDGE_PROMPT_VERSION,
                             "unparseable": result.unparseable, "cache_hits": result.cache_hits}
    return Scored(scores=scores, missing=missing, settings=settings, judge_unparseable=unparseable)


def is_decisive(item: EvalItem) -> bool:
    """A "yes" pair or a failure's first failed sub-task: not a "no" that follows an earlier failure."""
    return item.label == "yes" or item.names_failure


def majority_label(items: Sequence[EvalItem]) -> str:
    """The more frequent label of the items ("no" on a tie)."""
    yes = sum(1 for it in items if it.label == "yes")
    return "yes" if yes > len(items) - yes else "no"


class _MemoEmbedder:
    """An embedder that embeds each text once (the references share the run's reference texts)."""

    def __init__(self, inner: Embedder | None) -> None:
        from evaluation.metrics.cosine import default_embedder

        self.inner = inner or default_embedder()
        self.vectors: dict[str, Any] = {}

    def embed(self, texts: Sequence[str]) -> Any:
        import numpy as np

        new = [t for t in dict.fromkeys(texts) if t not in self.vectors]
        if new:
            self.vectors.update(zip(new, self.inner.embed(new), strict=True))
        return np.stack([self.vectors[t] for t in texts])


def memo_embedder(embedder: Embedder | None) -> Embedder:
    """``embedder`` (default: the shared one) embedding each distinct text once across calls."""
    return embedder if isinstance(embedder, _MemoEmbedder) else _MemoEmbedder(embedder)  # type: ignore[return-value]


def decisive_rows(frame: Any, metrics: Sequence[str], *, kind: str = DECISIVE) -> list[MetricRow]:
    """Means of each metric over the decisive items (scope ``kind``, value ``all``)."""
    sub = frame[frame["decisive"]]
    rows = []
    for metric in metrics:
        if metric in sub and sub[metric].count():
            rows.append(MetricRow(metric, kind, "all", float(sub[metric].mean()), int(sub[metric].count())))
    return rows


def reference_rows(
    items: Sequence[EvalItem], metrics: Sequence[str], *, cosine: bool = True, embedder: Embedder | None = None,
    parser: AnswerParser | None = None,
) -> tuple[list[MetricRow], dict[str, Any]]:
    """The references' aggregates on ``items`` and how they were made.

    Each reference answers every item with :data:`REFERENCE_ANSWERS` of its label (always "no",
    always "yes", or the items' majority label); its rows have the scope kinds of
    :func:`aggregate` and :data:`DECISIVE` prefixed with ``ref:<name>:`` (e.g.
    ``ref:always_no:failure_type``). The judge is not asked about references.

    Returns:
        The rows, and the settings to record (the answers, the majority label, the decisive rule).
    """
    majority = majority_label(items)
    labels = {"always_no": "no", "always_yes": "yes", "majority": majority}
    rows: list[MetricRow] = []
    wanted = [m for m in metrics if m != "judge"]
    for name in REFERENCES:
        answer = REFERENCE_ANSWERS[labels[name]]
        predictions = {it.qa_id: {"text": answer, "label": labels[name], "failure_type": None} for it in items}
        scored = score_items(items, predictions, cosine=cosine and "cosine" in wanted, embedder=embedder,
                             parser=parser)
        frame = items_frame(items, scored.scores)
        for r in [*aggregate(frame, wanted), *decisive_rows(frame, wanted)]:
            rows.append(MetricRow(r.metric, f"ref:{name}:{r.scope_kind}", r.scope_value, r.value, r.n))
    settings = {"answers": {name: REFERENCE_ANSWERS[label] for name, label in labels.items()},
                "majority_label": majority,
                "decisive": "the 'yes' pairs and each failure's first failed sub-task (pairs after an earlier "
                            "failure left out)"}
    return rows, settings


def items_frame(items: Sequence[EvalItem], scores: Mapping[str, Mapping[str, float | None]]) -> Any:
    """A pandas DataFrame: one row per item (qa_id, task, failure_type, failure_mode, split_part, label, decisive) + scores."""
    import pandas as pd

    from failgen_core.dataset.vocabulary import FAILURE_MODES

    frame = pd.DataFrame(
        {
            "qa_id": [it.qa_id for it in items],
            "task": [it.task for it in items],
            "failure_type": [it.failure_type for it in items],
            "failure_mode": [FAILURE_MODES.get(it.failure_type, "none") for it in items],
            "split_part": [it.split_part or "all" for it in items],
            "label": [it.label for it in items],
            "decisive": [is_decisive(it) for it in items],
        }
    )
    for metric, per_item in scores.items():
        frame[metric] = [per_item.get(q) for q in frame["qa_id"]]
        frame[metric] = frame[metric].astype("float64")
    return frame


def aggregate(frame: Any, metrics: Sequence[str]) -> list[MetricRow]:
    """Means (and counts of scored items) of each metric overall and per failure type, mode, task, split part.

    A scope where no item has a score of the metric gets no row (so every stored value is a number).
    """
    rows: list[MetricRow] = []
    for metric in metrics:
        if metric not in frame:
            continue
        col = frame[metric]
        if col.count() == 0:
            continue  # no item has this score (e.g. no failed sub-task in the set): no row
        rows.append(MetricRow(metric, "overall", "all", float(col.mean()), int(col.count())))
        for kind in SCOPES[1:]:
            grouped = frame.groupby(kind)[metric]
            counts = grouped.count()
            for value, mean in grouped.mean().items():
                if int(counts[value]):
                    rows.append(MetricRow(metric, kind, str(value), float(mean), int(counts[value])))
    return rows
