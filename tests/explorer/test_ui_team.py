"""The explorer's team views against a real viser server (no browser): a signed-in annotator's
"My queue" (progress, Next / Previous) and a reviewer's adjudication in the pair panel, with the
role checked where the label is written."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from annotations import agreement, assignments, corrections, users
from annotations.text import FAILURE_TYPES
from explorer.ui.adjudication import MERGED
from explorer.ui.app import ExplorerContext, ServerTarget, _sign_in
from explorer.ui.session import ClientSession
from store import Store
from tests.annotations.curation_factory import make_dataset

ROLES = {"alice": "annotator", "bob": "annotator", "rita": "reviewer", "vera": "viewer"}
DISAGREE_AT = (1, 4)  # positions of the batch's queue where bob's version differs from alice's


@pytest.fixture
def team_store(tmp_path: Path) -> Iterator[Store]:
    """18 pairs, four users, a batch of 6 pairs for alice and bob (overlap 2)."""
    ds = make_dataset(tmp_path / "data", tasks=("pick_cube",), seeds=range(2))
    with Store.open(ds.root / "store.duckdb", root=ds.root) as st:
        assert st.ingest().ok
        for name, role in ROLES.items():
            users.add_user(st, name, role=role)
        assignments.create_batch(st, "week1", where="task = 'pick_cube'", users=["alice", "bob"], overlap=2,
                                 limit=6)
        yield st


def _tab(store: Store, server, name: str | None) -> ClientSession:  # noqa: ANN001
    """A tab signed in as ``name`` (as the app does for the user whose token the websocket presented)."""
    ctx = ExplorerContext(store, user="annotator", robot_kind="collision", sign_in=name is not None)
    session = ClientSession(ctx, ServerTarget(server))
    if name is not None:
        user = users.get_user(store, name)
        assert user is not None
        _sign_in(session, user)
    return session


def _queue(store: Store, user: str = "alice") -> list[str]:
    return [q for q, _ in assignments.queue(store, "week1", user)]


def _other(ftype: str) -> str:
    return next(t for t in FAILURE_TYPES if t != ftype)


def _annotate_all(store: Store) -> dict[str, dict[str, tuple[str, str, str]]]:
    """alice keeps every pair's values; bob flips the label at DISAGREE_AT[0] and the failure type at
    DISAGREE_AT[1]. Returns qa_id -> user -> (label, failure type, explanation)."""
    out: dict[str, dict[str, tuple[str, str, str]]] = {}
    for i, qa_id in enumerate(_queue(store)):
        state = corrections.get_label(store, qa_id)
        alice = state.values
        state = corrections.annotate(store, qa_id, author="alice", role="annotator", base_revision=state.revision,
                                     label=alice[0], failure_type=alice[1], explanation=alice[2])
        bob = alice
        if i == DISAGREE_AT[0]:
            bob = ("no" if alice[0] == "yes" else "yes", alice[1], "bob says otherwise")
        elif i == DISAGREE_AT[1]:
            bob = (alice[0], _other(alice[1]), "bob sees another failure")
        corrections.annotate(store, qa_id, author="bob", role="annotator", base_revision=state.revision,
                             label=bob[0], failure_type=bob[1], explanation=bob[2])
        out[qa_id] = {"alice": alice, "bob": bob}
    return out


def _events(store: Store) -> int:
    return store.sql("SELECT count(*) FROM annotation_event").rows[0][0]


def test_queue_for_lists_the_users_pairs_in_order(team_store: Store) -> None:
    (q,) = assignments.queue_for(team_store, "alice")
    assert (q.batch, q.user, q.total, q.done_count) == ("week1", "alice", 6, 0)
    assert list(q.qa_ids) == _queue(team_store) == sorted(q.qa_ids)
    assert assignments.queue_for(team_store, "rita") == []
    assert assignments.batches_of(team_store, q.qa_ids[0]) == ["week1"] == assignments.batch_names(team_store)
    assert q.next_open(None) == q.qa_ids[0] and q.next_open(q.qa_ids[0]) == q.qa_ids[1]
    assert q.previous(q.qa_ids[0]) is None and q.previous(q.qa_ids[2]) == q.qa_ids[1]


def test_my_queue_shows_progress_and_next_skips_done_pairs(team_store: Store, server) -> None:  # noqa: ANN001
    queue = _queue(team_store)
    s = _tab(team_store, server, "alice")
    assert s.queue.folder.visible and s.queue.batch.options == ("week1",)
    assert s.state.qa_id == queue[0]  # signing in opens the queue's first pair not done
    assert "done 0 of 6" in s.queue.progress.content and "pair 1" in s.queue.progress.content

    saved = s.pair.do_save()  # alice agrees with what pair 1 shows: done
    assert saved is not None and saved.updated_by == "alice"
    assert "done 1 of 6" in s.queue.progress.content
    state = corrections.get_label(team_store, queue[2])  # pair 3 done elsewhere (another tab)
    corrections.annotate(team_store, queue[2], author="alice", role="annotator", base_revision=state.revision,
                         label=state.label, failure_type=state.failure_type, explanation=state.explanation)
    s.queue.refresh()
    assert "done 2 of 6" in s.queue.progress.content

    assert s.queue.go_next() == queue[1] and s.state.qa_id == queue[1]
    assert "pair 2" in s.queue.progress.content
    assert s.queue.go_next() == queue[3]  # pair 3 is done: skipped
    assert s.queue.go_previous() == queue[2] and s.state.qa_id == queue[2]
    s.select(queue[5])
    assert s.queue.go_next() == queue[1]  # wraps round to the first pair not done
    s.select(queue[0])
    assert s.queue.go_previous() is None and s.state.qa_id == queue[0]
    assert s.client.notifications[-1][0] == "My queue"

    assignments.create_batch(team_store, "week2", where="task = 'pick_cube'", users=["alice"], overlap=1, limit=2)
    s.queue.refresh()
    assert s.queue.batch.options == ("week1", "week2") and s.queue.batch.value == "week1"
    s.queue.batch.value = "week2"  # as the browser sets it: events before the batch do not count
    assert "done 0 of 2" in s.queue.progress.content and "pair 1" in s.queue.progress.content
    assert s.queue.go_next() == queue[1]


def test_no_queue_section_without_users_or_queue(team_store: Store, server) -> None:  # noqa: ANN001
    for name in (None, "rita", "vera"):
        s = _tab(team_store, server, name)
        assert not s.queue.folder.visible and s.queue.go_next() is None
        assert not s.pair.adjudication.folder.visible  # no disagreement anywhere yet


def test_a_reviewer_adjudicates_from_the_pair_panel(team_store: Store, server) -> None:  # noqa: ANN001
    versions = _annotate_all(team_store)
    queue = _queue(team_store)
    first, second = (queue[i] for i in DISAGREE_AT)
    s = _tab(team_store, server, "rita")
    view = s.pair.adjudication

    s.select(queue[0])  # an agreed pair: the view offers only the way to the disagreements
    assert view.folder.visible and view.use.disabled and "2** disagreement" in view.summary.content
    assert view.go_next() == first and s.state.qa_id == first
    assert view.folder.visible and not view.use.disabled
    assert view.choice.options == ("alice", "bob", MERGED)
    for name in ("alice", "bob"):
        label, ftype, text = versions[first][name]
        assert f"| {name} | {label} | {ftype.replace('_', chr(92) + '_')} |" in view.table.content
    assert "bob says otherwise" in view.table.content
    assert team_store.qa(first)["label"] == versions[first]["bob"][0]  # the last annotator's, until settled

    view.choice.value = "alice"  # as the browser sets it
    done = view.do_adjudicate()
    assert done is not None and done.updated_by == "rita"
    row = team_store.qa(first)
    assert (row["label"], row["failure_type"], row["explanation"]) == versions[first]["alice"]
    last = corrections.history(team_store, first)[-1]
    assert (last.action, last.author) == ("adjudicate", "rita") and "alice" in (last.note or "")
    assert [d.qa_id for d in agreement.disagreements(team_store, "week1") if not d.adjudicated] == [second]
    assert "settled" in view.summary.content and "1** disagreement" in view.summary.content

    assert view.go_next() == second
    s.pair.explanation.value = "both half right"  # a merged version: the editor's values
    merged = view.do_adjudicate(MERGED)
    assert merged is not None and team_store.qa(second)["explanation"] == "both half right"
    assert agreement.unsettled_ids(team_store) == set()
    assert view.go_next() is None


def test_an_annotators_adjudication_writes_nothing(team_store: Store, server) -> None:  # noqa: ANN001
    _annotate_all(team_store)
    first = _queue(team_store)[DISAGREE_AT[0]]
    before = _events(team_store)
    for name in ("alice", "vera"):
        s = _tab(team_store, server, name)
        s.select(first)
        view = s.pair.adjudication
        assert not view.folder.visible
        assert view.table.content == "" and "bob" not in view.choice.options  # other versions are not sent
        assert view.do_adjudicate("bob") is None  # as a forged click on the hidden button would
        assert view.go_next() is None
        title, body = s.client.notifications[-1]
        assert title == "Not saved" and "may not adjudicate" in body
    assert _events(team_store) == before
    assert first in agreement.unsettled_ids(team_store)
