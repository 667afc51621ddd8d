"""Score predictions on a held-out task: the CPU baseline and a model's JSONL answers, then pandas.

Generates a tiny dataset (two tasks), indexes it, holds one task out for testing, trains the
baseline briefly, imports a LLaVA ``model_vqa``-style answers file, evaluates both runs (binary
success, AHA ROUGE-L, failure-type accuracy; cosine with ``--cosine``) and joins items, predictions
and per-item scores as pandas DataFrames for a notebook.

    python examples/03_evaluate_predictions.py --out data/example03 --image-size 32
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from annotations.splits import create_split
from evaluation.items import SplitPart, load_items
from evaluation.pipeline import evaluate_run, predict_run, train_predict_eval
from failgen_core.generation import GenerationOptions, run_generation
from store import Store


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("data/example03"))
    parser.add_argument("--image-size", type=int, default=64)
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--cosine", action="store_true", help="also score embedding similarity (loads MiniLM)")
    args = parser.parse_args()
    root = args.out.resolve()
    summary = run_generation(GenerationOptions(root=root, tasks=("push_button", "pick_and_lift"), seeds=2,
                                               types=("grasp", "translation_z", "slip"), image_size=args.image_size))
    print(summary.line())
    with Store.open(root / "store.duckdb", root=root) as st:
        st.ingest()
        create_split(st, "ex03", heldout_tasks=["pick_and_lift"], val_percent=0)

        # 1. The baseline: train on the train part, predict and score the held-out test part.
        result = train_predict_eval(st, split="ex03", train_part="train", test_part="test", epochs=args.epochs,
                                    run_name="baseline", cosine=args.cosine)
        print("baseline:", json.dumps(result.evaluation.summary()["overall"]))

        # 2. Answers from any VLM as LLaVA model_vqa JSONL (question_id = the qa_id, as the vqa export writes it).
        items = load_items(st, SplitPart("ex03", "test"))
        answers = root / "always_yes.jsonl"
        answers.write_text("".join(json.dumps({"question_id": it.qa_id, "text": "Yes, the robot did it."}) + "\n"
                                   for it in items))
        imported = predict_run(st, predictor=f"jsonl:{answers}", split=SplitPart("ex03", "test"), name="always-yes")
        print(f"always-yes: imported {imported.stored} answers, {len(imported.problems)} problem(s)")
        print("always-yes:", json.dumps(evaluate_run(st, "always-yes", cosine=args.cosine).summary()["overall"]))

        # 3. The same data as pandas DataFrames: items, predictions and per-item scores joined by qa_id.
        run = st.prediction_run("baseline")
        frame = (st.items_to_pandas(split="ex03", part="test")[["qa_id", "task", "label", "failure_type"]]
                 .merge(st.prediction_frame(run.run_id)[["qa_id", "label", "failure_type"]], on="qa_id",
                        suffixes=("", "_pred"))
                 .merge(st.score_frame(run.run_id), on="qa_id"))
        print(frame.groupby("failure_type")[["binary", "rouge_l"]].mean().round(3).to_string())


if __name__ == "__main__":
    main()
