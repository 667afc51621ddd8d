"""Honest references: every evaluation scores always-"No", always-"Yes" and the majority label beside the run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from evaluation.items import SplitPart, load_items
from evaluation.metrics import REFERENCE_ANSWERS, is_decisive
from explorer.cli import main
from store import Store


def _answers(eval_root: Path, tmp_path: Path, answer: str) -> tuple[Path, list]:
    with Store.open(eval_root / "store.duckdb") as st:
        items = load_items(st, SplitPart("ev", "test"))
    path = tmp_path / "a.jsonl"
    path.write_text("".join(json.dumps({"question_id": it.qa_id, "text": answer}) + "\n" for it in items))
    return path, items


def test_eval_json_has_the_references_and_the_decisive_items(eval_root: Path, tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    path, items = _answers(eval_root, tmp_path, "No, the cube slipped.")  # a run that always says "No"
    assert main(["predict", str(eval_root), "--predictor", f"jsonl:{path}", "--split", "ev:test",
                 "--name", "nope"]) == 0
    capsys.readouterr()
    assert main(["eval", str(eval_root), "--run", "nope", "--json", "--no-cosine"]) == 0
    out = json.loads(capsys.readouterr().out)
    n, noes = len(items), sum(it.label == "no" for it in items)
    decisive = [it for it in items if is_decisive(it)]
    assert 0 < len(decisive) < n and all(it.label == "yes" or it.names_failure for it in decisive)
    refs = out["references"]
    assert set(refs) == {"always_no", "always_yes", "majority"}
    assert refs["always_no"]["overall"]["binary"] == pytest.approx(noes / n)
    assert refs["always_yes"]["overall"]["binary"] == pytest.approx(1 - noes / n)
    majority = "always_no" if noes >= n - noes else "always_yes"
    assert refs["majority"]["overall"] == refs[majority]["overall"]
    assert out["overall"]["binary"] == pytest.approx(refs["always_no"]["overall"]["binary"])  # it is always "No"
    # The decisive items: the "yes" pairs and the first failed sub-tasks only.
    assert out["decisive"]["n"] == len(decisive)
    dec_noes = sum(it.label == "no" for it in decisive)
    assert out["decisive"]["binary"] == pytest.approx(dec_noes / len(decisive))
    assert refs["always_no"]["decisive"]["binary"] == pytest.approx(dec_noes / len(decisive))
    assert refs["always_yes"]["decisive"]["binary"] == pytest.approx(1 - dec_noes / len(decisive))
    # Per scope too, and the constant answers are named in the settings.
    for ftype, row in out["by_failure_type"].items():
        assert refs["always_no"]["by_failure_type"][ftype]["n"] == row["n"]
    assert out["settings"]["references"]["answers"]["always_no"] == REFERENCE_ANSWERS["no"]
    assert out["settings"]["references"]["majority_label"] in ("yes", "no")
    assert refs["always_no"]["overall"]["failure_type_acc"] == 0.0  # a constant names no failure type
    # The existing keys are unchanged.
    assert {"run", "predictor", "model", "n", "missing_predictions", "overall", "by_failure_type", "by_failure_mode",
            "by_task", "by_split_part", "settings"} <= set(out)
    # The table shows the references beside the figures, and says the run is no better than one.
    assert main(["eval", str(eval_root), "--run", "nope", "--no-cosine"]) == 0
    text = capsys.readouterr().out
    assert 'always "No"' in text and 'always "Yes"' in text and "majority label" in text
    assert "decisive" in text and "binary No/Yes/maj" in text
    assert "note: overall: no better than a constant answer on binary" in text
    report = Path(out["report"]).read_text()
    assert "## Decisive items" in report and 'ref: always "No"' in report
