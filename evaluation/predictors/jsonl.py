"""``jsonl:FILE``: predictions from a JSON-lines file (LLaVA ``model_vqa`` output, or ours).

Each line is a JSON object with an id and an answer:

- id: ``qa_id`` (ours), else ``question_id``. A ``question_id`` that is a known qa_id is one; an
  integer (or a string of digits) is the 0-based position of the QA pair in the evaluated split
  part in qa_id order, which is how ``failatlas export --format vqa`` numbers its questions (LLaVA's
  ``model_vqa`` copies them). ``5`` and ``"5"`` are the same id.
- answer: ``text`` (LLaVA), else ``answer`` or ``prediction``.

Malformed lines (not JSON, not an object, no id, no text), unknown ids and duplicates (the first one
is kept) are reported with their line numbers, as are the ids of the part that got no answer; the
rest is imported.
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
from store.predictions import PredictionRecord

__all__ = ["JsonlPredictor", "normalise_id"]

_TEXT_KEYS = ("text", "answer", "prediction")
_MAX_LISTED = 20  # missing ids listed by name in the problems


def normalise_id(raw: Any, *, known: set[str], by_index: Sequence[str]) -> str | None:
    """The qa_id a line's id refers to, or None when it refers to none of the items.

    Args:
        raw: the ``qa_id`` / ``question_id`` value of a line.
        known: the qa_ids of the evaluated items.
        by_index: the items' qa_ids in qa_id order (position = model_vqa question_id).
    """
    if isinstance(raw, bool):
        return None
    if isinstance(raw, str):
        text = raw.strip()
        if text in known:
            return text
        if text.lstrip("-").isdigit():
            raw = int(text)
        else:
            return None
    if isinstance(raw, float) and raw.is_integer():
        raw = int(raw)
    if isinstance(raw, int):
        return by_index[raw] if 0 <= raw < len(by_index) else None
    return None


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
        by_index = [it.qa_id for it in sorted(items, key=lambda it: it.qa_id)]
        known = set(by_index)
        problems: list[str] = []
        counts = {"lines": 0, "imported": 0, "malformed": 0, "unknown": 0, "duplicate": 0, "missing": 0}
        seen: dict[str, int] = {}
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
                qa_id = normalise_id(raw_id, known=known, by_index=by_index)
                if qa_id is None:
                    counts["unknown"] += 1
                    problems.append(f"{name}:{lineno}: unknown id {raw_id!r} (not a qa_id or question index of this part)")
                    continue
                if qa_id in seen:
                    counts["duplicate"] += 1
                    problems.append(f"{name}:{lineno}: duplicate answer for {qa_id} (first at line {seen[qa_id]}; kept)")
                    continue
                seen[qa_id] = lineno
                predictions.append(PredictionRecord(qa_id, text, parse_label(text), self.parser.failure_type(text)))
        missing = [q for q in by_index if q not in seen]
        counts["imported"] = len(predictions)
        counts["missing"] = len(missing)
        if missing:
            listed = ", ".join(missing[:_MAX_LISTED]) + (" ..." if len(missing) > _MAX_LISTED else "")
            problems.append(f"{name}: {len(missing)} QA pair(s) of the part got no answer: {listed}")
        return PredictOutcome(predictions=predictions, problems=problems, counts=counts)
