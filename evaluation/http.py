"""A small JSON-over-HTTP client for OpenAI-compatible endpoints: timeouts, retries with backoff.

Standard library only (``urllib``). Retries on connection errors, timeouts, HTTP 429 and 5xx, with
exponential backoff; other HTTP errors fail at once with the status and the start of the body.
"""

from __future__ import annotations

import json
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from evaluation.items import EvaluationError

__all__ = ["EndpointError", "HttpSettings", "chat_completions_url", "post_json"]


class EndpointError(EvaluationError):
    """An HTTP endpoint failed (after its retries); the message names the URL and the cause."""


@dataclass(frozen=True)
class HttpSettings:
    """How to talk to an endpoint."""

    timeout_s: float = 60.0  # per request
    retries: int = 3  # extra attempts after the first
    backoff_s: float = 0.5  # first wait; doubles per retry
    api_key: str | None = None  # sent as "Authorization: Bearer ..." when set


def chat_completions_url(base: str) -> str:
    """The chat-completions URL of a base URL (``http://host:port/v1`` -> ``.../v1/chat/completions``)."""
    base = base.rstrip("/")
    if base.endswith("/chat/completions"):
        return base
    if not base.endswith("/v1"):
        base += "/v1"
    return base + "/chat/completions"


def post_json(
    url: str, payload: Mapping[str, Any], settings: HttpSettings = HttpSettings(),
    *, sleep: Callable[[float], None] = time.sleep,
) -> dict[str, Any]:
    """POST ``payload`` as JSON and return the decoded JSON reply.

    Raises:
        EndpointError: after the retries, or at once on a 4xx other than 429 or a non-JSON reply.
    """
    data = json.dumps(payload).encode("utf-8")
    headers = {"Content-Type": "application/json"}
    if settings.api_key:
        headers["Authorization"] = f"Bearer {settings.api_key}"
    last = ""
    for attempt in range(settings.retries + 1):
        if attempt:
            sleep(settings.backoff_s * 2 ** (attempt - 1))
        request = urllib.request.Request(url, data=data, headers=headers, method="POST")
        try:
            with urllib.request.urlopen(request, timeout=settings.timeout_s) as response:
                body = response.read()
        except urllib.error.HTTPError as exc:
            text = exc.read()[:300].decode("utf-8", "replace")
            last = f"HTTP {exc.code}: {text}"
            if exc.code == 429 or exc.code >= 500:
                continue
            raise EndpointError(f"{url}: {last}") from None
        except (urllib.error.URLError, TimeoutError, ConnectionError, OSError) as exc:
            last = f"{type(exc).__name__}: {getattr(exc, 'reason', exc)}"
            continue
        try:
            return json.loads(body)
        except json.JSONDecodeError:
            raise EndpointError(f"{url}: reply is not JSON: {body[:200]!r}") from None
    raise EndpointError(f"{url}: failed after {settings.retries + 1} attempts; last error: {last}")


def message_text(reply: Mapping[str, Any], *, url: str) -> str:
    """The first choice's message content of a chat-completions reply."""
    try:
        content = reply["choices"][0]["message"]["content"]
    except (KeyError, IndexError, TypeError):
        raise EndpointError(f"{url}: reply has no choices[0].message.content: {str(reply)[:200]}") from None
    if isinstance(content, list):  # content parts
        content = "".join(p.get("text", "") for p in content if isinstance(p, dict))
    return str(content or "")
