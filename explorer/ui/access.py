"""Who may talk to the explorer: same-origin pages that present the server's secret token.

A browser lets any page it shows open a websocket to ``ws://127.0.0.1:PORT/`` and send GUI events
(select a pair, type, press Save), and it sends that page's ``Origin`` along. The explorer
therefore refuses, for the page and for the socket alike:

- a request whose ``Origin`` is not the server's own (scheme-less comparison with the ``Host``
  header, as Jupyter does); a request without ``Origin`` (a script, ``curl``) passes this test;
- a request that presents no valid token: ``?token=...`` in the URL (printed at start), the
  ``Authorization: token ...`` / ``Bearer ...`` header, or the cookie that the first page
  response with a valid ``?token=`` sets (``HttpOnly``, ``SameSite=Strict``), which keeps the tab
  signed in for its later requests and its websocket.

Only a SHA-256 digest of the token is kept; presented tokens are hashed and compared with
:func:`hmac.compare_digest`; the token is never logged.

With users (a store that has some, :mod:`annotations.users`), the guard is given a function that
maps a presented token to its user instead of one server token: only user tokens are accepted,
and the guard records on each accepted connection (``connection.failatlas_user``) whose token it
presented, so that the explorer can sign that tab in as that user (:meth:`AccessGuard.user_of`).

viser builds its websocket server inside ``ViserServer.__init__`` and offers no request hook, so
:func:`guarded_viser_server` hands the guard to the one ``websockets`` ``serve`` call that viser
makes while the server starts; every other ``serve`` call in the process is left as it is.
"""

from __future__ import annotations

import hashlib
import hmac
import http
import logging
import re
import secrets
import threading
import types
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from http.cookies import CookieError, SimpleCookie
from typing import Any
from urllib.parse import parse_qs, urlsplit

__all__ = ["AccessGuard", "new_token", "guarded_viser_server"]

TOKEN_ENV = "FAILATLAS_TOKEN"


def new_token() -> str:
    """A fresh random token (32 url-safe characters, 192 bits)."""
    return secrets.token_urlsafe(24)


def _digest(token: str) -> bytes:
    return hashlib.sha256(token.encode("utf-8")).digest()


USER_ATTRIBUTE = "failatlas_user"  # set on each accepted connection: the user its token belongs to


class AccessGuard:
    """Decides, per HTTP request or websocket handshake, whether the explorer answers it.

    Args:
        token: the secret (kept only as its SHA-256 digest); ignored when ``users`` is given.
        port: the server's port; names the cookie, since cookies do not separate ports.
        users: maps a presented token to its user, or None for a token of no one (it must compare
            in constant time); when given, only user tokens are accepted.
    """

    def __init__(self, token: str | None = None, *, port: int = 0,
                 users: Callable[[str], Any | None] | None = None) -> None:
        if users is None and not token:
            raise ValueError("the explorer's access token must not be empty")
        self._digest = _digest(token) if token and users is None else None
        self._users = users
        self.port = port
        self.refused = 0  # requests refused so far (tests, diagnostics)

    @property
    def signs_in_users(self) -> bool:
        """Whether tokens are users' tokens (else the one server token)."""
        return self._users is not None

    @property
    def cookie_name(self) -> str:
        """The name of the cookie that keeps a tab signed in (one per port)."""
        return f"failatlas_token_{self.port}"

    def accepts(self, token: str | None) -> bool:
        """Whether ``token`` is this server's token, or a user's (constant-time comparison of digests)."""
        if not token:
            return False
        if self._users is not None:
            return self._users(token) is not None
        return self._digest is not None and hmac.compare_digest(_digest(token), self._digest)

    def user_for(self, path: str, headers: Any) -> Any | None:
        """The user whose token the request presents (the first valid one: query, header, cookie), or None."""
        if self._users is None:
            return None
        for _where, token in self.presented_tokens(path, headers):
            user = self._users(token)
            if user is not None:
                return user
        return None

    @staticmethod
    def user_of(connection: Any) -> Any | None:
        """The user recorded on an accepted connection (None without users, or for an unknown connection)."""
        return getattr(connection, USER_ATTRIBUTE, None)

    # --- reading a request -------------------------------------------------------------------

    @staticmethod
    def origin_allowed(headers: Any) -> bool:
        """No ``Origin`` (not a browser page), or an ``Origin`` whose host:port is the ``Host``."""
        origin = headers.get("Origin")
        if origin is None:
            return True
        host = (headers.get("Host") or "").strip().lower()
        parts = urlsplit(origin.strip().lower())
        if parts.scheme not in ("http", "https") or not parts.netloc or not host:
            return False
        default_port = "80" if parts.scheme == "http" else "443"
        return _with_port(parts.netloc, default_port) == _with_port(host, default_port)

    def presented_tokens(self, path: str, headers: Any) -> Iterator[tuple[str, str]]:
        """The tokens a request carries, as (where, token): query, header and cookie."""
        query = parse_qs(urlsplit(path).query)
        for value in query.get("token", []):
            yield "query", value
        auth = headers.get("Authorization") or ""
        scheme, _, value = auth.partition(" ")
        if scheme.lower() in ("token", "bearer") and value.strip():
            yield "header", value.strip()
        for raw in headers.get_all("Cookie") if hasattr(headers, "get_all") else [headers.get("Cookie") or ""]:
            try:
                jar = SimpleCookie(raw)
            except CookieError:
                continue
            morsel = jar.get(self.cookie_name)
            if morsel is not None and morsel.value:
                yield "cookie", morsel.value

    def decide(self, path: str, headers: Any) -> tuple[int | None, str, bool]:
        """(refusal status or None, reason, whether to set the sign-in cookie) for one request."""
        if not self.origin_allowed(headers):
            return http.HTTPStatus.FORBIDDEN, "foreign origin", False
        matched = [where for where, token in self.presented_tokens(path, headers) if self.accepts(token)]
        if not matched:
            return http.HTTPStatus.FORBIDDEN, "missing or wrong token", False
        return None, "", "query" in matched and "cookie" not in matched

    def cookie_header(self, token: str) -> str:
        """The ``Set-Cookie`` value that keeps a browser signed in with ``token``."""
        return f"{self.cookie_name}={token}; Path=/; HttpOnly; SameSite=Strict"

    # --- the websockets hook -----------------------------------------------------------------

    def wrap(self, inner: Callable[..., Any] | None) -> Callable[..., Any]:
        """A ``process_request`` for ``websockets`` that applies this guard before ``inner``."""
        from websockets.datastructures import Headers
        from websockets.http11 import Response

        guard = self

        def process_request(connection: Any, request: Any) -> Any:
            status, reason, set_cookie = guard.decide(request.path, request.headers)
            if status is not None:
                guard.refused += 1
                body = (f"FailAtlas explorer: refused ({reason}). Open the address printed when the server "
                        "started, with its ?token=...\n").encode()
                return Response(int(status), http.HTTPStatus(status).phrase,
                                Headers({"Content-Type": "text/plain; charset=utf-8",
                                         "Content-Length": str(len(body))}), body)
            if guard._users is not None:
                try:
                    setattr(connection, USER_ATTRIBUTE, guard.user_for(request.path, request.headers))
                except AttributeError:  # a connection object that takes no attributes: no user known
                    pass
            response = inner(connection, request) if inner is not None else None
            if response is not None and set_cookie:
                token = next(t for where, t in guard.presented_tokens(request.path, request.headers)
                             if where == "query" and guard.accepts(t))
                response.headers["Set-Cookie"] = guard.cookie_header(token)
                response.headers["Cache-Control"] = "no-store"
            return response

        return process_request


