"""Users, roles and assignment queues: the library and the ``users`` / ``assign`` verbs on a real store."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter

import pytest

from annotations import assignments, corrections, users
from annotations.users import PermissionDenied
from store import Store
from tests.annotations.curation_factory import Dataset


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "explorer", *args], capture_output=True, text=True, timeout=120)


def test_users_verbs_print_the_token_once_and_store_only_its_digest(store: Store, dataset: Dataset) -> None:
    store.close()
    root = str(dataset.root)
    added = _cli("users", root, "add", "alice", "--role", "annotator")
    assert added.returncode == 0, added.stderr
    token = added.stdout.strip().split()[-1]
    assert len(token) >= 32 and added.stdout.count(token) == 1 and token not in added.stderr
    assert _cli("users", root, "add", "alice", "--role", "viewer").returncode == 2  # exists
    bad = _cli("users", root, "add", "bob", "--role", "boss")
    assert bad.returncode == 2 and "invalid choice" in bad.stderr
    assert _cli("users", root, "add", "rita", "--role", "reviewer").returncode == 0
    listed = _cli("users", root, "list")
    assert listed.returncode == 0 and token not in listed.stdout
    assert [line.split("\t")[:2] for line in listed.stdout.splitlines()] == [["alice", "annotator"], ["rita", "reviewer"]]
    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as st:
        assert users.authenticate(st, token).name == "alice"
        assert users.authenticate(st, token[:-1] + ("x" if token[-1] != "x" else "y")) is None
        digests = [d for (d,) in st.sql("SELECT token_sha256 FROM users").rows]
        assert users.token_digest(token) in digests and token not in digests
    removed = _cli("users", root, "remove", "alice")
    assert removed.returncode == 0
    assert _cli("users", root, "remove", "alice").returncode == 2
    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as st:
        assert users.authenticate(st, token) is None
        assert [u.name for u in users.list_users(st)] == ["rita"]


def test_roles_decide_what_may_be_written(store: Store, dataset: Dataset) -> None:
    qa = dataset.qa[0]
    state = corrections.get_label(store, qa.qa_id)
    with pytest.raises(PermissionDenied, match="viewer"):
        corrections.edit(store, qa.qa_id, author="v", role="viewer", base_revision=0, label="no")
    with pytest.raises(PermissionDenied):
        corrections.accept(store, qa.qa_id, author="a", role="annotator", base_revision=0)
    with pytest.raises(PermissionDenied):
        corrections.bulk_review(store, [qa.qa_id], action="reject", author="a", role="annotator")
    with pytest.raises(PermissionDenied):
        corrections.adjudicate(store, qa.qa_id, author="a", role="annotator", label=state.label,
                               failure_type=state.failure_type, explanation=state.explanation)
    assert store.sql("SELECT count(*) FROM annotation_event").rows == [(0,)]
    agreed = corrections.annotate(store, qa.qa_id, author="a", role="annotator", base_revision=0, label=state.label,
                                  failure_type=state.failure_type, explanation=state.explanation)
    assert agreed.revision == 1 and agreed.status == "accepted"  # the generator's values, recorded
    reviewed = corrections.accept(store, qa.qa_id, author="r", role="reviewer", base_revision=1)
    assert reviewed.updated_by == "r"
    assert users.can_edit("annotator") and not users.can_edit("viewer")
    assert users.can_review("admin") and not users.can_review("annotator") and users.can_adjudicate("reviewer")


def test_plan_is_deterministic_balanced_and_distinct() -> None:
    ids = [f"{i:016x}" for i in range(31)]
    team = ["ann", "bob", "cid"]
    first = assignments.plan(list(reversed(ids)), team, overlap=2)
    assert first == assignments.plan(ids, team, overlap=2)
    sizes = [len(q) for q in first.values()]
    assert sum(sizes) == 62 and max(sizes) - min(sizes) <= 1
    holders = Counter(q for queue in first.values() for q in queue)
    assert set(holders) == set(ids) and set(holders.values()) == {2}
    assert all(len(set(queue)) == len(queue) for queue in first.values())  # two distinct users per pair
    assert assignments.plan(ids, team, overlap=1, limit=5) == {"ann": ids[0:5:3], "bob": ids[1:5:3], "cid": ids[2:5:3]}
    for bad in (0, 4):
        with pytest.raises(assignments.AssignmentError, match="overlap"):
            assignments.plan(ids, team, overlap=bad)


def test_assign_verb_makes_queues_and_refuses_bad_filters(store: Store, dataset: Dataset) -> None:
    for name, role in (("ann", "annotator"), ("bob", "annotator"), ("val", "viewer")):
        users.add_user(store, name, role=role)
    store.close()
    root = str(dataset.root)
    ok = _cli("assign", root, "--name", "b1", "--where", "task = 'stack_blocks' AND label = 'no'", "--to", "ann,bob",
              "--overlap", "2", "--limit", "7")
    assert ok.returncode == 0, ok.stderr
    assert "7 QA pairs" in ok.stdout
    for where, why in (("nosuch_column = 1", "nosuch_column"), ("1=1) UNION SELECT 1 FROM (SELECT", "not a valid"),
                       ("label = 'no'; DELETE FROM qa", "not a valid"), ("task = 'none_such'", "matches no QA pair")):
        bad = _cli("assign", root, "--name", "b2", "--where", where, "--to", "ann")
        assert bad.returncode == 2 and why in bad.stderr and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
    assert "viewer" in _cli("assign", root, "--name", "b3", "--where", "true", "--to", "val").stderr
    assert "no user 'zed'" in _cli("assign", root, "--name", "b3", "--where", "true", "--to", "zed").stderr
    assert "exists" in _cli("assign", root, "--name", "b1", "--where", "true", "--to", "ann").stderr
    with Store.open(dataset.root / "store.duckdb", root=dataset.root) as st:
        assert st.sql("SELECT count(*) FROM qa").rows == [(len(dataset.qa),)]  # the filters wrote nothing
        want = sorted(q.qa_id for q in dataset.qa if q.task == "stack_blocks" and q.label == "no")[:7]
        ann = assignments.queue(st, "b1", "ann")
        assert [q for q, _ in ann] == want and [q for q, _ in assignments.queue(st, "b1", "bob")] == want
        state = corrections.get_label(st, want[0])
        corrections.annotate(st, want[0], author="ann", base_revision=state.revision, label="yes",
                             failure_type=state.failure_type, explanation=state.explanation)
        corrections.edit(st, want[1], author="someone-else", base_revision=0, label="yes")  # not assigned: not done
    status = _cli("assign", root, "--status")
    assert status.returncode == 0
    assert status.stdout.splitlines() == ["b1\tann\tassigned 7\tdone 1\tremaining 6",
                                          "b1\tbob\tassigned 7\tdone 0\tremaining 7"]
