"""Small text helpers shared by the question and answer builders."""

from __future__ import annotations

import hashlib

_TRAILING = ".!?;: \t\n"


def as_clause(text: str) -> str:
    """Turn a sub-task paraphrase into a clause that fits inside a sentence.

    "Pick up the red block." becomes "pick up the red block": the trailing punctuation goes and
    the first letter is lower-cased, unless the first word looks like an acronym or a name in
    capitals ("UR5", "LED").
    """
    clause = text.strip().rstrip(_TRAILING).strip()
    if not clause:
        raise ValueError(f"empty sub-task text: {text!r}")
    first_word = clause.split(maxsplit=1)[0]
    if len(first_word) > 1 and first_word[1:2].isupper():
        return clause
    return clause[0].lower() + clause[1:]


def stable_index(*, seed: int, subtask: int, count: int, salt: str) -> int:
    """An index in ``range(count)`` that depends only on (salt, seed, subtask).

    Python's ``hash()`` of strings changes between processes, so a digest keeps the choice stable
    across runs, workers and machines.
    """
    if count <= 0:
        raise ValueError(f"count must be positive, got {count}")
    digest = hashlib.sha256(f"{salt}:{seed}:{subtask}".encode()).digest()
    return int.from_bytes(digest[:8], "big") % count
