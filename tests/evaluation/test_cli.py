"""The evaluation verbs end to end: train-baseline, predict, eval --json, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from explorer.cli import main


def test_train_predict_eval_cli(eval_root: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ckpt = tmp_path / "m.pt"
    assert main(["train-baseline", str(eval_root), "--split", "ev:train", "--out", str(ckpt), "--epochs", "2",
                 "--json"]) == 0
    trained = json.loads(capsys.readouterr().out)
    assert ckpt.is_file() and trained["items"] > 0 and trained["epochs"] == 2
    assert main(["predict", str(eval_root), "--predictor", f"baseline:{ckpt}", "--split", "ev:test",
                 "--name", "cnn"]) == 0
    assert "run cnn: stored" in capsys.readouterr().out
    assert main(["eval", str(eval_root), "--run", "cnn", "--json", "--no-cosine"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["overall"]) >= {"binary", "rouge_l"} and out["n"] > 0
    assert all("binary" in v for v in out["by_failure_type"].values())
    assert Path(out["report"]).is_file() and Path(out["chart"]).is_file()
    assert main(["eval", str(eval_root), "--run", "cnn", "--no-cosine"]) == 0
    text = capsys.readouterr().out
    assert "overall" in text and "failure_type" in text


def test_eval_json_has_cosine(eval_root: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from evaluation.items import SplitPart, load_items
    from store import Store

    with Store.open(eval_root / "store.duckdb") as st:
        ids = [it.qa_id for it in load_items(st, SplitPart("ev", "test"))][:10]
    answers = tmp_path / "a.jsonl"
    answers.write_text("\n".join(json.dumps({"question_id": q, "text": "Yes, it worked."}) for q in ids) + "\n")
    assert main(["predict", str(eval_root), "--predictor", f"jsonl:{answers}", "--split", "ev:test",
                 "--name", "file"]) == 0
    err = capsys.readouterr().err
    assert "got no answer" in err
    assert main(["eval", str(eval_root), "--run", "file", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert 0.0 <= out["overall"]["cosine"] <= 1.0 and out["missing_predictions"] == out["n"] - 10


def test_cli_errors(eval_root: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eval", str(eval_root), "--run", "ghost", "--json"]) == 2
    assert "no prediction run 'ghost'" in capsys.readouterr().err
    assert main(["predict", str(eval_root), "--predictor", "magic:x", "--split", "ev:test", "--name", "r"]) == 2
    assert "bad predictor 'magic:x'" in capsys.readouterr().err
    assert main(["predict", str(eval_root), "--predictor", "jsonl:/nope.jsonl", "--split", "ev:test", "--name", "r"]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["train-baseline", str(eval_root), "--split", "ev:bogus", "--out", str(tmp_path / "x.pt")]) == 2
    assert "unknown split part 'bogus'" in capsys.readouterr().err
