"""Planted label errors: does ``failatlas suspects`` find them, and how fast is ``failatlas similar``?

Default mode: copies a generated dataset folder to ``--work`` (the source is only read), indexes
it when it has no store, and plants label errors in ``--rate`` of its QA pairs as curated edits
(annotation events, so they are the pairs' effective labels), a third of each kind:

* ``flip``: the yes/no label flipped (answer text kept);
* ``type``: the failure type of a failed sub-task swapped for another type;
* ``explanation``: the explanations of two pairs of different episodes swapped (both count).

Then runs the check rules and a suspects run, and reports precision and recall in the top k
(k = the number planted) for the combination, for each signal alone, and for a random order,
plus the recall of the combination per kind and the run's timings. Prints one JSON line.

``--similar``: builds a synthetic store of ``--rows`` grid embeddings (64 floats) and
``--texts`` distinct explanation embeddings (384 floats) and times ``store.suspects.neighbours``
by grid and by text (p50 / p95 over ``--reps`` queries).

    python benchmarks/suspects.py --source /work/data/all1 --work /work/data/i22/all1_planted
    python benchmarks/suspects.py --similar --rows 200000 --texts 20000
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

KINDS = ("flip", "type", "explanation")


def plant(store: Any, *, rate: float, seed: int, coherent: bool = False) -> dict[str, str]:
    """Plant label errors in ``rate`` of the included pairs; returns qa_id -> kind.

    With ``coherent``, a flipped label also gets an answer that agrees with it: the explanation of
    a pair of the same task and sub-task (another episode) that carries the flipped-to label, when
    there is one, so the answer text no longer gives the flip away.
    """
    from annotations.corrections import Change, apply_changes
    from evaluation.items import load_items
    from failgen_core.dataset.vocabulary import FAILURE_TYPES

    rng = random.Random(seed)
    items = load_items(store)
    n = max(3, round(rate * len(items)))
    per_kind = {"flip": n // 3, "type": n // 3}
    per_kind["explanation"] = n - 2 * (n // 3)
    planted: dict[str, str] = {}
    changes: list[Change] = []
    order = items[:]
    rng.shuffle(order)
    typed = [it for it in order if it.names_failure and it.failure_type in FAILURE_TYPES]
    for it in typed[: per_kind["type"]]:
        new = rng.choice([t for t in FAILURE_TYPES if t != it.failure_type])
        changes.append(Change(qa_id=it.qa_id, action="edit", failure_type=new))
        planted[it.qa_id] = "type"
    rest = [it for it in order if it.qa_id not in planted]
    answers: dict[tuple[str, int, str], str] = {}
    for it in order:
        answers.setdefault((it.task, it.subtask, it.label), it.explanation)
    for it in rest[: per_kind["flip"]]:
        new_label = "no" if it.label == "yes" else "yes"
        text = answers.get((it.task, it.subtask, new_label)) if coherent else None
        changes.append(Change(qa_id=it.qa_id, action="edit", label=new_label, explanation=text))
        planted[it.qa_id] = "flip"
    rest = [it for it in rest if it.qa_id not in planted]
    want = per_kind["explanation"]
    i = 0
    while sum(1 for k in planted.values() if k == "explanation") + 1 < want and i + 1 < len(rest):
        a = rest[i]
        partner = next((b for b in rest[i + 1:] if b.qa_id not in planted and b.episode_id != a.episode_id
                        and b.explanation != a.explanation), None)
        i += 1
        if partner is None or a.qa_id in planted:
            continue
        changes.append(Change(qa_id=a.qa_id, action="edit", explanation=partner.explanation))
        changes.append(Change(qa_id=partner.qa_id, action="edit", explanation=a.explanation))
        planted[a.qa_id] = planted[partner.qa_id] = "explanation"
    apply_changes(store, changes, author="benchmark-planter", strict=False)
    return planted


def at_k(order: list[str], planted: dict[str, str], k: int) -> dict[str, float]:
    """Precision and recall of the first k ids of ``order``."""
    hits = sum(1 for q in order[:k] if q in planted)
    return {"precision": round(hits / max(k, 1), 3), "recall": round(hits / max(len(planted), 1), 3)}


def planted_run(args: argparse.Namespace) -> dict[str, Any]:
    """Copy, plant, run the check rules and suspects; score the rankings."""
    from evaluation.suspects.run import run_suspects
    from explorer.commands.suspects import check_findings
    from store import Store, default_store_path

    work = Path(args.work)
    if work.exists():
        shutil.rmtree(work)
    shutil.copytree(args.source, work, ignore=shutil.ignore_patterns("*.lock", "store.duckdb.wal"))
    t0 = time.perf_counter()
    with Store.open(default_store_path(work), root=work) as store:
        if store.stats()["qa"] == 0:
            store.ingest()
        ingest_s = time.perf_counter() - t0
        planted = plant(store, rate=args.rate, seed=args.seed, coherent=args.coherent)
        t = time.perf_counter()
        findings = check_findings(store)
        check_s = time.perf_counter() - t
        t = time.perf_counter()
        report = run_suspects(store, folds=args.folds, seed=args.seed, findings=findings, epochs=args.epochs,
                              progress=args.progress)
        suspects_s = time.perf_counter() - t
    k = len(planted)
    ids = [r.qa_id for r in report.rows]
    rng = random.Random(args.seed + 1)
    out: dict[str, Any] = {"dataset": str(args.source), "pairs": len(ids), "planted": k,
                           "planted_by_kind": {kd: sum(1 for v in planted.values() if v == kd) for kd in KINDS},
                           "combined": at_k(ids, planted, k)}
    for name, sig in report.signals.items():
        shuffled = ids[:]
        rng.shuffle(shuffled)  # pairs a signal does not score fall in random order after the scored ones
        alone = sorted(shuffled, key=lambda q, s=sig: -s.scores.get(q, 0.0))
        out[f"{name}_alone"] = at_k(alone, planted, k)
        out[f"{name}_alone"]["flagged"] = sum(1 for v in sig.scores.values() if v > 0)
    shuffled = ids[:]
    rng.shuffle(shuffled)
    out["random"] = at_k(shuffled, planted, k)
    top = set(ids[:k])
    out["combined_recall_by_kind"] = {kd: round(sum(1 for q, v in planted.items() if v == kd and q in top)
                                               / max(1, sum(1 for v in planted.values() if v == kd)), 3)
                                      for kd in KINDS}
    missed = [q for q in planted if q not in top][:5]
    out["missed_examples"] = [{"qa_id": q, "kind": planted[q]} for q in missed]
    out["seconds"] = {"ingest": round(ingest_s, 1), "check": round(check_s, 1), "suspects": round(suspects_s, 1),
                      **{f"suspects_{k2}": round(v, 1) for k2, v in report.seconds.items()}}
    out["load_1min"] = round(os.getloadavg()[0], 2)
    out["folds"], out["epochs"], out["seed"], out["rate"] = args.folds, args.epochs, args.seed, args.rate
    out["coherent"] = args.coherent
    return out


def _synthetic_vectors(rng: Any, n: int, dim: int, source: Path | None, table: str) -> Any:
    """``n`` unit vectors: a real store's embeddings (``source``) repeated with noise, else 2,000 noisy clusters.

    Uniform random vectors would be unlike any embedding (no neighbours at all); real ones repeat
    near-duplicates, which is what the search is for.
    """
    import numpy as np

    if source is not None:
        import duckdb

        with duckdb.connect(str(source), read_only=True) as con:
            base = np.asarray([r[0] for r in con.execute(f"SELECT vec FROM {table}").fetchall()], dtype=np.float32)
    else:
        base = rng.standard_normal((2000, dim)).astype(np.float32)
    base /= np.linalg.norm(base, axis=1, keepdims=True)
    out = base[rng.integers(0, len(base), n)] + rng.standard_normal((n, dim)).astype(np.float32) * (0.3 / dim ** 0.5)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def similar_run(args: argparse.Namespace) -> dict[str, Any]:
    """Time neighbours() on a synthetic store of ``args.rows`` grid and ``args.texts`` text embeddings."""
    import numpy as np
    import pyarrow as pa

    from store import Store
    from store.suspects import GRID_EMBEDDING_DIM, TEXT_EMBEDDING_DIM, neighbours

    rng = np.random.default_rng(args.seed)
    tmp = Path(tempfile.mkdtemp(prefix="suspects-similar-"))
    try:
        with Store.open(tmp / "store.duckdb", root=tmp) as store:
            n, nt = args.rows, args.texts
            qa_ids = [f"{i:016x}" for i in range(n)]
            keys = [f"t{i:08d}" for i in range(nt)]
            text_of = rng.integers(0, nt, n)
            grid = _synthetic_vectors(rng, n, GRID_EMBEDDING_DIM, args.vectors_from, "grid_embedding")
            texts = _synthetic_vectors(rng, nt, TEXT_EMBEDDING_DIM, args.vectors_from, "text_embedding")
            t = time.perf_counter()
            given = {"qa_id": qa_ids, "episode_id": [q[:12] for q in qa_ids], "task": ["synthetic"] * n,
                     "explanation": [keys[j] for j in text_of], "label": ["yes"] * n, "failure_type": ["none"] * n,
                     "question": ["Did the robot succeed?"] * n}
            with store.transaction() as cur:
                columns = cur.execute("SELECT column_name, data_type, is_nullable FROM information_schema.columns "
                                      "WHERE table_name = 'qa' ORDER BY ordinal_position").fetchall()
                # Columns the search does not read get a constant of their type where NOT NULL asks for one.
                table = pa.table(given)
                cur.register("_qa", table)
                exprs = [c if c in given else ("0" if t in ("INTEGER", "BIGINT") else "''") + f"::{t}"
                         for c, t, nullable in columns if c in given or nullable == "NO"]
                names = [c for c, _, nullable in columns if c in given or nullable == "NO"]
                cur.execute(f"INSERT INTO qa ({', '.join(names)}) SELECT {', '.join(exprs)} FROM _qa")
                cur.unregister("_qa")
            from store.suspects import save_embeddings

            save_embeddings(store, qa_ids=qa_ids, grid=grid, text_keys=[keys[j] for j in text_of],
                            question_keys=["q"] * n, texts=dict(zip(keys, texts, strict=True)),
                            grid_model="synthetic", text_model="synthetic")
            build_s = time.perf_counter() - t
            out: dict[str, Any] = {"rows": n, "distinct_texts": nt, "build_seconds": round(build_s, 1)}
            for by in ("grid", "text"):
                times, overlap = [], []
                for r in range(args.reps + 2):
                    i = int(rng.integers(0, n))
                    t = time.perf_counter()
                    found = neighbours(store, qa_ids[i], by=by, k=10)
                    if r >= 2:  # the first two warm the caches
                        times.append((time.perf_counter() - t) * 1000)
                    assert len(found) == 10
                    if by == "grid":  # the sketch scan is approximate: how much of the exact top 10 it finds
                        sims = grid @ grid[i]
                        sims[i] = -2
                        kth = np.sort(sims)[-10]
                        overlap.append(sum(1 for f in found if sims[int(f.qa_id, 16)] >= kth - 1e-6) / 10)
                times.sort()
                out[by] = {"p50_ms": round(times[len(times) // 2], 1), "p95_ms": round(times[int(len(times) * 0.95)], 1),
                           "max_ms": round(times[-1], 1)}
                if overlap:
                    out[by]["recall_at_10_vs_exact"] = round(float(np.mean(overlap)), 3)
            out["load_1min"] = round(os.getloadavg()[0], 2)
            return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main() -> int:
    """Parse the arguments, run one mode, print its JSON line."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--source", type=Path, help="generated dataset folder (read only; copied to --work)")
    p.add_argument("--work", type=Path, help="where the planted copy goes (replaced)")
    p.add_argument("--rate", type=float, default=0.05, help="share of pairs planted (default 0.05)")
    p.add_argument("--folds", type=int, default=5)
    p.add_argument("--epochs", type=int, default=6)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--progress", action="store_true", help="show the suspects progress bar")
    p.add_argument("--coherent", action="store_true",
                   help="flipped labels get an answer that agrees with them (the text does not give them away)")
    p.add_argument("--similar", action="store_true", help="time find-similar on a synthetic store instead")
    p.add_argument("--rows", type=int, default=200_000, help="--similar: pairs (grid embeddings)")
    p.add_argument("--texts", type=int, default=20_000, help="--similar: distinct explanations (text embeddings)")
    p.add_argument("--reps", type=int, default=30, help="--similar: timed queries per kind")
    p.add_argument("--vectors-from", type=Path, default=None,
                   help="--similar: a store whose embeddings seed the synthetic ones (read only)")
    args = p.parse_args()
    if args.similar:
        result = similar_run(args)
    else:
        if args.source is None or args.work is None:
            p.error("--source and --work are needed (or --similar)")
        result = planted_run(args)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
