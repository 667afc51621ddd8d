"""With users in the store the explorer accepts only users' tokens, signs each tab in as its user,
and its server refuses the writes the user's role does not allow (real server, raw websocket)."""

from __future__ import annotations

import http.client
from collections.abc import Iterator
from pathlib import Path

import msgspec
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import ClientConnection, connect

from annotations import corrections, users
from explorer.ui.access import AccessGuard
from store import Store
from tests.annotations.curation_factory import make_dataset

TOKENS = {"vera": "viewer-token-0123456789", "anna": "annotator-token-0123456789",
          "rick": "reviewer-token-0123456789"}
ROLES = {"vera": "viewer", "anna": "annotator", "rick": "reviewer"}


@pytest.fixture
def team_store(tmp_path: Path) -> Iterator[Store]:
    ds = make_dataset(tmp_path / "data", tasks=("pick_cube",), seeds=range(2))
    with Store.open(ds.root / "store.duckdb", root=ds.root) as st:
        assert st.ingest().ok
        for name, token in TOKENS.items():
            users.add_user(st, name, role=ROLES[name], token=token)
        yield st


@pytest.fixture
def app(team_store: Store) -> Iterator:
    from explorer.ui import ExplorerApp

    with ExplorerApp(team_store, host="127.0.0.1", port=0, robot_kind="collision", token="ignored-server-token") as running:
        yield running


def test_guard_maps_user_tokens_to_users(team_store: Store) -> None:
    from websockets.datastructures import Headers

    guard = AccessGuard(port=8080, users=users.user_lookup(team_store))
    host = Headers({"Host": "127.0.0.1:8080"})
    assert guard.signs_in_users
    assert guard.decide(f"/?token={TOKENS['anna']}", host)[0] is None
    assert guard.user_for(f"/?token={TOKENS['anna']}", host).name == "anna"
    assert guard.decide("/?token=annotator-token-012345678X", host)[0] == 403
    assert guard.user_for("/?token=nope", host) is None
    cookie = Headers({"Host": "127.0.0.1:8080", "Cookie": f"failatlas_token_8080={TOKENS['rick']}"})
    assert guard.user_for("/", cookie).name == "rick"
    assert users.authenticate(team_store, TOKENS["vera"]).role == "viewer"
    assert users.authenticate(team_store, "") is None
    stored = team_store.sql("SELECT token_sha256 FROM users ORDER BY name").rows
    assert all(len(d) == 64 and d not in TOKENS.values() for (d,) in stored)  # digests only
    assert {d for (d,) in stored} == {users.token_digest(t) for t in TOKENS.values()}


def _camera() -> bytes:
    """The first camera message a browser sends: viser builds the tab's GUI after it."""
    return msgspec.msgpack.encode({
        "type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [1.0, 1.0, 1.0], "fov": 1.0,
        "near": 0.01, "far": 100.0, "image_height": 1080, "image_width": 1920, "look_at": [0.0, 0.0, 0.0],
        "up_direction": [0.0, 0.0, 1.0]})


def _open_tab(port: int, token: str) -> ClientConnection:
    import viser

    ws = connect(f"ws://127.0.0.1:{port}/?token={token}", origin=f"http://127.0.0.1:{port}",
                 subprotocols=[f"viser-v{viser.__version__}"], open_timeout=20, max_queue=None)
    ws.send(_camera())
    return ws


def test_wrong_token_refused_and_user_token_signs_the_tab_in(app, team_store: Store) -> None:  # noqa: ANN001
    assert app.url.endswith("/?token=<your token>")  # no server token to print: each user has their own
    for token in ("ignored-server-token", "annotator-token-01234567", ""):
        with pytest.raises(InvalidStatus) as refused:
            connect(f"ws://127.0.0.1:{app.port}/?token={token}", open_timeout=20)
        assert refused.value.response.status_code == 403
    page = http.client.HTTPConnection("127.0.0.1", app.port, timeout=20)
    page.request("GET", f"/?token={TOKENS['anna']}")
    assert page.getresponse().status == 200

    ws = _open_tab(app.port, TOKENS["anna"])
    try:
        (session,) = app.wait_for_session(timeout_s=60)
        assert (session.state.user, session.state.role, session.state.annotator) == ("anna", "annotator", "anna")
        assert session.browse.annotator.disabled and session.browse.annotator.value == "anna"
        # A typed name (or a forged GUI update) does not change who the server records.
        session.state.annotator = "mallory"
        qa_id = session.state.qa_id
        assert qa_id is not None
        base = session.pair.label_state
        session.pair.label.value = "no" if base.label == "yes" else "yes"
        saved = session.pair.do_save()
        assert saved is not None and saved.updated_by == "anna"
        session.pair.label.value = saved.label  # unchanged values: the annotator's agreement is recorded
        again = session.pair.do_save()
        assert again is not None and again.revision > saved.revision
        assert session.pair.do_review("accept") is None  # accepting is a reviewer's
        events = corrections.history(team_store, qa_id)
        assert [(e.author, e.action) for e in events] == [("anna", "edit"), ("anna", "annotate")]
    finally:
        ws.close()


def test_a_viewers_save_is_refused_by_the_server(app, team_store: Store) -> None:  # noqa: ANN001
    ws = _open_tab(app.port, TOKENS["vera"])
    try:
        (session,) = app.wait_for_session(timeout_s=60)
        assert (session.state.user, session.state.role) == ("vera", "viewer")
        before = team_store.sql("SELECT count(*) FROM annotation_event").rows
        base = session.pair.label_state
        session.pair.label.value = "no" if base.label == "yes" else "yes"
        assert session.pair.do_save() is None
        for action in ("accept", "reject"):
            assert session.pair.do_review(action) is None
        assert team_store.sql("SELECT count(*) FROM annotation_event").rows == before == [(0,)]
        assert corrections.get_label(team_store, base.qa_id).revision == 0
    finally:
        ws.close()


def test_a_reviewer_tab_accepts_as_itself(app, team_store: Store) -> None:  # noqa: ANN001
    ws = _open_tab(app.port, TOKENS["rick"])
    try:
        (session,) = app.wait_for_session(timeout_s=60)
        done = session.pair.do_review("reject")
        assert done is not None and done.updated_by == "rick" and done.status == "rejected"
        assert {e.author for e in corrections.history(team_store, done.qa_id)} == {"rick"}
    finally:
        ws.close()
