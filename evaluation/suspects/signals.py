"""Per-signal scores and their combination into one ranking."""

from __future__ import annotations

from collections.abc import Mapping, Sequence, Set
from dataclasses import dataclass, field

from failgen_core.errors import FailAtlasError
from store.suspects import SuspectRow

__all__ = ["RULE_STRENGTH", "SIGNALS", "SIGNAL_WEIGHTS", "SignalScores", "SuspectsError", "combine", "rules_signal"]

SIGNALS: tuple[str, ...] = ("rules", "text", "duplicates", "model")
# How much a signal at full strength counts in the noisy-OR: a rule the recorded state backs is
# near-certain, the out-of-fold model (failure-type accuracy ~0.6) the least.
SIGNAL_WEIGHTS: Mapping[str, float] = {"rules": 0.95, "text": 0.9, "duplicates": 0.8, "model": 0.7}


class SuspectsError(FailAtlasError, ValueError):
    """A suspects run that cannot be done (too few episodes for the folds, no pairs, bad settings)."""


@dataclass(frozen=True)
class SignalScores:
    """One signal's scores: a value in [0, 1] and the reasons for every pair it has anything to say on."""

    name: str  # a key of SIGNAL_WEIGHTS
    scores: dict[str, float] = field(default_factory=dict)  # qa_id -> score (missing: 0)
    reasons: dict[str, list[str]] = field(default_factory=dict)  # qa_id -> why, strongest first


LEARNT_SIGNALS = ("model", "duplicates")
CONFIRMED_FACTOR = 0.35  # learnt signals on a pair the recorded metadata confirms count this much


def combine(qa_ids: Sequence[str], signals: Sequence[SignalScores], *,
            weights: Mapping[str, float] = SIGNAL_WEIGHTS, reason_floor: float = 0.2,
            confirmed: Set[str] = frozenset()) -> list[SuspectRow]:
    """Rank pairs by the noisy-OR of their weighted signal scores, most suspect first.

    combined = 1 - prod(1 - weight_s * score_s). Ties (most pairs score 0 on the rules) fall to the
    model score, then the qa_id, so a ranking is reproducible.

    Args:
        qa_ids: every pair scored.
        signals: the signals' scores.
        weights: weight of each signal in [0, 1].
        reason_floor: a signal's reason is listed when its score reaches this.
        confirmed: pairs whose label the episode's recorded failure gives: the learnt signals
            (:data:`LEARNT_SIGNALS`) count :data:`CONFIRMED_FACTOR` of their weight on them.

    Raises:
        SuspectsError: a signal without a weight.
    """
    for sig in signals:
        if sig.name not in weights:
            raise SuspectsError(f"signal {sig.name!r} has no weight; known: {', '.join(weights)}")
    rows = []
    for qa_id in qa_ids:
        keep = 1.0
        per: dict[str, float] = {}
        reasons: list[tuple[float, str]] = []
        for sig in signals:
            s = min(max(float(sig.scores.get(qa_id, 0.0)), 0.0), 1.0)
            per[sig.name] = round(s, 6)
            w = weights[sig.name] * (CONFIRMED_FACTOR if sig.name in LEARNT_SIGNALS and qa_id in confirmed else 1.0)
            keep *= 1.0 - w * s
            if s >= reason_floor:
                reasons.extend((w * s, f"{sig.name}: {r}") for r in sig.reasons.get(qa_id, []))
        reasons.sort(key=lambda t: -t[0])
        rows.append((1.0 - keep, per.get("model", 0.0), qa_id, per, tuple(r for _, r in reasons)))
    rows.sort(key=lambda r: (-round(r[0], 9), -r[1], r[2]))
    return [SuspectRow(qa_id=q, rank=i + 1, score=round(score, 6), signals=per, reasons=reasons)
            for i, (score, _, q, per, reasons) in enumerate(rows)]


# Rules of `failatlas check` that speak to a label, and how strongly (the physics one re-measures the
# recorded state; the label rules follow from the recorded failed sub-task).
RULE_STRENGTH: Mapping[str, float] = {
    "physics_label_contradiction": 1.0,
    "yes_after_failure": 0.95,
    "no_before_failure": 0.95,
    "no_on_nominal": 0.95,
    "answer_label_mismatch": 0.9,
    "explanation_type_mismatch": 0.85,
}


def rules_signal(findings: Sequence[tuple[str, str, str]]) -> SignalScores:
    """The rules signal from ``failatlas check`` findings ``(rule, qa_id, message)``.

    Findings of rules that say nothing about a label (grid files, injected perturbations) are left out.
    """
    scores: dict[str, float] = {}
    reasons: dict[str, list[str]] = {}
    ordered = sorted((f for f in findings if f[0] in RULE_STRENGTH), key=lambda f: -RULE_STRENGTH[f[0]])
    for rule, qa_id, message in ordered:
        keep = 1.0 - scores.get(qa_id, 0.0)
        scores[qa_id] = 1.0 - keep * (1.0 - RULE_STRENGTH[rule])
        reasons.setdefault(qa_id, []).append(f"{rule}: {message}")
    return SignalScores("rules", scores, reasons)
