"""Predictors: QA items in, predictions out. :func:`make_predictor` builds one from a spec.

Specs: ``jsonl:FILE``, ``baseline:CHECKPOINT``, ``llava:DIR`` (a llava-hf checkpoint folder),
``openai:URL`` (an OpenAI-compatible chat-completions endpoint).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from evaluation.answers import answer_parser, dataset_templates
from evaluation.items import EvaluationError
from evaluation.predictors.base import Predictor, PredictOutcome

__all__ = ["PREDICTOR_KINDS", "PredictOutcome", "Predictor", "make_predictor"]

PREDICTOR_KINDS = ("jsonl", "baseline", "llava", "openai")


def make_predictor(spec: str, *, root: Path, options: Mapping[str, Any] | None = None) -> Predictor:
    """The predictor of a spec ``KIND:TARGET``.

    Args:
        spec: e.g. ``jsonl:answers.jsonl``.
        root: the dataset root (its template set parses and writes answers).
        options: kind-specific settings (``llava``: device, dtype, batch_size, max_new_tokens;
            ``openai``: model, concurrency, timeout_s, retries, api_key, max_tokens).

    Raises:
        EvaluationError: an unknown kind or an empty target.
    """
    kind, sep, target = spec.partition(":")
    if not sep or not target or kind not in PREDICTOR_KINDS:
        raise EvaluationError(f"bad predictor {spec!r}: expected one of {', '.join(k + ':...' for k in PREDICTOR_KINDS)}")
    opts = dict(options or {})
    templates = dataset_templates(root)
    parser = answer_parser(templates)
    if kind == "jsonl":
        from evaluation.predictors.jsonl import JsonlPredictor

        return JsonlPredictor(target, parser=parser)
    if kind == "baseline":
        from evaluation.predictors.baseline import BaselinePredictor

        return BaselinePredictor(target, templates=templates)
    if kind == "llava":
        from evaluation.predictors.llava import LlavaPredictor

        return LlavaPredictor(target, parser=parser, **opts)
    from evaluation.predictors.openai_http import OpenAIPredictor

    return OpenAIPredictor(target, parser=parser, **opts)
