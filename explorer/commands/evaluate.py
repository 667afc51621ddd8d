"""CLI verbs of evaluation: ``train-baseline``, ``predict``, ``eval``, ``convert-llava``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from explorer.commands.errors import fail, open_store
from store import Store, StoreError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the evaluation verbs."""
    p = sub.add_parser("train-baseline", help="train the CPU baseline (a small CNN over grid cells) on a split part")
    _common(p)
    p.add_argument("--split", required=True, help="NAME:PART to train on, e.g. demo:train")
    p.add_argument("--out", required=True, type=Path, help="checkpoint file to write (.pt)")
    p.add_argument("--epochs", type=int, default=8, help="passes over the training items (default 8)")
    p.add_argument("--seed", type=int, default=0, help="seed; the same seed gives the same checkpoint (default 0)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("predict", help="answer a split part's QA pairs with a predictor and store them as a run")
    _common(p)
    p.add_argument("--predictor", required=True,
                   help="jsonl:FILE | baseline:CHECKPOINT | llava:DIR | openai:URL")
    p.add_argument("--split", required=True, help="NAME:PART to answer, e.g. demo:test")
    p.add_argument("--name", required=True, help="run name (predicting again under a name replaces per QA pair)")
    p.add_argument("--model", default=None, help="openai: model name to request")
    p.add_argument("--device", default=None, help="llava: cpu or cuda (default: cuda when available)")
    p.add_argument("--batch-size", type=int, default=None, help="llava: items per generate call")
    p.add_argument("--concurrency", type=int, default=None, help="openai: requests in flight")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_predict)

    p = sub.add_parser("eval", help="score a prediction run: binary, ROUGE-L, cosine, failure type, judge")
    _common(p)
    p.add_argument("--run", required=True, help="run name")
    p.add_argument("--split", default=None, help="NAME:PART to score on (default: the part the run predicted)")
    p.add_argument("--judge", default=None, metavar="URL", help="OpenAI-compatible judge endpoint (optional)")
    p.add_argument("--judge-model", default="judge", help="model name sent to the judge (default 'judge')")
    p.add_argument("--no-cosine", action="store_true", help="skip the embedding similarity")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=cmd_eval)

    p = sub.add_parser("convert-llava", help="convert an original-LLaVA checkpoint to the llava-hf layout")
    p.add_argument("src", type=Path, help="original LLaVA folder (LlavaLlamaForCausalLM, mm_projector)")
    p.add_argument("clip_dir", type=Path, help="CLIP vision tower folder (CLIPVisionModel)")
    p.add_argument("out", type=Path, help="llava-hf folder to write")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_convert)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("root", type=Path, help="dataset folder (holds dataset.json and store.duckdb)")
    p.add_argument("--store", type=Path, default=None, help="store file (default: ROOT/store.duckdb)")


def _open(args: argparse.Namespace) -> Store:
    return open_store(args.root, args.store)


def _print(obj: dict[str, Any]) -> None:
    print(json.dumps(obj, default=str, indent=None))


def cmd_train(args: argparse.Namespace) -> int:
    """Train the baseline."""
    from evaluation.answers import dataset_templates
    from evaluation.items import EvaluationError, load_items, parse_split_part
    from evaluation.predictors.baseline import BaselineSettings, train_baseline

    if args.epochs < 1:
        return fail("--epochs must be >= 1")
    try:
        split = parse_split_part(args.split)
        with _open(args) as st:
            items = load_items(st, split)
            templates = dataset_templates(st.root)
        report = train_baseline(items, args.out, settings=BaselineSettings(epochs=args.epochs, seed=args.seed),
                                templates_name=templates.name, split=args.split, progress=sys.stderr.isatty())
    except (StoreError, EvaluationError) as exc:
        return fail(str(exc))
    summary = {"checkpoint": str(report.path), "items": report.items, "epochs": report.epochs,
               "seconds": round(report.seconds, 1), "final_loss": round(report.final_loss, 4),
               "train_accuracy": round(report.train_accuracy, 4), "class_counts": report.class_counts}
    if args.json:
        _print(summary)
    else:
        print(f"trained on {report.items} items ({args.split}) for {report.epochs} epochs in {report.seconds:.0f} s: "
              f"train accuracy {report.train_accuracy:.3f}; wrote {report.path}")
    return 0


