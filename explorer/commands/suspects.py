"""CLI verbs ``suspects`` (rank QA pairs by how likely their label is wrong) and ``similar`` (nearest pairs)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from explorer.commands.errors import UserError, open_verb_store

__all__ = ["check_findings", "register"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``suspects`` and ``similar`` verbs."""
    p = sub.add_parser("suspects", help="rank QA pairs by how likely their current label is wrong",
                       description=cmd_suspects.__doc__)
    _common(p)
    p.add_argument("--folds", type=int, default=5, help="k of the grouped (by episode) k-fold training (default 5)")
    p.add_argument("--seed", type=int, default=0, help="seeds folds and models; a re-run with the same "
                                                       "--folds and --seed replaces its run (default 0)")
    p.add_argument("--name", default=None, help="run name (default suspects-f{FOLDS}-s{SEED})")
    p.add_argument("--epochs", type=int, default=None, help="training epochs per fold model (default 6)")
    p.add_argument("--top", type=int, default=20, help="pairs printed (default 20; --json prints all)")
    p.add_argument("--json", action="store_true", help="print the ranking as JSON: qa_id, score, reasons")
    p.set_defaults(func=cmd_suspects)

    p = sub.add_parser("similar", help="the QA pairs nearest to one pair, by grid or by explanation",
                       description=cmd_similar.__doc__)
    _common(p)
    p.add_argument("--qa", required=True, metavar="QA_ID", help="the pair to search from")
    p.add_argument("--k", type=int, default=10, help="pairs returned (default 10)")
    p.add_argument("--by", choices=("grid", "text"), default="grid", help="grid cells or explanation (default grid)")
    p.add_argument("--json", action="store_true", help="print the pairs as JSON")
    p.set_defaults(func=cmd_similar)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("root", type=Path, help="dataset folder (holds dataset.json and store.duckdb)")
    p.add_argument("--store", type=Path, default=None, help="store file (default: ROOT/store.duckdb)")


def check_findings(store: Any) -> list[tuple[str, str, str]]:
    """The label-related findings of ``failatlas check`` (not saved as a check run), as (rule, qa_id, message)."""
    from annotations.checks import run_checks

    report = run_checks(store, images="skip", save=False)
    return [(f.rule, f.qa_id, f.message) for f in report.findings]


def cmd_suspects(args: argparse.Namespace) -> int:
    """Rank the QA pairs by how likely their current (effective) label is wrong.

    Signals: out-of-fold predictions of the CPU baseline (k-fold by episode) turned into
    label-issue scores by cleanlab; the physics and consistency rules of `failatlas check`;
    near-duplicates (same question, same cells) that disagree; the explanation against the
    episode's recorded failure type, sub-task, objects and perturbation. The run is stored, so the
    explorer can order by it and `export --exclude-suspects N` can leave the top N out.
    """
    from evaluation.suspects.run import DEFAULT_EPOCHS, run_suspects
    from evaluation.suspects.signals import SuspectsError

    if args.top < 0:
        raise UserError(f"--top must be 0 or more, got {args.top}")
    epochs = DEFAULT_EPOCHS if args.epochs is None else args.epochs
    if epochs < 1:
        raise UserError(f"--epochs must be 1 or more, got {epochs}")
    with open_verb_store(args) as store:
        findings = check_findings(store)
        try:
            report = run_suspects(store, folds=args.folds, seed=args.seed, name=args.name, findings=findings,
                                  epochs=epochs, progress=sys.stderr.isatty() or not args.json)
        except SuspectsError as exc:
            raise UserError(str(exc)) from None
    if args.json:
        print(json.dumps(report.to_json(), default=str))
        return 0
    flagged = ", ".join(f"{k} {v}" for k, v in report.to_json(top=0)["flagged"].items())
    print(f"suspects run {report.run.name}: {report.run.pairs:,} pairs scored in {report.seconds['total']:.0f} s "
          f"(pairs with a signal: {flagged})")
    for row in report.rows[: args.top]:
        print(f"{row.rank:>5}  {row.qa_id}  {row.score:.3f}  {'; '.join(row.reasons[:2]) or '-'}")
    return 0


def cmd_similar(args: argparse.Namespace) -> int:
    """The pairs nearest to one pair: by grid (the baseline's encoder) or by explanation (MiniLM), with labels.

    Searches the embeddings the last `failatlas suspects` run stored.
    """
    from store.suspects import SuspectError, neighbours

    if args.k < 1:
        raise UserError(f"--k must be 1 or more, got {args.k}")
    with open_verb_store(args) as store:
        try:
            found = neighbours(store, args.qa, by=args.by, k=args.k)
        except SuspectError as exc:
            raise UserError(str(exc)) from None
    if args.json:
        print(json.dumps({"qa_id": args.qa, "by": args.by, "similar": [n.__dict__ for n in found]}))
        return 0
    for n in found:
        kind = f"no ({n.failure_type})" if n.label == "no" and n.failure_type != "none" else n.label
        print(f"{n.similarity:.4f}  {n.qa_id}  {n.task} sub-task {n.subtask + 1}  {kind}  {n.explanation[:90]}")
    return 0
