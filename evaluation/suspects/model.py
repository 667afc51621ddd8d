"""Out-of-fold predictions of the CPU baseline, and cleanlab's label-issue scores from them.

The pairs are split into k folds *by episode* (``sklearn.model_selection.GroupKFold``), so no pair
is scored by a model that saw its episode: the sub-tasks of one episode share frames, and a model
that saw one of them would echo its label. Each fold's model is the baseline
(:func:`evaluation.predictors.baseline.fit_network`) trained on the other folds, from features
computed once for all pairs.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from evaluation.items import EvalItem
from evaluation.predictors.baseline import (
    CLASSES,
    BaselineSettings,
    class_probabilities,
    fit_network,
    grid_embeddings,
    item_tensors,
    training_classes,
)
from evaluation.suspects.signals import SignalScores, SuspectsError

__all__ = ["OutOfFold", "episode_folds", "model_signal", "out_of_fold"]


@dataclass(frozen=True)
class OutOfFold:
    """Out-of-fold class probabilities of every pair, and the grid embeddings of the first fold's encoder."""

    probs: np.ndarray  # (pairs, len(CLASSES)): each row from the fold model that did not see its episode
    labels: np.ndarray  # (pairs,) class index each pair's current label is learnt as
    fold: np.ndarray  # (pairs,) fold of each pair
    embeddings: np.ndarray  # (pairs, 64) L2-normalised grid embeddings (one encoder for all, comparable)
    seconds: float


def episode_folds(episode_ids: Sequence[str], folds: int, *, seed: int) -> np.ndarray:
    """The fold (0..folds-1) of each pair; the pairs of one episode always share a fold.

    Raises:
        SuspectsError: fewer than 2 folds, or fewer episodes than folds.
    """
    from sklearn.model_selection import GroupKFold

    episodes = sorted(set(episode_ids))
    if folds < 2:
        raise SuspectsError(f"--folds must be 2 or more, got {folds}")
    if len(episodes) < folds:
        raise SuspectsError(f"{len(episodes)} episode(s) cannot fill {folds} folds: use --folds {max(2, len(episodes))} "
                            "or fewer, or a larger dataset")
    index = {e: i for i, e in enumerate(episodes)}
    groups = np.array([index[e] for e in episode_ids])
    out = np.full(len(episode_ids), -1, dtype=np.int64)
    splitter = GroupKFold(n_splits=folds, shuffle=True, random_state=seed)
    for f, (_, test) in enumerate(splitter.split(np.zeros(len(episode_ids)), groups=groups)):
        out[test] = f
    return out


def out_of_fold(items: Sequence[EvalItem], *, folds: int = 5, seed: int = 0,
                settings: BaselineSettings | None = None, workers: int = 2,
                progress: Callable[[str, int, int], None] | None = None) -> OutOfFold:
    """Train the baseline ``folds`` times, each on all episodes but one fold's, and predict that fold.

    Args:
        items: the pairs (every one gets a prediction).
        folds: k.
        seed: seeds the fold assignment and every model.
        settings: training settings (default: the baseline's, with ``seed``).
        workers: threads reading the grid images (decoding and resizing release the GIL).
        progress: called as ``progress(stage, done, total)``.

    Raises:
        SuspectsError: too few episodes for the folds.
    """
    start = time.perf_counter()
    settings = settings or BaselineSettings(seed=seed)
    fold = episode_folds([it.episode_id for it in items], folds, seed=seed)
    x, pos = _features(items, cell_px=settings.cell_px, workers=workers,
                       progress=(lambda n: progress("grids", n, len(items))) if progress else None)
    y = training_classes(items)
    probs = np.zeros((len(items), len(CLASSES)), dtype=np.float64)
    embeddings = None
    for f in range(folds):
        train = np.flatnonzero(fold != f)
        test = np.flatnonzero(fold == f)
        model, _, _ = fit_network(x[train], pos[train], y[train], settings=settings)
        probs[test] = class_probabilities(model, x[test], pos[test])
        if embeddings is None:
            embeddings = grid_embeddings(model, x)
        if progress:
            progress("folds", f + 1, folds)
    assert embeddings is not None
    return OutOfFold(probs=probs, labels=y.numpy(), fold=fold, embeddings=embeddings,
                     seconds=time.perf_counter() - start)