def _with_port(netloc: str, default_port: str) -> str:
    """``host[:port]`` with the scheme's default port made explicit (``[::1]`` kept bracketed)."""
    netloc = netloc.rsplit("@", 1)[-1]
    if netloc.startswith("["):
        host, _, rest = netloc.partition("]")
        port = rest[1:] if rest.startswith(":") else default_port
        return f"{host}]:{port}"
    host, sep, port = netloc.rpartition(":")
    if not sep:
        return f"{netloc}:{default_port}"
    return f"{host}:{port or default_port}"


_SECRET_IN_TEXT = re.compile(r"(token=|failatlas_token_\d+=|Authorization: *\w+ +)[^\s&;]+", re.IGNORECASE)


class _RedactSecrets(logging.Filter):
    """Masks tokens in the websocket server's log records (its debug log prints request lines and headers)."""

    def filter(self, record: logging.LogRecord) -> bool:
        text = record.getMessage()
        if _SECRET_IN_TEXT.search(text):
            record.msg, record.args = _SECRET_IN_TEXT.sub(r"\1<redacted>", text), None
        return True


_pending_lock = threading.Lock()
_pending: AccessGuard | None = None


class _ServeModule(types.ModuleType):
    """``websockets.asyncio.server`` as viser's infrastructure sees it, with a guarded ``serve``."""

    def __init__(self, real: types.ModuleType) -> None:
        super().__init__(real.__name__)
        self._real = real

    def __getattr__(self, name: str) -> Any:
        return getattr(self._real, name)

    def serve(self, *args: Any, **kwargs: Any) -> Any:  # noqa: D102 - same as websockets' serve
        guard = _pending
        if guard is not None:
            kwargs["process_request"] = guard.wrap(kwargs.get("process_request"))
        return self._real.serve(*args, **kwargs)


class _AsyncioPackage(types.ModuleType):
    def __init__(self, real: types.ModuleType, server: types.ModuleType) -> None:
        super().__init__(real.__name__)
        self._real = real
        self.server = server

    def __getattr__(self, name: str) -> Any:
        return getattr(self._real, name)


class _WebsocketsPackage(types.ModuleType):
    def __init__(self, real: types.ModuleType, asyncio_pkg: types.ModuleType) -> None:
        super().__init__(real.__name__)
        self._real = real
        self.asyncio = asyncio_pkg

    def __getattr__(self, name: str) -> Any:
        return getattr(self._real, name)


def _install_hook() -> None:
    """Point viser's infrastructure module at a ``websockets`` view whose ``serve`` is guarded."""
    import websockets
    import websockets.asyncio.server
    from viser.infra import _infra

    if isinstance(_infra.websockets, _WebsocketsPackage):
        return
    logging.getLogger("websockets.server").addFilter(_RedactSecrets())
    server = _ServeModule(websockets.asyncio.server)
    _infra.websockets = _WebsocketsPackage(websockets, _AsyncioPackage(websockets.asyncio, server))


@contextmanager
def guarded_viser_server(guard: AccessGuard) -> Iterator[None]:
    """Within the block, the viser server being constructed answers only what ``guard`` accepts.

    ``ViserServer.__init__`` returns only after its websocket server is listening, so the guard
    is attached before any request can arrive. Servers are built one at a time.
    """
    global _pending
    _install_hook()
    with _pending_lock:
        _pending = guard
        try:
            yield
        finally:
            _pending = None
