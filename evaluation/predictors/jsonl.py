"""``jsonl:FILE``: predictions from a JSON-lines file (LLaVA ``model_vqa`` output, or ours).

Each line is a JSON object with an id and an answer:

- id: ``qa_id`` (ours), else ``question_id`` (LLaVA's ``model_vqa`` copies it from the questions
  file). Either is read by :func:`failgen_core.dataset.ids.external_id`: a QA id is a string, and an integer
  means its text (``5`` is the QA pair ``"5"``, as AHA's files number them and as the importers
  store them), never a position. ``failatlas export --format vqa`` writes the qa_id itself as
  ``question_id``, so the answers of a model run on an export come back to the same pairs.
- answer: ``text`` (LLaVA), else ``answer`` or ``prediction``.

Malformed lines (not JSON, not an object, no id, no text), unknown ids and duplicates (the first one
is kept) are reported with their line numbers, as are the ids of the part that got no answer; the
rest is imported. A file none of whose lines names a QA pair of the part is refused
(:class:`~evaluation.items.EvaluationError` naming its first lines): it was made for other data.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from evaluation.items import EvalItem, EvaluationError
from evaluation.parsing import AnswerParser, parse_label
from evaluation.predictors.base import PredictOutcome
from failgen_core.dataset.ids import external_id
from store.predictions import PredictionRecord

__all__ = ["JsonlPredictor", "normalise_id"]

_TEXT_KEYS = ("text", "answer", "prediction")
_MAX_LISTED = 20  # missing ids listed by name in the problems


def normalise_id(raw: Any, *, known: set[str]) -> str | None:
    """The qa_id a line's id refers to, or None when it refers to none of the items.

    Args:
        raw: the ``qa_id`` / ``question_id`` value of a line (a string, or an integer meaning its text).
        known: the qa_ids of the evaluated items.
    """
    text = external_id(raw)
    return text if text is not None and text in known else None


class JsonlPredictor:
    """Reads answers from a JSONL file."""

    def __init__(self, path: str | Path, *, parser: AnswerParser | None = None) -> None:
        self.path = Path(path)
        self.spec = f"jsonl:{path}"
        self.parser = parser or AnswerParser()
        if not self.path.is_file():
            raise EvaluationError(f"predictions file {self.path} does not exist")

    def identity(self) -> tuple[str, dict[str, Any]]:
        """The file and its sha256."""
        digest = hashlib.sha256(self.path.read_bytes()).hexdigest()
        return f"file {self.path.name} sha256:{digest[:16]}", {"path": str(self.path.resolve()), "sha256": digest}

    def predict(self, items: Sequence[EvalItem], *, progress: bool = False) -> PredictOutcome:
        """Import the file's answers for ``items``; see the module docstring for what is reported."""
        order = sorted(it.qa_id for it in items)
        known = set(order)
        problems: list[str] = []
        counts = {"lines": 0, "imported": 0, "malformed": 0, "unknown": 0, "duplicate": 0, "missing": 0}
        seen: dict[str, int] = {}
        unknown: list[tuple[int, Any]] = []  # (line, id) of lines whose id names no item
        predictions: list[PredictionRecord] = []
        name = self.path.name
        with open(self.path, encoding="utf-8", errors="replace") as fh:
            for lineno, line in enumerate(fh, start=1):
                if not line.strip():
                    continue
                counts["lines"] += 1
                try:
                    obj = json.loads(line)
                except json.JSONDecodeError as exc:
                    counts["malformed"] += 1
                    problems.append(f"{name}:{lineno}: malformed JSON ({exc.msg} at column {exc.colno})")
                    continue
                if not isinstance(obj, dict):
                    counts["malformed"] += 1
                    problems.append(f"{name}:{lineno}: expected a JSON object, got {type(obj).__name__}")
                    continue
                raw_id = obj.get("qa_id", obj.get("question_id"))
                if raw_id is None:
                    counts["malformed"] += 1
                    problems.append(f"{name}:{lineno}: no 'question_id' or 'qa_id' field")
                    continue
                text = next((obj[k] for k in _TEXT_KEYS if isinstance(obj.get(k), str)), None)
                if text is None:
                    counts["malformed"] += 1
                    problems.append(f"{name}:{lineno}: no answer text (field 'text', 'answer' or 'prediction')")
                    continue
                qa_id = normalise_id(raw_id, known=known)
                if qa_id is None:
                    counts["unknown"] += 1
                    unknown.append((lineno, raw_id))
                    if len(unknown) <= _MAX_LISTED:
                        problems.append(f"{name}:{lineno}: unknown id {raw_id!r} (no QA pair of this part has it)")
                    continue
                if qa_id in seen:
                    counts["duplicate"] += 1
                    problems.append(f"{name}:{lineno}: duplicate answer for {qa_id} (first at line {seen[qa_id]}; kept)")
                    continue
                seen[qa_id] = lineno
                predictions.append(PredictionRecord(qa_id, text, parse_label(text), self.parser.failure_type(text)))
        if not predictions and counts["lines"]:
            raise EvaluationError(self._matches_nothing(unknown, counts["lines"], order))
        if len(unknown) > _MAX_LISTED:
            problems.append(f"{name}: {len(unknown)} line(s) in all have an id that no QA pair of this part has "
                            f"(the first {_MAX_LISTED} are listed above)")
        missing = [q for q in order if q not in seen]
        counts["imported"] = len(predictions)
        counts["missing"] = len(missing)
        if missing:
            listed = ", ".join(missing[:_MAX_LISTED]) + (" ..." if len(missing) > _MAX_LISTED else "")
            problems.append(f"{name}: {len(missing)} QA pair(s) of the part got no answer: {listed}")
        return PredictOutcome(predictions=predictions, problems=problems, counts=counts)

    def _matches_nothing(self, unknown: list[tuple[int, Any]], lines: int, order: Sequence[str]) -> str:
        """The message of a file none of whose lines answers an item."""
        if not unknown:
            return (f"{self.path}: none of its {lines} line(s) is a usable answer (each is malformed); "
                    "expected JSON objects with a 'question_id' or 'qa_id' and a 'text'")
        listed = ", ".join(f"line {n} id {raw!r}" for n, raw in unknown[:5]) + (" ..." if len(unknown) > 5 else "")
        examples = ", ".join(repr(q) for q in order[:3])
        return (f"{self.path}: no line names a QA pair of this part ({listed}); the part's ids are like {examples}. "
                "An id is read as the qa_id it spells (5 means '5'), never as a position: answer the questions "
                "of `failatlas export --format vqa` of this split, or give each line its 'qa_id'")
