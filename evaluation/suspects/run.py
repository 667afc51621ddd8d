"""One suspects run: every signal over a store's included pairs, combined, stored, and the embeddings saved."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from evaluation.answers import answer_parser, dataset_templates
from evaluation.items import load_items
from evaluation.predictors.baseline import BaselineSettings
from evaluation.suspects.duplicates import DUPLICATE_SIMILARITY, duplicate_signal
from evaluation.suspects.model import model_signal, out_of_fold
from evaluation.suspects.signals import SIGNAL_WEIGHTS, SignalScores, SuspectsError, combine, rules_signal
from evaluation.suspects.textmeta import EpisodeMeta, metadata_confirms, text_signal
from store import Store
from store.suspects import (
    SuspectRow,
    SuspectRunInfo,
    default_run_name,
    save_embeddings,
    save_suspect_run,
    text_key,
)

__all__ = ["SuspectsReport", "run_suspects"]

DEFAULT_EPOCHS = 6  # per fold model: five of them must train within the 15-minute budget on 2 cores


@dataclass(frozen=True)
class SuspectsReport:
    """What a suspects run did."""

    run: SuspectRunInfo
    rows: list[SuspectRow]  # most suspect first
    signals: dict[str, SignalScores]  # each signal's own scores (benchmarks rank by one alone)
    seconds: dict[str, float] = field(default_factory=dict)  # per stage

    def to_json(self, *, top: int | None = None) -> dict[str, Any]:
        """A JSON-ready summary with the ranked pairs (``top`` of them, default all)."""
        rows = self.rows if top is None else self.rows[:top]
        return {"run": self.run.name, "run_id": self.run.run_id, "folds": self.run.folds, "seed": self.run.seed,
                "pairs": self.run.pairs, "seconds": {k: round(v, 2) for k, v in self.seconds.items()},
                "flagged": {s: sum(1 for v in sig.scores.values() if v > 0) for s, sig in self.signals.items()},
                "suspects": [{"qa_id": r.qa_id, "rank": r.rank, "score": r.score, "signals": r.signals,
                              "reasons": list(r.reasons)} for r in rows]}


def _episode_meta(store: Store) -> dict[str, EpisodeMeta]:
    rows = store.sql("SELECT episode_id, failure_type, failed_subtask, scene, outcome FROM episode").rows
    return {r[0]: EpisodeMeta.from_row(r[1], None if r[2] is None else int(r[2]), r[3], r[4]) for r in rows}


def run_suspects(store: Store, *, folds: int = 5, seed: int = 0, name: str | None = None,
                 findings: Sequence[tuple[str, str, str]] = (), epochs: int = DEFAULT_EPOCHS,
                 embed_text: bool = True, progress: bool = False,
                 embedder: Any | None = None) -> SuspectsReport:
    """Score every included pair of ``store`` with every signal, combine, and store the run and the embeddings.

    Args:
        store: an open store.
        folds: k of the grouped k-fold cross-training.
        seed: seeds the folds and the models; the same (folds, seed) give the same run.
        name: the run name (default ``suspects-f{folds}-s{seed}``: a re-run replaces it).
        findings: ``failatlas check`` findings ``(rule, qa_id, message)`` (the rules signal).
        epochs: training epochs of each fold model.
        embed_text: embed the explanations (MiniLM) for "find similar" by text.
        progress: show a progress bar on stderr.
        embedder: a :class:`evaluation.metrics.cosine.Embedder` (default: the shared one).

    Raises:
        SuspectsError: no pairs, or too few episodes for the folds.
    """
    start = time.perf_counter()
    seconds: dict[str, float] = {}
    items = load_items(store)
    if not items:
        raise SuspectsError(f"store {store.path} has no included QA pairs to score; ingest a dataset first")
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(items) + folds + 3, desc="suspects", unit="step", mininterval=1.0)
    state = {"grids": 0, "folds": 0}

    def tick(stage: str, done: int, total: int) -> None:
        if bar is not None:
            bar.update(done - state[stage])
            bar.set_postfix_str(f"{stage} {done}/{total}")
        state[stage] = done

    settings = BaselineSettings(seed=seed, epochs=epochs)
    oof = out_of_fold(items, folds=folds, seed=seed, settings=settings, progress=tick)
    seconds["out_of_fold"] = oof.seconds
    qa_ids = [it.qa_id for it in items]
    t = time.perf_counter()
    signals = {"model": model_signal(qa_ids, oof)}
    signals["duplicates"] = duplicate_signal(
        qa_ids, questions=[it.question for it in items], embeddings=oof.embeddings,
        labels=[it.label for it in items], failure_types=[it.failure_type for it in items],
        names_failure=[it.names_failure for it in items])
    meta = _episode_meta(store)
    objects = frozenset().union(*(m.objects for m in meta.values())) if meta else frozenset()
    signals["text"] = text_signal(items, meta, parser=answer_parser(dataset_templates(store.root)), all_objects=objects)
    signals["rules"] = rules_signal(findings)
    seconds["signals"] = time.perf_counter() - t
    if bar is not None:
        bar.update(1)
    confirmed = {it.qa_id for it in items if metadata_confirms(it, meta.get(it.episode_id))}
    rows = combine(qa_ids, [signals[s] for s in ("rules", "text", "duplicates", "model")], confirmed=confirmed)
    t = time.perf_counter()
    texts: dict[str, np.ndarray] = {}
    keys = [text_key(it.explanation) for it in items]
    if embed_text:
        from evaluation.metrics.cosine import default_embedder

        unique = list(dict.fromkeys(it.explanation for it in items))
        vectors = (embedder or default_embedder()).embed(unique)
        texts = {text_key(u): np.asarray(v, dtype=np.float32) for u, v in zip(unique, vectors, strict=True)}
    seconds["embed_text"] = time.perf_counter() - t
    if bar is not None:
        bar.update(1)
    run_name = name or default_run_name(folds, seed)
    settings_json = {"weights": dict(SIGNAL_WEIGHTS), "epochs": epochs, "duplicate_similarity": DUPLICATE_SIMILARITY,
                     "findings": len(findings), "cleanlab": _cleanlab_version()}
    seconds["total"] = time.perf_counter() - start
    info = save_suspect_run(store, run_name, folds=folds, seed=seed, rows=rows, settings=settings_json,
                            seconds=round(seconds["total"], 3))
    save_embeddings(store, qa_ids=qa_ids, grid=oof.embeddings, text_keys=keys if embed_text else [None] * len(keys),
                    question_keys=[text_key(it.question) for it in items], texts=texts,
                    grid_model=f"baseline encoder (fold 1 of {folds}, seed {seed}, {epochs} epochs)",
                    text_model="sentence-transformers/all-MiniLM-L6-v2" if embed_text else "")
    if bar is not None:
        bar.update(1)
        bar.close()
    return SuspectsReport(run=info, rows=rows, signals=signals, seconds=seconds)


def _cleanlab_version() -> str:
    import cleanlab

    return str(cleanlab.__version__)
