"""Consistency checks over curated labels and the generator's metadata."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from annotations import corrections as C
from annotations.checks import RULES, latest_findings, named_failure_types, run_checks, type_mismatch
from explorer.cli import main
from failgen_core.qa.templates import FAILURE_TYPES, AnswerContext, load_templates
from store import QAFilter, Store
from tests.annotations.curation_factory import Dataset

SUBTASKS = ["pick up the red block", "turn the knob", "let go of the cube", "lift it 10 cm along the x axis"]


def _contexts() -> list[tuple[str, AnswerContext]]:
    out = []
    for ftype in FAILURE_TYPES:
        for sign in (1, -1):
            params = {"fail_after": 5, "delta_m": 0.05 * sign, "delta_rad": 0.6 * sign, "previous_keyframe": 0,
                      "pair": [0, 1], "original": "cube", "alternative": "block", "object": "cube"}
            for k in (1, 2):
                out.append((ftype, AnswerContext(subtask_text=SUBTASKS[k], object="cube", params=params,
                                                 subtask_texts=SUBTASKS, subtask=k, failed_subtask=k)))
    return out


@pytest.mark.parametrize("variant", ["terse", "descriptive"])
def test_every_default_template_names_its_own_failure_type_and_no_other(variant: str) -> None:
    templates = load_templates()
    for ftype, ctx in _contexts():
        text = templates.answer(label="no", failure_type=ftype, context=ctx, variant=variant)
        assert named_failure_types(text, mask_subtasks=True) == {ftype}, text
        assert ftype in named_failure_types(text)
        assert type_mismatch(text, ftype) is None
        others = [t for t in FAILURE_TYPES if t != ftype]
        assert all(type_mismatch(text, t) for t in others), text  # clearly names another type


@pytest.mark.parametrize("variant", ["terse", "descriptive"])
def test_success_and_after_failure_answers_name_no_type(variant: str) -> None:
    templates = load_templates()
    for k in range(1, 4):
        ctx = AnswerContext(subtask_text=SUBTASKS[k], subtask_texts=SUBTASKS, subtask=k, failed_subtask=0)
        after = templates.answer(label="no", failure_type="slip", context=ctx, variant=variant)
        ok = templates.answer(label="yes", failure_type="none", context=ctx, variant=variant)
        for ftype in FAILURE_TYPES:  # sub-task texts ("let go of the cube") do not count
            assert type_mismatch(after, ftype) is None, after
            assert type_mismatch(ok, ftype) is None, ok


def _qa(dataset: Dataset, ftype: str, where: str) -> str:
    ep = next(e for e in dataset.episodes if e.failure_type == ftype and (e.failed_subtask or 0) >= 1)
    for q in dataset.qa:
        if q.episode_id != ep.episode_id:
            continue
        k, f = q.subtask, ep.failed_subtask
        if (where == "at" and k == f) or (where == "before" and f is not None and k < f) or \
                (where == "any" and f is None):
            return q.qa_id
    raise AssertionError("no such QA pair")


def test_generated_dataset_is_clean(store: Store) -> None:
    report = run_checks(store)
    assert report.findings == () and report.checked == 108 and report.check_run == 1
    assert latest_findings(store) == []


def test_each_rule_flags_its_contradiction(store: Store, dataset: Dataset) -> None:
    at_grasp = _qa(dataset, "grasp", "at")
    before_slip = _qa(dataset, "slip", "before")
    nominal = next(q.qa_id for q in dataset.qa if q.failure_type == "none")
    rejected = _qa(dataset, "slip", "at")
    C.edit(store, at_grasp, author="a", base_revision=0, label="yes", explanation="Yes, it succeeded.")
    C.edit(store, before_slip, author="a", base_revision=0, label="no",
           explanation="No, the gripper's yaw was off by 20 degrees.")
    C.edit(store, nominal, author="a", base_revision=0, label="no")  # text still says "Yes, ..."
    s = C.edit(store, rejected, author="a", base_revision=0, label="yes")  # contradicts, but then rejected
    C.reject(store, rejected, author="a", base_revision=s.revision)
    grid_missing = next(q for q in dataset.qa if q.failure_type == "grasp" and q.qa_id != at_grasp)
    (dataset.root / grid_missing.grid_path).unlink()
    grid_bad = next(q for q in dataset.qa if q.failure_type == "slip" and q.qa_id not in (before_slip, rejected))
    path = dataset.root / grid_bad.grid_path
    path.write_bytes(path.read_bytes()[:-10])  # truncated PNG

    report = run_checks(store)
    got = {(f.rule, f.qa_id) for f in report.findings}
    assert got == {
        ("yes_after_failure", at_grasp),
        ("no_before_failure", before_slip),
        ("explanation_type_mismatch", before_slip),
        ("no_on_nominal", nominal),
        ("answer_label_mismatch", nominal),
        ("grid_missing", grid_missing.qa_id),
        ("grid_unreadable", grid_bad.qa_id),
    }
    assert report.checked == 107  # the rejected pair is not checked
    msg = {f.rule: f.message for f in report.findings}
    assert "names failure type rotation_z but the episode's failure type is slip" in msg["explanation_type_mismatch"]
    assert "truncated" in msg["grid_unreadable"] and grid_bad.grid_path in msg["grid_unreadable"]
    # Stored, so the UI can filter on them.
    assert [f.qa_id for f in latest_findings(store, rule="yes_after_failure")] == [at_grasp]
    page = store.page(QAFilter(finding_rule="grid_missing"))
    assert [r["qa_id"] for r in page.rows] == [grid_missing.qa_id]
    # A later clean run supersedes the findings.
    (dataset.root / grid_missing.grid_path).write_bytes(path.read_bytes())
    again = run_checks(store, rules=["grid_missing"])
    assert again.check_run == 2 and again.findings == ()
    assert latest_findings(store) == [] and store.page(QAFilter(finding_rule="grid_missing")).rows == []


def test_full_image_mode_decodes(store: Store, dataset: Dataset) -> None:
    q = dataset.qa[0]
    path = dataset.root / q.grid_path
    data = bytearray(path.read_bytes())
    data[40:60] = b"\x00" * 20  # corrupt the middle, keep header and trailer
    path.write_bytes(bytes(data))
    assert run_checks(store, images="quick", save=False).findings == ()
    [finding] = run_checks(store, images="full", save=False).findings
    assert (finding.rule, finding.qa_id) == ("grid_unreadable", q.qa_id)
    assert run_checks(store, images="skip", save=False).findings == ()
    with pytest.raises(ValueError, match="unknown rule"):
        run_checks(store, rules=["nope"])


def test_cli_check_json(store: Store, dataset: Dataset, capsys) -> None:
    q = dataset.qa[0]
    (dataset.root / q.grid_path).unlink()
    store.close()
    root = str(dataset.root)
    assert main(["check", root, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["counts"]["grid_missing"] == 1 and set(out["counts"]) == set(RULES)
    assert out["findings"] == [{"rule": "grid_missing", "qa_id": q.qa_id, "message": f"grid image not found: {q.grid_path}"}]
    assert main(["check", root, "--strict"]) == 1
    captured = capsys.readouterr()
    assert q.qa_id in captured.out and "1 findings" in captured.err
    assert main(["check", root, "--rules", "bogus"]) == 2
    assert main(["check", str(Path(root) / "nope")]) == 2


def test_quoted_paraphrases_of_the_task_do_not_name_a_failure_type() -> None:
    from annotations.checks import type_mismatch

    text = ("No, the robot could not move the gripper away from the lid because it had already failed to "
            "swing the lid fully open and let go.")
    paraphrase = "swing the lid fully open and let go"
    assert type_mismatch(text, "rotation_z") is not None  # "let go" reads as a slip without the recipe
    assert type_mismatch(text, "rotation_z", [paraphrase]) is None
    assert type_mismatch("No, the red bar slipped out of the gripper.", "rotation_z", [paraphrase]) is not None
