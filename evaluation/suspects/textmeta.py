"""Text against metadata: an explanation (or label) that contradicts the episode's recorded parameters or outcome.

Each check reads what the answer text claims and compares it with what the generator recorded
for the episode: the failure type (the label's and the one the explanation describes), the
sub-task the explanation is about (against the question), the sub-task an "after a failure"
answer blames (against the episode's failed sub-task), the objects it names (against the
episode's scene) and the offset or angle it states (against the realised perturbation).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from evaluation.answers import subtask_clause
from evaluation.items import EvalItem
from evaluation.parsing import AnswerParser, parse_label
from evaluation.suspects.signals import SignalScores

__all__ = ["EpisodeMeta", "metadata_confirms", "text_signal"]

_PHRASE = re.compile(r"\b(?:managed to|could not|failed to) (.+?)(?= because\b|[.:;]|$)", re.IGNORECASE)
_BLAMED = re.compile(r"because it had already failed to (.+?)(?:[.:;]|$)", re.IGNORECASE)
_QUANTITY = re.compile(r"(\d+(?:\.\d+)?) ?(mm|cm|m|degrees)\b")
_UNIT_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


@dataclass(frozen=True)
class EpisodeMeta:
    """What the generator recorded about an episode, as far as these checks read it."""

    failure_type: str  # "none" for nominal, "unknown" for imported data without one
    failed_subtask: int | None
    objects: frozenset[str]  # the scene's object descriptions ("blue peg", "grey socket")
    realised: Mapping[str, object]  # the realised perturbation (delta_m, delta_rad, ...)

    @classmethod
    def from_row(cls, failure_type: str | None, failed_subtask: int | None, scene: str | None,
                 outcome: str | None) -> EpisodeMeta:
        """From the episode table's columns (scene and outcome JSON; unreadable JSON reads as empty)."""
        try:
            scene_obj = json.loads(scene or "{}")
        except ValueError:
            scene_obj = {}
        try:
            realised = (json.loads(outcome or "{}") or {}).get("realised") or {}
        except (ValueError, AttributeError):
            realised = {}
        objects = frozenset(str(v.get("description")).lower() for v in scene_obj.values()
                            if isinstance(v, dict) and v.get("description"))
        return cls(failure_type or "unknown", failed_subtask, objects, realised if isinstance(realised, dict) else {})


def _norm(text: str) -> str:
    return " ".join(text.lower().split())


def _stated_quantity(text: str) -> tuple[float, str] | None:
    """The first offset (in m) or angle (in degrees) an answer states."""
    m = _QUANTITY.search(text)
    if not m:
        return None
    value, unit = float(m.group(1)), m.group(2)
    return (value, "deg") if unit == "degrees" else (value * _UNIT_M[unit], "m")


def _quantity_problem(item: EvalItem, meta: EpisodeMeta) -> str | None:
    stated = _stated_quantity(item.explanation)
    if stated is None:
        return None
    value, unit = stated
    if unit == "m" and item.failure_type.startswith("translation") and isinstance(meta.realised.get("delta_m"), float | int):
        recorded = abs(float(meta.realised["delta_m"]))  # type: ignore[arg-type]
        if abs(value - recorded) > max(0.005, 0.35 * recorded):
            return f"the explanation states an offset of {value * 100:.1f} cm; the recorded one is {recorded * 100:.1f} cm"
    if unit == "deg" and item.failure_type.startswith("rotation") and isinstance(meta.realised.get("delta_rad"), float | int):
        recorded = abs(math.degrees(float(meta.realised["delta_rad"])))  # type: ignore[arg-type]
        if abs(value - recorded) > max(5.0, 0.35 * recorded):
            return f"the explanation states an angle of {value:.0f} degrees; the recorded one is {recorded:.0f} degrees"
    return None


def metadata_confirms(item: EvalItem, meta: EpisodeMeta | None) -> bool:
    """Whether the episode's recorded failure (type and failed sub-task) gives exactly this pair's label and type.

    Such a pair is less suspect when only the learnt signals (model, near-duplicates) doubt it: a
    failure can be invisible in the cells at the grid's resolution, the recorded state is not.
    """
    if meta is None or meta.failure_type == "unknown" or item.failure_type != meta.failure_type:
        return False
    if meta.failure_type == "none":
        return item.label == "yes"
    if meta.failed_subtask is None:
        return False
    return item.label == ("no" if item.subtask >= meta.failed_subtask else "yes")


