"""An LLM judge through an OpenAI-compatible chat-completions endpoint, cached on disk.

The judge reads the question, the reference answer and the prediction and gives a verdict:
correct (1), partially correct (0.5) or incorrect (0), at temperature 0 (AHA's "LLM fuzzy match").
A reply naming no verdict is *unparseable*: it gets no score and is counted separately.

Cache: one JSON file per item under ``cache_dir``, named by the sha256 of (judge model, URL,
prompt version, question, reference, prediction); a second evaluation asks the endpoint nothing.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from evaluation.http import HttpSettings, chat_completions_url, message_text, post_json

__all__ = ["JUDGE_PROMPT_VERSION", "JudgeResult", "LLMJudge", "parse_verdict"]

JUDGE_PROMPT_VERSION = "failatlas-judge-v1"
_SYSTEM = (
    "You grade answers about robot manipulation videos. Compare the candidate answer with the reference "
    "answer: both say whether the robot's sub-task succeeded and, if not, why. Reply with exactly one "
    "word: CORRECT (same verdict and the same reason), PARTIAL (same verdict, reason missing or only "
    "partly right) or INCORRECT (different verdict or a wrong reason)."
)
_VERDICTS = {"correct": 1.0, "partial": 0.5, "partially correct": 0.5, "partially_correct": 0.5, "incorrect": 0.0}
_VERDICT_RE = re.compile(r"\b(partially[ _]correct|partial|incorrect|correct)\b", re.IGNORECASE)


def parse_verdict(reply: str) -> float | None:
    """1 / 0.5 / 0 from a judge reply (its first verdict word), or None when it names none."""
    match = _VERDICT_RE.search(reply)
    return _VERDICTS[match.group(1).lower().replace("_", " ")] if match else None


@dataclass(frozen=True)
class JudgeResult:
    """Judge scores of a list of items."""

    scores: list[float | None]  # per item; None where the reply was unparseable
    unparseable: int  # replies naming no verdict
    cache_hits: int  # items answered from the cache
    requests: int  # items sent to the endpoint


@dataclass
class LLMJudge:
    """An OpenAI-compatible judge endpoint with a disk cache."""

    url: str  # base URL, e.g. http://127.0.0.1:8000/v1
    model: str = "judge"  # model name sent to the endpoint
    cache_dir: Path | None = None  # where verdicts are cached (None: no cache)
    concurrency: int = 4  # requests in flight
    http: HttpSettings = field(default_factory=HttpSettings)

    def _key(self, question: str, reference: str, prediction: str) -> str:
        blob = json.dumps([self.model, self.url, JUDGE_PROMPT_VERSION, question, reference, prediction])
        return hashlib.sha256(blob.encode("utf-8")).hexdigest()

    def _ask(self, question: str, reference: str, prediction: str) -> str:
        payload = {
            "model": self.model,
            "temperature": 0,
            "messages": [
                {"role": "system", "content": _SYSTEM},
                {"role": "user", "content": f"Question: {question}\nReference answer: {reference}\n"
                                            f"Candidate answer: {prediction}\nVerdict:"},
            ],
        }
        url = chat_completions_url(self.url)
        return message_text(post_json(url, payload, self.http), url=url)

    def score(self, questions: Sequence[str], references: Sequence[str], predictions: Sequence[str]) -> JudgeResult:
        """Judge every (question, reference, prediction); cached verdicts are reused."""
        keys = [self._key(q, r, p) for q, r, p in zip(questions, references, predictions, strict=True)]
        replies: dict[str, str] = {}
        if self.cache_dir is not None:
            self.cache_dir.mkdir(parents=True, exist_ok=True)
            for key in set(keys):
                path = self.cache_dir / f"{key}.json"
                if path.is_file():
                    replies[key] = json.loads(path.read_text(encoding="utf-8"))["reply"]
        hits = sum(1 for k in keys if k in replies)
        todo = {k: (q, r, p) for k, q, r, p in zip(keys, questions, references, predictions, strict=True)
                if k not in replies}

        def ask(key: str) -> tuple[str, str]:
            reply = self._ask(*todo[key])
            if self.cache_dir is not None:
                tmp = self.cache_dir / f".{key}.tmp"
                tmp.write_text(json.dumps({"reply": reply, "prompt_version": JUDGE_PROMPT_VERSION}), encoding="utf-8")
                tmp.replace(self.cache_dir / f"{key}.json")
            return key, reply

        with ThreadPoolExecutor(max_workers=max(1, self.concurrency)) as pool:
            for key, reply in pool.map(ask, list(todo)):
                replies[key] = reply
        scores = [parse_verdict(replies[k]) for k in keys]
        return JudgeResult(scores=scores, unparseable=sum(s is None for s in scores), cache_hits=hits,
                           requests=len(todo))
