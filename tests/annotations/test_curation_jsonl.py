"""Corrections JSONL: import with bad lines reported by number, export, round trip between stores."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from annotations import corrections as C
from annotations.jsonl import export_corrections, import_corrections
from explorer.cli import main
from store import Store
from tests.annotations.curation_factory import Dataset


def _ids(dataset: Dataset, n: int) -> list[str]:
    return [q.qa_id for q in dataset.qa if q.label == "no"][:n]


def test_import_reports_bad_lines_with_numbers_and_applies_the_rest(store: Store, dataset: Dataset,
                                                                     tmp_path: Path) -> None:
    a, b, c = _ids(dataset, 3)
    lines = [
        json.dumps({"qa_id": a, "label": "yes", "explanation": "Yes, it succeeded.", "author": "tool"}),  # 1 ok
        "{not json",  # 2
        "",  # blank: skipped, not counted
        json.dumps(["a", "list"]),  # 4
        json.dumps({"label": "no"}),  # 5 no qa_id
        json.dumps({"qa_id": "0000000000000000", "label": "no"}),  # 6 unknown pair
        json.dumps({"qa_id": b, "label": "perhaps"}),  # 7 bad label
        json.dumps({"qa_id": b, "explanation": "x" * 2001}),  # 8 too long
        json.dumps({"qa_id": b, "failure_type": "explosion"}),  # 9 unknown type
        json.dumps({"qa_id": b}),  # 10 nothing to apply
        json.dumps({"qa_id": b, "action": "reject", "note": "duplicate grid"}),  # 11 ok
        json.dumps({"qa_id": c, "new_failure_type": "slip", "new_explanation": "No, it\x00 slipped."}),  # 12 ok
        json.dumps({"qa_id": c, "action": "frobnicate"}),  # 13 unknown action
    ]
    path = tmp_path / "fix.jsonl"
    path.write_text("\n".join(lines) + "\n")
    report = import_corrections(store, path, author="importer")
    assert [e.line for e in report.errors] == [2, 4, 5, 6, 7, 8, 9, 10, 13]
    messages = {e.line: e.message for e in report.errors}
    assert "invalid JSON" in messages[2] and "JSON object" in messages[4] and "qa_id" in messages[5]
    assert "unknown QA pair" in messages[6] and "2,000" in messages[8] and "explosion" in messages[9]
    assert (report.applied, report.unchanged, report.lines) == (3, 0, 12)
    sa, sb, sc = (C.get_label(store, x) for x in (a, b, c))
    assert (sa.label, sa.status, sa.updated_by) == ("yes", "corrected", "tool")
    assert sb.status == "rejected" and C.history(store, b)[0].note == "duplicate grid"
    assert (sc.failure_type, sc.explanation, sc.updated_by) == ("slip", "No, it slipped.", "importer")
    assert {e.action for x in (a, b, c) for e in C.history(store, x)} == {"import"}
    # Importing the same file again changes nothing.
    again = import_corrections(store, path, author="importer")
    assert (again.applied, again.unchanged) == (0, 3)


def test_strict_import_refuses_stale_base_revisions(store: Store, dataset: Dataset, tmp_path: Path) -> None:
    a, b = _ids(dataset, 2)
    s = C.edit(store, a, author="alice", base_revision=0, explanation="No, edited.")
    lines = [json.dumps({"qa_id": a, "label": "yes", "base_revision": 0}),
             json.dumps({"qa_id": b, "label": "yes", "base_revision": 0}),
             json.dumps({"qa_id": a, "explanation": "No, later.", "base_revision": s.revision})]
    report = import_corrections(store, lines, author="x", strict=True)
    assert [(e.line, "conflict" in e.message) for e in report.errors] == [(1, True)]
    assert report.applied == 2
    assert C.get_label(store, a).explanation == "No, later." and C.get_label(store, a).label == "no"


def test_export_then_import_into_another_store_round_trips_the_labels(store: Store, dataset: Dataset,
                                                                      tmp_path: Path) -> None:
    a, b, c = _ids(dataset, 3)
    s = C.edit(store, a, author="alice", base_revision=0, label="yes", explanation="Yes, fine.")
    C.reject(store, b, author="bob", base_revision=0)
    s = C.edit(store, c, author="carol", base_revision=0, explanation="No, wrong.")
    C.undo(store, c, author="carol", base_revision=s.revision)
    out = tmp_path / "events.jsonl"
    assert export_corrections(store, out) == 4
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["action"] for r in rows] == ["edit", "reject", "edit", "undo"]
    assert rows[0]["created_at"].endswith("Z") and rows[0]["old_label"] == "no"
    assert export_corrections(store, tmp_path / "latest.jsonl", latest_only=True) == 3

    other_root = tmp_path / "copy"
    shutil.copytree(dataset.root, other_root, ignore=shutil.ignore_patterns("store.duckdb*"))
    with Store.open(other_root / "store.duckdb", root=other_root) as other:
        other.ingest()
        report = import_corrections(other, out, author="sync")
        assert report.errors == () and report.applied == 4
        for qa_id in (a, b, c):
            mine, theirs = C.get_label(store, qa_id), C.get_label(other, qa_id)
            assert (mine.values, mine.status) == (theirs.values, theirs.status)
        assert C.get_label(other, a).updated_by == "alice"


def test_cli_corrections_import_and_export(store: Store, dataset: Dataset, tmp_path: Path, capsys) -> None:
    a = _ids(dataset, 1)[0]
    store.close()
    path = tmp_path / "in.jsonl"
    path.write_text(json.dumps({"qa_id": a, "label": "yes"}) + "\n{bad\n")
    root = str(dataset.root)
    assert main(["corrections", "import", root, str(path), "--author", "cli"]) == 1
    err = capsys.readouterr().err
    assert f"{path}:2: invalid JSON" in err and "1 applied" in err
    out = tmp_path / "out.jsonl"
    assert main(["corrections", "export", root, str(out)]) == 0
    [line] = out.read_text().splitlines()
    assert json.loads(line)["author"] == "cli"
    assert main(["corrections", "import", root, str(tmp_path / "missing.jsonl")]) == 2
    assert "failatlas: error: no such file" in capsys.readouterr().err
