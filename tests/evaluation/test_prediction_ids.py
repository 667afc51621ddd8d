"""One id rule: a QA id is a string, an integer means its text; the vqa export round-trips through jsonl:."""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest

from annotations.splits import create_split
from explorer.cli import main
from failgen_core.importers import import_llava
from store import Store
from tests.failgen_core.import_factory import LlavaSource, turns

N_ITEMS = 14  # ids 0..13: their string order ("0", "1", "10", ...) differs from their numeric order


def _answer(i: int) -> str:
    return "Yes, the robot did it." if i % 3 == 0 else f"No, the gripper missed object {i}."


@pytest.fixture
def reflect_like(tmp_path: Path) -> Path:
    """An imported LLaVA set whose item ids are integers, as in AHA's REFLECT file; ingested, split 'r'."""
    src = LlavaSource(tmp_path / "src")
    for i in range(N_ITEMS):
        src.add(i, src.image(f"ep{i}.png", colour=(10 * i, 90, 200)), turns(f"Did sub-task {i} succeed?", _answer(i)))
    src.write()
    root = tmp_path / "root"
    import_llava(src.json_path, images=src.images, out=root, name="reflect")
    with Store.open(root / "store.duckdb", root=root) as st:
        assert st.ingest().ok
        create_split(st, "r", val_percent=0)
    return root


def _model_vqa(path: Path, ids: list[object], texts: list[str], *, seed: int = 7) -> Path:
    """model_vqa-style answer lines (question_id, text, answer_id), shuffled."""
    lines = [{"question_id": q, "text": t, "answer_id": f"a{n}", "model_id": "m"} for n, (q, t)
             in enumerate(zip(ids, texts, strict=True))]
    random.Random(seed).shuffle(lines)
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    return path


def _eval(root: Path, predictions: Path, name: str, capsys: pytest.CaptureFixture[str]) -> dict:
    assert main(["predict", str(root), "--predictor", f"jsonl:{predictions}", "--split", "r:train",
                 "--name", name, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["counts"]["unknown"] == 0 and out["counts"]["missing"] == 0, out
    assert main(["eval", str(root), "--run", name, "--json", "--no-cosine"]) == 0
    return json.loads(capsys.readouterr().out)


def test_integer_ids_score_exactly_as_string_ids(reflect_like: Path, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    texts = [_answer(i) for i in range(N_ITEMS)]
    as_int = _eval(reflect_like, _model_vqa(tmp_path / "int.jsonl", list(range(N_ITEMS)), texts), "int", capsys)
    as_str = _eval(reflect_like, _model_vqa(tmp_path / "str.jsonl", [str(i) for i in range(N_ITEMS)], texts, seed=3),
                   "str", capsys)
    assert as_int["overall"]["binary"] == 1.0 and as_int["overall"]["rouge_l"] == pytest.approx(1.0)
    assert as_int["overall"] == as_str["overall"] and as_int["by_failure_type"] == as_str["by_failure_type"]
    with Store.open(reflect_like / "store.duckdb", root=reflect_like) as st:
        run = st.prediction_run("int")
        assert run is not None
        stored = {r.qa_id: r.text for r in st.prediction_frame(run.run_id).itertuples(index=False)}
    assert stored == {str(i): _answer(i) for i in range(N_ITEMS)}  # each answer on its own item


def test_some_unknown_ids_are_counted_and_named_by_line(reflect_like: Path, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "a.jsonl"
    path.write_text(json.dumps({"question_id": 3, "text": "Yes."}) + "\n"
                    + json.dumps({"question_id": 99, "text": "No."}) + "\n")
    assert main(["predict", str(reflect_like), "--predictor", f"jsonl:{path}", "--split", "r:train",
                 "--name", "part"]) == 0
    out, err = capsys.readouterr()
    assert "a.jsonl:2: unknown id 99" in err
    assert "stored 1 predictions" in out and "1 line(s) with an unknown id" in out


def test_a_file_for_other_data_is_a_one_line_error(reflect_like: Path, tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    path = _model_vqa(tmp_path / "other.jsonl", [100 + i for i in range(5)], ["Yes."] * 5)
    assert main(["predict", str(reflect_like), "--predictor", f"jsonl:{path}", "--split", "r:train",
                 "--name", "other"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("failatlas: error: ") and "no line names a QA pair of this part" in err
    assert "other.jsonl" in err and "line 1 id " in err and "internal error" not in err


def test_vqa_export_answers_read_back_to_the_same_items(reflect_like: Path, tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "vqa"
    assert main(["export", str(reflect_like), "--format", "vqa", "--split", "r:train", "--out", str(out)]) == 0
    capsys.readouterr()
    # The exported ground truth itself, through jsonl:.
    truth = _eval(reflect_like, out / "answers_train.jsonl", "truth", capsys)
    assert truth["overall"]["binary"] == 1.0 and truth["n"] == N_ITEMS
    # What LLaVA's model_vqa writes for the questions file: it copies question_id, keeps no qa_id.
    questions = [json.loads(x) for x in (out / "questions_train.jsonl").read_text().splitlines()]
    answers = {json.loads(x)["question_id"]: json.loads(x)["text"]
               for x in (out / "answers_train.jsonl").read_text().splitlines()}
    ids = [q["question_id"] for q in questions]
    model = _eval(reflect_like, _model_vqa(tmp_path / "model.jsonl", ids, [answers[q] for q in ids]), "vqa", capsys)
    assert model["overall"]["binary"] == 1.0 and model["overall"] == truth["overall"]
