"""Suspect labels: grouped folds, planted contradictions, idempotent runs, find similar, the CLI verbs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from annotations.corrections import Change, apply_changes
from evaluation.items import load_items
from evaluation.suspects import model as suspects_model
from evaluation.suspects.model import episode_folds, out_of_fold
from evaluation.suspects.run import run_suspects
from evaluation.suspects.signals import SuspectsError
from explorer.cli import main
from explorer.commands.suspects import check_findings
from failgen_core.grid import save_grid_png
from store import Store
from store.suspects import SuspectError, neighbours, suspect_rows

FAST = {"folds": 2, "epochs": 1, "embed_text": False}


def test_episode_folds_keep_each_episode_in_one_fold() -> None:
    episodes = [f"ep{i // 3}" for i in range(60)]  # 20 episodes of 3 pairs
    fold = episode_folds(episodes, 5, seed=3)
    for ep in set(episodes):
        assert len({int(f) for e, f in zip(episodes, fold, strict=True) if e == ep}) == 1
    assert sorted(set(fold.tolist())) == [0, 1, 2, 3, 4]
    assert (episode_folds(episodes, 5, seed=3) == fold).all()
    with pytest.raises(SuspectsError, match="cannot fill 5 folds"):
        episode_folds(["a", "a", "b"], 5, seed=0)


def test_out_of_fold_never_scores_a_pair_with_a_model_that_saw_its_episode(
        eval_store: Store, monkeypatch: pytest.MonkeyPatch) -> None:
    items = load_items(eval_store)
    calls: list[tuple[str, set[int]]] = []
    real_fit, real_probs = suspects_model.fit_network, suspects_model.class_probabilities

    def fit(x, pos, y, **kw):  # noqa: ANN001, ANN003, ANN202 - a spy with the real signature
        calls.append(("fit", set(x[:, 0, 0, 0].long().tolist())))
        return real_fit(x, pos, y, **kw)

    def probs(model, x, pos, **kw):  # noqa: ANN001, ANN003, ANN202
        calls.append(("predict", set(x[:, 0, 0, 0].long().tolist())))
        return real_probs(model, x, pos, **kw)

    real_tensors = suspects_model.item_tensors

    number = {e: i for i, e in enumerate(sorted({it.episode_id for it in items}))}

    def tensors(its, **kw):  # noqa: ANN001, ANN003, ANN202 - mark each pair's input with its episode's number
        x, pos = real_tensors(its, **kw)
        x[:, 0, 0, 0] = torch_tensor([number[it.episode_id] for it in its])
        return x, pos

    monkeypatch.setattr(suspects_model, "fit_network", fit)
    monkeypatch.setattr(suspects_model, "class_probabilities", probs)
    monkeypatch.setattr(suspects_model, "item_tensors", tensors)
    oof = out_of_fold(items, folds=3, seed=1, settings=suspects_model.BaselineSettings(epochs=1, seed=1))
    assert [c[0] for c in calls] == ["fit", "predict"] * 3
    for (_, trained), (_, scored) in zip(calls[::2], calls[1::2], strict=True):
        assert scored and not trained & scored
    assert oof.probs.shape == (len(items), len(suspects_model.CLASSES))
    assert np.allclose(oof.probs.sum(1), 1.0, atol=1e-4)


def torch_tensor(values: list[int]):  # noqa: ANN201 - torch is imported lazily, like the baseline does
    import torch

    return torch.tensor(values, dtype=torch.uint8)


def _plant_yes_after_failure(st: Store) -> str:
    items = load_items(st)
    target = next(it for it in items if it.label == "no" and it.names_failure)
    apply_changes(st, [Change(qa_id=target.qa_id, action="edit", label="yes")], author="test")
    return target.qa_id


def test_a_planted_contradiction_reaches_the_top_5_percent(eval_store: Store) -> None:
    planted = _plant_yes_after_failure(eval_store)
    report = run_suspects(eval_store, findings=check_findings(eval_store), seed=0, **FAST)
    top = [r.qa_id for r in report.rows[: max(1, len(report.rows) // 20)]]
    assert planted in top
    row = next(r for r in report.rows if r.qa_id == planted)
    assert any(r.startswith("rules: yes_after_failure") for r in row.reasons)
    assert row.signals["rules"] > 0.9 and row.score > 0.9


def test_suspects_runs_are_idempotent_per_seed_and_folds(eval_store: Store) -> None:
    first = run_suspects(eval_store, seed=4, **FAST)
    again = run_suspects(eval_store, seed=4, **FAST)
    other = run_suspects(eval_store, seed=5, **FAST)
    assert first.run.run_id == again.run.run_id != other.run.run_id
    runs = eval_store.sql("SELECT name, pairs FROM suspect_run ORDER BY name").rows
    assert runs == [("suspects-f2-s4", first.run.pairs), ("suspects-f2-s5", other.run.pairs)]
    stored = suspect_rows(eval_store, run="suspects-f2-s4")
    assert [(r.qa_id, r.score) for r in stored] == [(r.qa_id, r.score) for r in first.rows]
    assert [(r.qa_id, r.score) for r in again.rows] == [(r.qa_id, r.score) for r in first.rows]
    n = eval_store.sql("SELECT count(*) FROM suspect_score").rows[0][0]
    assert n == first.run.pairs + other.run.pairs


def _add_duplicate(st: Store) -> tuple[str, str]:
    """Give one pair a grid of its own and a second pair (new id) with the same grid, question and answer."""
    qa_id, grid_path = st.sql("SELECT qa_id, grid_path FROM qa ORDER BY qa_id LIMIT 1").rows[0]
    path = st.resolve_path(grid_path)
    from PIL import Image

    with Image.open(path) as img:
        grid = np.asarray(img.convert("RGB")).copy()
    grid[grid == 120] = np.random.default_rng(0).integers(0, 255, int((grid == 120).sum()), dtype=np.uint8)
    save_grid_png(grid, path)
    dup = "ffffffffffffffff"
    with st.transaction() as cur:
        cur.execute("INSERT INTO qa SELECT * REPLACE (? AS qa_id) FROM qa WHERE qa_id = ?", [dup, qa_id])
    return qa_id, dup


def test_similar_returns_a_pairs_own_duplicate_first(eval_store: Store) -> None:
    qa_id, dup = _add_duplicate(eval_store)
    run_suspects(eval_store, seed=0, folds=2, epochs=1)
    by_grid = neighbours(eval_store, qa_id, by="grid", k=5)
    assert by_grid[0].qa_id == dup and by_grid[0].similarity == pytest.approx(1.0, abs=1e-4)
    assert qa_id not in [n.qa_id for n in by_grid] and len(by_grid) == 5
    assert [n.similarity for n in by_grid] == sorted((n.similarity for n in by_grid), reverse=True)
    by_text = neighbours(eval_store, qa_id, by="text", k=5)
    assert by_text[0].qa_id == dup and by_text[0].explanation == by_grid[0].explanation
    with pytest.raises(SuspectError, match="no QA pair 'nope'"):
        neighbours(eval_store, "nope")


def test_suspects_and_similar_cli(eval_root: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["similar", str(eval_root), "--qa", "x"]) == 2
    assert "no QA pair 'x'" in capsys.readouterr().err
    with Store.open(eval_root / "store.duckdb") as st:
        planted = _plant_yes_after_failure(st)
    assert main(["suspects", str(eval_root), "--folds", "2", "--epochs", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["run"] == "suspects-f2-s0" and out["pairs"] == len(out["suspects"])
    first = out["suspects"][0]
    assert set(first) >= {"qa_id", "score", "reasons"} and first["qa_id"] == planted and first["reasons"]
    assert [s["rank"] for s in out["suspects"]] == list(range(1, out["pairs"] + 1))
    assert main(["suspects", str(eval_root), "--folds", "2", "--epochs", "1", "--top", "3"]) == 0
    text = capsys.readouterr().out
    assert "suspects run suspects-f2-s0" in text and planted in text
    assert main(["similar", str(eval_root), "--qa", planted, "--k", "3", "--json"]) == 0
    sim = json.loads(capsys.readouterr().out)
    assert sim["by"] == "grid" and len(sim["similar"]) == 3 and {"label", "similarity"} <= set(sim["similar"][0])
    assert main(["similar", str(eval_root), "--qa", planted, "--by", "text", "--k", "2"]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == 2
    assert main(["similar", str(eval_root), "--qa", "nope"]) == 2
    assert "no QA pair 'nope'" in capsys.readouterr().err
    assert main(["suspects", str(eval_root), "--folds", "1"]) == 2
    assert "--folds must be 2 or more" in capsys.readouterr().err
    out_dir = tmp_path / "exp"
    assert main(["export", str(eval_root), "--format", "llava", "--split", "ev", "--out", str(out_dir),
                 "--images", "none", "--exclude-suspects", "5"]) == 0
    manifest = json.loads((out_dir / "manifest.json").read_text())
    assert sum(manifest["left_out"]["suspects"].values()) == 5
    exported = {row["id"] for part in ("train", "test") if (out_dir / f"{part}.json").exists()
                for row in json.loads((out_dir / f"{part}.json").read_text())}
    assert planted not in exported


def test_text_against_metadata_flags_contradictions_only() -> None:
    from evaluation.answers import answer_parser
    from evaluation.items import EvalItem
    from evaluation.suspects.textmeta import EpisodeMeta, metadata_confirms, text_signal
    from failgen_core.qa.templates import load_templates

    question = "The robot has just carried out sub-task 2 of 3. Did the robot successfully grasp the red bar? " \
               "Answer yes or no, and if not, explain why."

    def item(qa_id: str, explanation: str, *, label: str = "no", failure_type: str = "grasp") -> EvalItem:
        return EvalItem(qa_id, "ep", "pick_and_lift", 1, question, label, failure_type, explanation, Path("g.png"),
                        ("front",), None, names_failure=label == "no")

    meta = {"ep": EpisodeMeta("grasp", 1, frozenset({"red bar"}), {})}
    good = "No, the gripper reached the red bar but never closed its fingers: it stayed open, so it failed to grasp the red bar."
    items = [
        item("ok", good),
        item("word", good.replace("No,", "Yes,", 1)),
        item("type", good, failure_type="slip"),
        item("subtask", good.replace("failed to grasp the red bar", "failed to open the drawer")),
        item("object", good.replace("reached the red bar", "reached the blue peg")),
    ]
    sig = text_signal(items, meta, parser=answer_parser(load_templates(None)),
                      all_objects=frozenset({"red bar", "blue peg"}))
    assert "ok" not in sig.scores and set(sig.scores) == {"word", "type", "subtask", "object"}
    assert "answers 'yes'" in sig.reasons["word"][0] and "recorded grasp" in sig.reasons["type"][0]
    assert "open the drawer" in sig.reasons["subtask"][0] and "blue peg" in sig.reasons["object"][0]
    assert metadata_confirms(items[0], meta["ep"]) and not metadata_confirms(items[2], meta["ep"])