def cmd_predict(args: argparse.Namespace) -> int:
    """Predict a split part into a run."""
    from evaluation.items import EvaluationError, parse_split_part
    from evaluation.pipeline import predict_run

    options = {k: v for k, v in {"model": args.model, "device": args.device, "batch_size": args.batch_size,
                                 "concurrency": args.concurrency}.items() if v is not None}
    try:
        split = parse_split_part(args.split)
        with _open(args) as st:
            result = predict_run(st, predictor=args.predictor, split=split, name=args.name, options=options,
                                 progress=sys.stderr.isatty())
    except (StoreError, EvaluationError) as exc:
        return fail(str(exc))
    for problem in result.problems:
        print(f"failatlas: predict: {problem}", file=sys.stderr)
    if args.json:
        _print({"run": result.run.name, "run_id": result.run.run_id, "stored": result.stored,
                "counts": result.counts, "problems": result.problems, "seconds": round(result.seconds, 2)})
    else:
        print(f"run {result.run.name}: stored {result.stored} predictions from {args.predictor} "
              f"({len(result.problems)} problem(s){_count_text(result.counts)}) in {result.seconds:.1f} s")
    return 0


_COUNT_WORDS = {"unknown": "line(s) with an unknown id", "malformed": "malformed line(s)",
                "duplicate": "duplicate line(s)", "missing": "QA pair(s) without an answer"}


def _count_text(counts: dict[str, int]) -> str:
    """``"; 2 line(s) with an unknown id, ..."`` for the non-zero counts of a predictor's summary."""
    parts = [f"{counts[k]} {words}" for k, words in _COUNT_WORDS.items() if counts.get(k)]
    return "; " + ", ".join(parts) if parts else ""


def cmd_eval(args: argparse.Namespace) -> int:
    """Score a run; print the table; write the report and chart."""
    from evaluation.items import EvaluationError, parse_split_part
    from evaluation.metrics.judge import LLMJudge
    from evaluation.pipeline import evaluate_run
    from evaluation.report import format_table, load_metrics, write_report

    try:
        split = parse_split_part(args.split) if args.split else None
        with _open(args) as st:
            judge = None
            if args.judge:
                judge = LLMJudge(args.judge, model=args.judge_model, cache_dir=st.path.parent / "cache" / "judge")
            result = evaluate_run(st, args.run, split=split, judge=judge, cosine=not args.no_cosine)
            md, png = write_report(st, args.run, info={
                "predictor": result.run.predictor, "model": result.run.model, "items": result.n,
                "missing predictions": result.missing, "settings": json.dumps(result.settings, default=str)})
            table = load_metrics(st, args.run)
    except (StoreError, EvaluationError) as exc:
        return fail(str(exc))
    if args.json:
        _print({**result.summary(), "report": str(md), "chart": str(png)})
    else:
        print(format_table(table))
        for line in _constant_warnings(result.summary()):
            print(line)
        print(f"run {args.run}: {result.n} items ({result.missing} without prediction) in {result.seconds:.1f} s; "
              f"wrote {md} and {png}")
    return 0


def _constant_warnings(summary: dict[str, Any]) -> list[str]:
    """One line per scope (overall, decisive) naming the metrics where an answer that looks at no image does as well."""
    out = []
    for scope in ("overall", "decisive"):
        beaten = []
        for metric, value in (summary.get(scope) or {}).items():
            if metric == "n" or value is None:
                continue
            refs = [((ref.get(scope) or {}).get(metric), name) for name, ref in (summary.get("references") or {}).items()]
            refs = [r for r in refs if r[0] is not None]
            if refs and max(refs)[0] >= value:
                best, name = max(refs)
                beaten.append(f"{metric} {value:.3f} <= {name.replace('_', ' ')} {best:.3f}")
        if beaten:
            out.append(f"note: {scope}: no better than a constant answer on {'; '.join(beaten)}")
    return out


def cmd_convert(args: argparse.Namespace) -> int:
    """Convert an original LLaVA checkpoint."""
    from evaluation.items import EvaluationError
    from evaluation.llava_convert import convert_llava

    try:
        report = convert_llava(args.src, args.clip_dir, args.out)
    except (EvaluationError, OSError) as exc:
        return fail(str(exc))
    if args.json:
        _print(report)
    else:
        print(f"converted {report['tensors']} tensors from {args.src} (+ CLIP {args.clip_dir}) to {args.out}")
    return 0