def _features(items: Sequence[EvalItem], *, cell_px: int, workers: int,
              progress: Callable[[int], None] | None) -> tuple[Any, Any]:
    """:func:`item_tensors` of all items, read in chunks by ``workers`` threads (the same tensors, in order)."""
    import threading
    from concurrent.futures import ThreadPoolExecutor

    import torch

    chunk = 64
    parts = [items[i : i + chunk] for i in range(0, len(items), chunk)]
    done = [0]
    lock = threading.Lock()

    def read(part: Sequence[EvalItem]) -> tuple[Any, Any]:
        out = item_tensors(part, cell_px=cell_px)
        if progress is not None:
            with lock:
                done[0] += len(part)
                progress(done[0])
        return out

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        results = list(pool.map(read, parts))
    rows = sorted({int(x.shape[1]) for x, _ in results})
    if len(rows) > 1:
        raise SuspectsError(f"grids of different camera counts in one dataset ({', '.join(str(r // 12) for r in rows)} "
                            "rows): the baseline reads one camera set")
    return torch.cat([x for x, _ in results]), torch.cat([p for _, p in results])


def _describe(cls: str) -> str:
    return {"yes": "'yes'", "after_failure": "'no' (after an earlier failure)"}.get(cls, f"'no' ({cls})")


def model_signal(qa_ids: Sequence[str], oof: OutOfFold) -> SignalScores:
    """cleanlab's label-issue scores of the label (yes / no) and of the class (label and failure type).

    A pair's score is the larger of ``1 - quality`` of its yes/no label and 0.8 * ``1 - quality`` of
    its class (``cleanlab.rank.get_label_quality_scores``, self-confidence); pairs that
    ``cleanlab.filter.find_label_issues`` flags say so in their reason.
    """
    from cleanlab.filter import find_label_issues
    from cleanlab.rank import get_label_quality_scores

    probs = np.clip(oof.probs, 1e-9, 1.0)
    probs = probs / probs.sum(axis=1, keepdims=True)
    labels = oof.labels.astype(int)
    binary = np.stack([probs[:, 0], 1.0 - probs[:, 0]], axis=1)
    bin_labels = (labels != 0).astype(int)
    q_bin = get_label_quality_scores(bin_labels, binary)
    present = np.unique(labels)
    # cleanlab wants every column to be a class some pair carries: keep the present ones.
    sub = probs[:, present]
    sub = sub / sub.sum(axis=1, keepdims=True)
    remap = {c: i for i, c in enumerate(present)}
    sub_labels = np.array([remap[c] for c in labels])
    q_cls = get_label_quality_scores(sub_labels, sub) if len(present) > 1 else np.ones(len(labels))
    flagged_bin = find_label_issues(bin_labels, binary) if len(set(bin_labels)) > 1 else np.zeros(len(labels), bool)
    scores: dict[str, float] = {}
    reasons: dict[str, list[str]] = {}
    for i, qa_id in enumerate(qa_ids):
        s_bin, s_cls = 1.0 - float(q_bin[i]), 0.8 * (1.0 - float(q_cls[i]))
        scores[qa_id] = max(s_bin, s_cls)
        top = int(np.argmax(probs[i]))
        why = []
        if s_bin >= s_cls:
            other = "no" if bin_labels[i] == 0 else "yes"
            why.append(f"the out-of-fold baseline gives '{other}' {1.0 - float(q_bin[i]):.2f} against the label "
                       f"'{'yes' if bin_labels[i] == 0 else 'no'}'" + (" (cleanlab flags it)" if flagged_bin[i] else ""))
        else:
            why.append(f"the out-of-fold baseline predicts {_describe(CLASSES[top])} ({probs[i, top]:.2f}); the label "
                       f"is {_describe(CLASSES[labels[i]])} ({probs[i, labels[i]]:.2f})")
        reasons[qa_id] = why
    return SignalScores("model", scores, reasons)
