"""The explorer refuses foreign Origins and clients without its token (page and websocket alike)."""

from __future__ import annotations

import asyncio
import http.client
import logging
from collections.abc import Iterator

import pytest
import websockets
from websockets.datastructures import Headers

from explorer.ui.access import AccessGuard

TOKEN = "s3cret-token-for-tests"


def _headers(**items: str) -> Headers:
    return Headers({k.replace("_", "-"): v for k, v in items.items()})


def test_origin_must_be_the_servers_own() -> None:
    ok = AccessGuard.origin_allowed
    assert ok(_headers(Host="127.0.0.1:8080"))  # no Origin: not a browser page
    assert ok(_headers(Host="127.0.0.1:8080", Origin="http://127.0.0.1:8080"))
    assert ok(_headers(Host="[::1]:8080", Origin="http://[::1]:8080"))
    assert ok(_headers(Host="labhost", Origin="http://labhost:80"))
    assert not ok(_headers(Host="127.0.0.1:8080", Origin="http://evil.example.com"))
    assert not ok(_headers(Host="127.0.0.1:8080", Origin="http://127.0.0.1:8081"))  # another local app
    assert not ok(_headers(Host="127.0.0.1:8080", Origin="http://localhost:8080"))  # another site name
    assert not ok(_headers(Host="127.0.0.1:8080", Origin="null"))  # sandboxed frames, file:// pages
    assert not ok(_headers(Origin="http://127.0.0.1:8080"))  # no Host to compare with


def test_tokens_from_query_header_and_cookie() -> None:
    guard = AccessGuard(TOKEN, port=8080)
    host = "127.0.0.1:8080"
    assert guard.decide(f"/?token={TOKEN}", _headers(Host=host)) == (None, "", True)  # sets the cookie
    assert guard.decide("/", _headers(Host=host, Authorization=f"Bearer {TOKEN}"))[0] is None
    assert guard.decide("/", _headers(Host=host, Authorization=f"token {TOKEN}"))[0] is None
    cookie = f"other=1; failatlas_token_8080={TOKEN}"
    assert guard.decide("/", _headers(Host=host, Cookie=cookie)) == (None, "", False)
    assert guard.decide("/", _headers(Host=host, Cookie=f"failatlas_token_9090={TOKEN}"))[0] == 403  # other port
    assert guard.decide("/?token=wrong", _headers(Host=host))[0] == 403
    assert guard.decide("/", _headers(Host=host))[0] == 403
    assert guard.decide("/", _headers(Host=host, Cookie="broken;;==\"x"))[0] == 403
    status, reason, _ = guard.decide(f"/?token={TOKEN}", _headers(Host=host, Origin="http://evil.example.com"))
    assert (status, reason) == (403, "foreign origin")
    with pytest.raises(ValueError):
        AccessGuard("")


@pytest.fixture
def app(store) -> Iterator:  # noqa: ANN001 - the ingested store fixture of conftest
    from explorer.ui import ExplorerApp

    with ExplorerApp(store, host="127.0.0.1", port=0, robot_kind="collision", token=TOKEN) as running:
        yield running


def _get(port: int, path: str, headers: dict[str, str] | None = None) -> http.client.HTTPResponse:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=20)
    conn.request("GET", path, headers=headers or {})
    resp = conn.getresponse()
    resp.read()
    return resp


async def _ws_status(port: int, *, path: str = "/", origin: str | None = None, cookie: str | None = None) -> int:
    """101 when the handshake succeeds and a first message arrives, else the HTTP status of the refusal."""
    import viser

    extra = {"Cookie": cookie} if cookie else None
    try:
        async with websockets.connect(f"ws://127.0.0.1:{port}{path}", origin=origin, additional_headers=extra,
                                      subprotocols=[f"viser-v{viser.__version__}"], open_timeout=20) as ws:
            await asyncio.wait_for(ws.recv(), timeout=20)
            return 101
    except websockets.exceptions.InvalidStatus as exc:
        return exc.response.status_code


def test_page_and_socket_refuse_without_token_or_from_a_foreign_origin(app, caplog) -> None:  # noqa: ANN001
    caplog.set_level(logging.DEBUG)
    port = app.port
    assert app.url == f"http://127.0.0.1:{port}/?token={TOKEN}"
    own = f"http://127.0.0.1:{port}"

    assert _get(port, "/").status == 403
    assert _get(port, "/?token=nope").status == 403
    assert _get(port, f"/?token={TOKEN}", {"Origin": "http://evil.example.com"}).status == 403
    page = _get(port, f"/?token={TOKEN}")
    assert page.status == 200
    cookie = page.getheader("Set-Cookie")
    assert cookie.startswith(f"failatlas_token_{port}={TOKEN};") and "HttpOnly" in cookie and "SameSite=Strict" in cookie
    # the cookie alone signs the tab in for its later requests
    assert _get(port, "/", {"Cookie": cookie.split(";")[0]}).status == 200

    async def sockets() -> list[int]:
        return [
            await _ws_status(port, origin="http://evil.example.com", path=f"/?token={TOKEN}"),
            await _ws_status(port, origin="http://evil.example.com", cookie=cookie.split(";")[0]),
            await _ws_status(port, origin=own),
            await _ws_status(port, origin=own, path="/?token=nope"),
            await _ws_status(port, origin=own, path=f"/?token={TOKEN}"),
            await _ws_status(port, origin=own, cookie=cookie.split(";")[0]),
            await _ws_status(port, path=f"/?token={TOKEN}"),  # a script: no Origin, token given
        ]

    assert asyncio.run(sockets()) == [403, 403, 403, 403, 101, 101, 101]
    assert app.guard.refused >= 7
    server_log = "\n".join(r.getMessage() for r in caplog.records if not r.name.startswith("websockets.client"))
    assert "GET /?token=<redacted>" in server_log  # the server's debug log shows request lines, masked
    assert TOKEN not in server_log  # never logged
