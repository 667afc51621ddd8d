"""Near-duplicates that disagree: pairs with the same question and nearly the same grid cells but other labels.

Sub-tasks before an injected failure replay the nominal episode of the same scene, so a dataset
holds many near-identical (question, cells) pairs; when one of them carries another label than
most of its near-duplicates, it is the likely mistake.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

import numpy as np

from evaluation.suspects.signals import SignalScores

__all__ = ["DUPLICATE_SIMILARITY", "duplicate_signal"]

DUPLICATE_SIMILARITY = 0.995  # grid-embedding cosine at or above which two pairs' cells count as the same


def duplicate_signal(qa_ids: Sequence[str], *, questions: Sequence[str], embeddings: np.ndarray,
                     labels: Sequence[str], failure_types: Sequence[str], names_failure: Sequence[bool],
                     threshold: float = DUPLICATE_SIMILARITY) -> SignalScores:
    """Score each pair by the share of its near-duplicates that disagree with it.

    Two pairs disagree when their labels differ, or when both are the failed sub-task of their
    episode and name different failure types. A pair with one near-duplicate scores half of what
    it would with a majority against it (either of the two may be the wrong one).
    """
    groups: dict[str, list[int]] = defaultdict(list)
    for i, q in enumerate(questions):
        groups[" ".join(q.lower().split())].append(i)
    scores: dict[str, float] = {}
    reasons: dict[str, list[str]] = {}
    for members in groups.values():
        if len(members) < 2:
            continue
        idx = np.array(members)
        sims = embeddings[idx] @ embeddings[idx].T
        for a, i in enumerate(members):
            near = [members[b] for b in np.flatnonzero(sims[a] >= threshold) if b != a]
            if not near:
                continue
            against = [j for j in near if labels[j] != labels[i]
                       or (names_failure[i] and names_failure[j] and failure_types[j] != failure_types[i])]
            if not against:
                continue
            share = len(against) / len(near)
            scores[qa_ids[i]] = share if len(near) >= 2 else 0.5 * share
            other = against[0]
            reasons[qa_ids[i]] = [
                f"{len(against)} of {len(near)} near-duplicate pair(s) (same question, grid cosine >= {threshold}) "
                f"disagree, e.g. {qa_ids[other]} labelled '{labels[other]}'"
                + (f" ({failure_types[other]})" if labels[other] == "no" and failure_types[other] != "none" else "")]
    return SignalScores("duplicates", scores, reasons)
