"""The predictor interface: QA items in, predictions out."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from evaluation.items import EvalItem
from store.predictions import PredictionRecord

__all__ = ["PredictOutcome", "Predictor"]


@dataclass(frozen=True)
class PredictOutcome:
    """What a predictor produced for a list of items."""

    predictions: list[PredictionRecord]  # one per answered item (text, parsed label and failure type)
    problems: list[str] = field(default_factory=list)  # what could not be used, with its location
    counts: dict[str, int] = field(default_factory=dict)  # e.g. malformed / unknown / duplicate / missing


class Predictor(Protocol):
    """Anything that answers QA items. ``spec`` is how it was asked for ("jsonl:FILE", ...)."""

    spec: str

    def identity(self) -> tuple[str, dict[str, Any]]:
        """The model identity (a string) and the settings recorded with the run."""
        ...

    def predict(self, items: Sequence[EvalItem], *, progress: bool = False) -> PredictOutcome:
        """Answer the items."""
        ...