def _names(phrase: str, clause: str) -> bool:
    """Whether an answer's phrase is the sub-task ``clause`` (possibly with words after it)."""
    return phrase == clause or phrase.startswith(clause + " ")


_FILLER = frozenset("a an and as asked at back by for from in into it its of off on onto out the then to up "
                    "with".split())


def _shared(phrase: str, clause: str) -> float:
    """The share of the clause's content words that the phrase uses too."""
    want = {w for w in re.findall(r"[a-z]+", clause) if w not in _FILLER}
    have = {w for w in re.findall(r"[a-z]+", phrase) if w not in _FILLER}
    return len(want & have) / len(want) if want else 1.0


def text_signal(items: Sequence[EvalItem], episodes: Mapping[str, EpisodeMeta], *, parser: AnswerParser,
                all_objects: frozenset[str] = frozenset()) -> SignalScores:
    """Score each pair by its strongest contradiction between answer text and episode metadata.

    Args:
        items: the pairs with their effective label, failure type and explanation.
        episodes: the metadata of each pair's episode, by episode id.
        parser: reads the failure type an answer describes (the dataset's templates).
        all_objects: every object description of the dataset (the names an explanation is searched for).
    """
    clause_of: dict[tuple[str, int], str] = {(it.episode_id, it.subtask): _norm(subtask_clause(it.question))
                                            for it in items}
    objects = sorted(all_objects, key=len, reverse=True)
    scores: dict[str, float] = {}
    reasons: dict[str, list[str]] = {}
    for it in items:
        meta = episodes.get(it.episode_id)
        if meta is None:
            continue
        found: list[tuple[float, str]] = []
        text = it.explanation or ""
        recorded = meta.failure_type
        word = parse_label(text)
        if word is not None and word != it.label:
            found.append((0.9, f"the explanation answers '{word}' but the label is '{it.label}'"))
        if recorded not in ("unknown",) and it.label == "no" and it.failure_type not in ("none", recorded) \
                and recorded != "none":
            found.append((0.9, f"the label's failure type is {it.failure_type}; the episode recorded {recorded}"))
        if it.names_failure and word == "no" and recorded not in ("unknown",):
            described = parser.failure_type(text)
            if described is not None and described != recorded:
                found.append((0.85, f"the explanation describes a {described} failure; the episode recorded "
                                    f"{'no failure' if recorded == 'none' else recorded}"))
        asked = clause_of[(it.episode_id, it.subtask)]
        phrases = [_norm(p) for p in _PHRASE.findall(text)]
        if asked != "do the sub-task" and phrases and not any(_names(p, asked) for p in phrases):
            # Answers word a sub-task in several ways ("set the bar down on the block" for "place
            # the bar on the block and release it", "... as asked"): a phrase that names another of
            # this episode's sub-tasks, or shares few words with the asked one, is a contradiction.
            others = [c for (e, k), c in clause_of.items() if e == it.episode_id and k != it.subtask and c != asked]
            other = next((c for c in others for p in phrases if _names(p, c)), None)
            if other is None and all(_shared(p, asked) < 0.5 for p in phrases):
                other = phrases[-1]
            if other is not None:
                found.append((0.8, f"the explanation is about '{other}'; the question asks about '{asked}'"))
        blamed = _BLAMED.search(text)
        if blamed and meta.failed_subtask is not None:
            failed = clause_of.get((it.episode_id, meta.failed_subtask))
            if failed and not _names(_norm(blamed.group(1)), failed):
                found.append((0.7, f"the explanation blames '{_norm(blamed.group(1))}'; the episode failed at "
                                   f"sub-task {meta.failed_subtask + 1}, '{failed}'"))
        if objects and meta.objects:
            lowered = text.lower()
            named = []
            for name in objects:  # longest first, so "blue peg" is not read as "peg"
                if re.search(rf"\b{re.escape(name)}\b", lowered):
                    named.append(name)
                    lowered = re.sub(rf"\b{re.escape(name)}\b", " ", lowered)
            stray = [n for n in named if n not in meta.objects]
            if stray:
                found.append((0.8, f"the explanation names the {', '.join(stray)}, not in this episode's scene"))
        if it.names_failure:
            problem = _quantity_problem(it, meta)
            if problem:
                found.append((0.6, problem))
        if found:
            found.sort(key=lambda t: -t[0])
            keep = 1.0
            for s, _ in found:
                keep *= 1.0 - s
            scores[it.qa_id] = 1.0 - keep
            reasons[it.qa_id] = [r for _, r in found]
    return SignalScores("text", scores, reasons)
