"""Benchmark of the metrics on 11k (prediction, reference) pairs; prints JSON lines.

Pairs are answers of the packaged template set (every failure type, success and after-failure
answers, with varied sub-task clauses and objects) and free-text variants, as a model's answers
would be: binary + AHA ROUGE-L + plain ROUGE-L over all pairs (budget <= 5 s), then cosine
similarity with the offline MiniLM (budget <= 60 s, deduplicated texts, batch 256). Compares the
own bit-parallel ROUGE-L with rouge-score on a sample as a ratio (and checks they agree exactly).
Prints the 1-minute load average: other work on the machine slows every figure.

Usage::

    .venv/bin/python benchmarks/metrics.py            # 11,000 pairs
    .venv/bin/python benchmarks/metrics.py --pairs 2000 --no-cosine
"""

from __future__ import annotations

import argparse
import json
import os
import random
import sys
import time
from pathlib import Path

# Run as `python benchmarks/metrics.py`, this folder comes first on sys.path and its store.py would
# shadow the `store` package: drop that entry before importing.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from evaluation.answers import template_answer  # noqa: E402
from evaluation.metrics.rouge import aha_rouge_l, rouge_l_f1  # noqa: E402
from evaluation.parsing import parse_label  # noqa: E402
from failgen_core.dataset.vocabulary import FAILURE_TYPES  # noqa: E402
from failgen_core.qa.templates import load_templates  # noqa: E402

CLAUSES = ["pick up the red block", "open the drawer by its handle", "place the cylinder on the plate",
           "push the green button", "stack the blue block on the red one", "lift the lid off the box",
           "slide the block to the target", "put the cube in the tray", "close the drawer"]
FREE = ["No, the robot dropped the {o} halfway.", "Yes, the {o} is where it should be.",
        "No, it grabbed the wrong {o}.", "No, the arm seems rotated too far to grasp the {o}.",
        "Yes", "No, the gripper is too high above the {o}."]
OBJECTS = ["red block", "cube", "drawer handle", "lid", "plate", "button"]


def make_pairs(n: int, seed: int = 0) -> list[tuple[str, str, str]]:
    """(prediction, reference, reference label) triples."""
    rng = random.Random(seed)
    templates = load_templates(None)
    classes = ["yes", "after_failure", *FAILURE_TYPES]
    out = []
    for _ in range(n):
        q = f"Did the robot successfully {rng.choice(CLAUSES)}? Answer yes or no"
        ref_cls = rng.choice(classes)
        ref = template_answer(templates, ref_cls, q).replace("object", rng.choice(OBJECTS))
        if rng.random() < 0.3:
            pred = rng.choice(FREE).format(o=rng.choice(OBJECTS))
        else:
            pred = template_answer(templates, rng.choice([ref_cls, *classes]), q)
        out.append((pred, ref, "yes" if ref_cls == "yes" else "no"))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=11_000)
    parser.add_argument("--no-cosine", action="store_true")
    args = parser.parse_args()
    pairs = make_pairs(args.pairs)
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    rouge_l_f1("warm up", "the nltk stemmer import")  # one-time import, reported apart
    import_s = time.perf_counter() - t0

    start = time.perf_counter()
    binary = [float(parse_label(p) == lab) for p, _, lab in pairs]
    aha = [aha_rouge_l(p, r, pred_label=parse_label(p), ref_label=lab) for p, r, lab in pairs]
    plain = [rouge_l_f1(p, r) for p, r, _ in pairs]
    seconds = time.perf_counter() - start
    print(json.dumps({"bench": "binary+rouge_l+rouge_l_plain", "pairs": len(pairs), "seconds": round(seconds, 3),
                      "budget_s": 5.0, "stemmer_import_s": round(import_s, 2), "binary": round(sum(binary) / len(binary), 4),
                      "rouge_l": round(sum(aha) / len(aha), 4), "rouge_l_plain": round(sum(plain) / len(plain), 4),
                      "load_1min": load}))

    from rouge_score import rouge_scorer

    sample = pairs[:2000]
    scorer = rouge_scorer.RougeScorer(["rougeL"], use_stemmer=True)
    t0 = time.perf_counter()
    ref_scores = [scorer.score(r, p)["rougeL"].fmeasure for p, r, _ in sample]
    t_ref = time.perf_counter() - t0
    from evaluation.metrics import rouge as own

    own.tokenize.cache_clear()
    own._stem.cache_clear()
    t0 = time.perf_counter()
    own_scores = [rouge_l_f1(p, r) for p, r, _ in sample]
    t_own = time.perf_counter() - t0
    print(json.dumps({"bench": "rouge_l own vs rouge-score (cold caches)", "pairs": len(sample),
                      "own_s": round(t_own, 3), "rouge_score_s": round(t_ref, 3),
                      "speedup": round(t_ref / max(t_own, 1e-9), 1), "identical": own_scores == ref_scores,
                      "load_1min": os.getloadavg()[0]}))

    if not args.no_cosine:
        from evaluation.metrics.cosine import Embedder, cosine_similarities

        t0 = time.perf_counter()
        embedder = Embedder()
        t_load = time.perf_counter() - t0
        t0 = time.perf_counter()
        sims = cosine_similarities([p for p, _, _ in pairs], [r for _, r, _ in pairs], embedder=embedder)
        t_cos = time.perf_counter() - t0
        unique = len({t for p, r, _ in pairs for t in (p, r)})
        print(json.dumps({"bench": "cosine", "pairs": len(pairs), "unique_texts": unique,
                          "seconds": round(t_cos, 2), "model_load_s": round(t_load, 2), "budget_s": 60.0,
                          "mean": round(sum(sims) / len(sims), 4), "load_1min": os.getloadavg()[0]}))


if __name__ == "__main__":
    main()
