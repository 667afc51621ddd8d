"""``openai:URL``: an OpenAI-compatible chat-completions VLM (the grid sent as a base64 data URL).

Each item is one request (the question as text plus the grid PNG), at temperature 0, with a
bounded number in flight (``concurrency``), a timeout per request and retries with exponential
backoff on connection errors, timeouts, 429 and 5xx (:mod:`evaluation.http`). An item whose
request still fails is reported and left without a prediction; the others are kept.
"""

from __future__ import annotations

import base64
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from evaluation.http import EndpointError, HttpSettings, chat_completions_url, message_text, post_json
from evaluation.items import EvalItem, EvaluationError
from evaluation.parsing import AnswerParser, parse_label
from evaluation.predictors.base import PredictOutcome
from failgen_core.grid import ensure_grid_file
from store.predictions import PredictionRecord

__all__ = ["OpenAIPredictor"]

SYSTEM_PROMPT = ("You watch robot manipulation. Answer with 'Yes, ...' when the sub-task succeeded, or "
                 "'No, ...' followed by one sentence on why it failed.")


class OpenAIPredictor:
    """Asks an OpenAI-compatible endpoint about each grid."""

    def __init__(
        self, url: str, *, parser: AnswerParser | None = None, model: str = "vlm", concurrency: int = 4,
        timeout_s: float = 120.0, retries: int = 3, backoff_s: float = 0.5, api_key: str | None = None,
        max_tokens: int = 128,
    ) -> None:
        if not url.startswith(("http://", "https://")):
            raise EvaluationError(f"openai predictor needs an http(s) URL, got {url!r}")
        if concurrency < 1:
            raise EvaluationError(f"concurrency must be >= 1, got {concurrency}")
        self.url = chat_completions_url(url)
        self.spec = f"openai:{url}"
        self.model = model
        self.concurrency = concurrency
        self.max_tokens = max_tokens
        self.http = HttpSettings(timeout_s=timeout_s, retries=retries, backoff_s=backoff_s, api_key=api_key)
        self.parser = parser or AnswerParser()

    def identity(self) -> tuple[str, dict[str, Any]]:
        """The endpoint and model; request settings (the API key is not recorded)."""
        return f"{self.model} @ {self.url}", {
            "url": self.url, "model": self.model, "concurrency": self.concurrency, "temperature": 0,
            "max_tokens": self.max_tokens, "timeout_s": self.http.timeout_s, "retries": self.http.retries,
        }

    def _payload(self, item: EvalItem) -> dict[str, Any]:
        try:
            data = base64.b64encode(ensure_grid_file(item.image_path).read_bytes()).decode("ascii")
        except OSError as exc:
            raise EvaluationError(f"QA {item.qa_id}: cannot read {item.image_path}: {exc.strerror or exc}") from None
        question = item.question.removeprefix("<image>\n")
        return {
            "model": self.model,
            "temperature": 0,
            "max_tokens": self.max_tokens,
            "messages": [
                {"role": "system", "content": SYSTEM_PROMPT},
                {"role": "user", "content": [
                    {"type": "image_url", "image_url": {"url": f"data:image/png;base64,{data}"}},
                    {"type": "text", "text": question},
                ]},
            ],
        }

    def _one(self, item: EvalItem) -> tuple[EvalItem, str | None, str | None]:
        try:
            reply = post_json(self.url, self._payload(item), self.http)
            return item, message_text(reply, url=self.url).strip(), None
        except (EndpointError, EvaluationError) as exc:
            return item, None, f"QA {item.qa_id}: {exc}"

    def predict(self, items: Sequence[EvalItem], *, progress: bool = False) -> PredictOutcome:
        """Ask about every item, ``concurrency`` at a time."""
        predictions: list[PredictionRecord] = []
        problems: list[str] = []
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(items), desc="requests", unit="item")
        with ThreadPoolExecutor(max_workers=self.concurrency) as pool:
            for item, text, problem in pool.map(self._one, items):
                if bar is not None:
                    bar.update(1)
                if problem is not None or text is None:
                    problems.append(problem or f"QA {item.qa_id}: empty reply")
                    continue
                predictions.append(PredictionRecord(item.qa_id, text, parse_label(text), self.parser.failure_type(text)))
        if bar is not None:
            bar.close()
        return PredictOutcome(predictions=predictions, problems=problems,
                              counts={"answered": len(predictions), "failed": len(problems)})
