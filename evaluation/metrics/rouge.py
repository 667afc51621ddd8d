"""ROUGE-L F1 with rouge-score's tokenisation, and AHA's composite of it; fast and exact.

Tokenisation (same as Google's ``rouge-score`` with ``use_stemmer=True``): lower-case, every run of
characters outside ``[a-z0-9]`` becomes a space, split on white space, Porter-stem (NLTK) tokens
longer than 3 characters, drop empty tokens. The longest common subsequence is computed
bit-parallel (Allison-Dix / Hyyrö) over Python integers, tokens are cached per text and stems per
word; the result equals ``rouge_score.rouge_scorer.RougeScorer(["rougeL"], use_stemmer=True)``
exactly (tests/evaluation/test_metrics.py checks it on varied pairs).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from functools import lru_cache

__all__ = ["ROUGE_SETTINGS", "aha_rouge_l", "lcs_length", "rouge_l_f1", "tokenize"]

ROUGE_SETTINGS = "rougeL F1, rouge-score tokenisation (lower-case, [a-z0-9]+), Porter stemmer (NLTK) on tokens > 3 chars"

_NON_ALNUM = re.compile(r"[^a-z0-9]+")
_VALID = re.compile(r"^[a-z0-9]+$")


@lru_cache(maxsize=1)
def _stemmer():  # noqa: ANN202 - nltk has no types
    from nltk.stem import porter

    return porter.PorterStemmer()


@lru_cache(maxsize=200_000)
def _stem(word: str) -> str:
    return _stemmer().stem(word) if len(word) > 3 else word


@lru_cache(maxsize=200_000)
def tokenize(text: str) -> tuple[str, ...]:
    """rouge-score's tokens of ``text`` (stemmed)."""
    words = re.split(r"\s+", _NON_ALNUM.sub(" ", text.lower()))
    return tuple(t for t in (_stem(w) for w in words) if _VALID.match(t))


def lcs_length(a: Sequence[str], b: Sequence[str]) -> int:
    """Length of the longest common subsequence of two token sequences (bit-parallel)."""
    if not a or not b:
        return 0
    if len(a) < len(b):
        a, b = b, a
    masks: dict[str, int] = {}
    for i, tok in enumerate(a):
        masks[tok] = masks.get(tok, 0) | (1 << i)
    full = (1 << len(a)) - 1
    v = full
    for tok in b:
        m = masks.get(tok)
        if m is None:
            continue
        u = v & m
        v = ((v + u) | (v - u)) & full
    return len(a) - v.bit_count()


def rouge_l_f1(prediction: str, reference: str) -> float:
    """ROUGE-L F-measure of ``prediction`` against ``reference`` (0.0 when either has no token)."""
    pred = tokenize(prediction)
    ref = tokenize(reference)
    if not pred or not ref:
        return 0.0
    lcs = lcs_length(ref, pred)
    precision = lcs / len(pred)
    recall = lcs / len(ref)
    return 2 * precision * recall / (precision + recall) if precision + recall > 0 else 0.0


def _after_comma(text: str) -> str:
    return text.split(",", 1)[1] if "," in text else ""


def aha_rouge_l(prediction: str, reference: str, *, pred_label: str | None, ref_label: str) -> float:
    """AHA's composite: 1 if both say yes; ROUGE-L F1 of the texts after the first comma if both say no; else 0."""
    if pred_label == "yes" and ref_label == "yes":
        return 1.0
    if pred_label == "no" and ref_label == "no":
        return rouge_l_f1(_after_comma(prediction), _after_comma(reference))
    return 0.0
