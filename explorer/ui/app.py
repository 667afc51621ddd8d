"""The explorer server: one viser server over one open store, one :class:`ClientSession` per tab.

The store is the only thing the tabs share (plus a cache of loaded episodes and the list of
known filter values); each tab's filter, selection and annotator live in its session.

Sign-in: a store without users is served Jupyter-style, with one random token printed in the URL,
and each tab records the annotator name typed in it. A store with users (``failatlas users ROOT
add``) accepts only users' tokens; each tab is signed in as the user whose token its websocket
presented, every save records that user, and the user's role decides what the server lets the tab
write (a viewer's Save is refused by the server, :mod:`annotations.users`).
"""

from __future__ import annotations

import contextlib
import io
import logging
import threading
import traceback
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from annotations import users as team
from explorer.ui.access import AccessGuard, guarded_viser_server, new_token
from explorer.ui.replay_source import EpisodeCache
from explorer.ui.robot import MeshKind, load_panda
from explorer.ui.session import ClientSession

log = logging.getLogger("failatlas.ui")

LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "::1")


@dataclass(frozen=True)
class KnownValues:
    """The values the filters offer (read once when the server starts; refreshed on demand)."""

    tasks: tuple[str, ...]
    failure_types: tuple[str, ...]
    split_parts: tuple[tuple[str, tuple[str, ...]], ...]  # (split name, its parts)
    split_counts: dict[str, int] = field(default_factory=dict)  # "name:part" -> QA pairs
    finding_rules: tuple[str, ...] = ()
    finding_counts: dict[str, int] = field(default_factory=dict)
    runs: tuple[tuple[str, str], ...] = ()  # (run_id, display name), newest first
    run_counts: dict[str, int] = field(default_factory=dict)


def read_known_values(store: Any) -> KnownValues:
    """Tasks, failure types, split parts, check rules and prediction runs present in ``store``."""
    facets = store.facets()
    stats = store.stats()
    split_counts = {f"{name}:{part}": n for name, parts in stats.get("by_split", {}).items() for part, n in parts.items()}
    split_parts = tuple((name, tuple(sorted(parts))) for name, parts in sorted(stats.get("by_split", {}).items()))
    findings = store.sql(
        "SELECT rule, count(DISTINCT qa_id) AS n FROM finding WHERE check_run = (SELECT max(check_run) FROM finding) "
        "GROUP BY rule ORDER BY rule").rows
    runs = store.prediction_runs()
    return KnownValues(
        tasks=tuple(sorted(facets["task"])),
        failure_types=tuple(sorted(facets["failure_type"])),
        split_parts=split_parts,
        split_counts=split_counts,
        finding_rules=tuple(r for r, _ in findings),
        finding_counts={r: int(n) for r, n in findings},
        runs=tuple((r["run_id"], f"{r.get('name') or r['run_id']} ({r.get('model') or '?'})") for r in runs),
        run_counts={r["run_id"]: int(r.get("predictions") or 0) for r in runs},
    )


@contextlib.contextmanager
def _quiet(enabled: bool) -> Iterator[None]:
    """Swallow what is printed to stdout inside the block (when ``enabled``)."""
    if not enabled:
        yield
        return
    with contextlib.redirect_stdout(io.StringIO()):
        yield


class _NoCamera:
    """Stands in for a client's viewport camera where there is none (assignments are kept, not sent)."""

    position: Any = None
    look_at: Any = None
    up_direction: Any = None


class ServerTarget:
    """A client-like view of a viser server's shared GUI and scene, for driving a
    :class:`ClientSession` without a browser (tests, benchmarks). Notifications are recorded."""

    client_id = -1

    def __init__(self, server: Any) -> None:
        self.server = server
        self.gui = server.gui
        self.scene = server.scene
        self.camera = _NoCamera()
        self.notifications: list[tuple[str, str]] = []

    def atomic(self) -> Any:
        """The server's atomic context."""
        return self.server.atomic()

    def add_notification(self, title: str, body: str, **_kwargs: Any) -> None:
        """Record a notification."""
        self.notifications.append((title, body))


class ExplorerContext:
    """What every tab shares: the store, the default annotator, the robot mesh kind, caches."""

    def __init__(self, store: Any, *, user: str, robot_kind: MeshKind = "visual", sign_in: bool = False) -> None:
        self.store = store
        self.user = user
        self.sign_in = sign_in  # tabs are signed-in users: a tab not (yet) signed in may write nothing
        self.robot_kind: MeshKind = robot_kind
        self.episodes = EpisodeCache(store)
        self._known_lock = threading.Lock()
        self._known: KnownValues | None = None

    def known(self) -> KnownValues:
        """The filter values (read on first use)."""
        with self._known_lock:
            if self._known is None:
                self._known = read_known_values(self.store)
            return self._known

    def refresh_known(self) -> None:
        """Forget the filter values (after an ingest, a split, a check or an evaluation)."""
        with self._known_lock:
            self._known = None


class ExplorerApp:
    """The running explorer. Create, read :attr:`url`, :meth:`stop` when done (or use ``with``)."""

    def __init__(self, store: Any, *, host: str = "127.0.0.1", port: int = 8080, user: str = "annotator",
                 robot_kind: MeshKind = "visual", verbose: bool = False, token: str | None = None) -> None:
        """Start the viser server on ``host:port`` (viser moves to a free port when ``port`` is busy).

        Args:
            store: an open :class:`store.Store` (the caller keeps it open while the app runs).
            host: interface to bind; loopback unless you mean to expose it.
            port: the port to try first (0: any free port).
            user: the default annotator name of new tabs.
            robot_kind: "visual" Panda meshes, or light "collision" meshes (tests).
            verbose: let viser print its own banner and logs.
            token: the secret a browser must present (a fresh random one when None); the page and
                the websocket refuse requests without it and requests from a foreign Origin. When
                the store has users, only their tokens are accepted and ``token`` is not used.
        """
        import viser

        load_panda(robot_kind)  # parse the URDF once before the first tab connects
        lookup = team.user_lookup(store) if team.has_users(store) else None
        self.ctx = ExplorerContext(store, user=user, robot_kind=robot_kind, sign_in=lookup is not None)
        self.ctx.known()
        self.host = host
        self.requested_port = port
        self.sessions: dict[int, ClientSession] = {}
        self._lock = threading.Lock()
        self._connected = threading.Condition(self._lock)
        self.errors: list[str] = []
        self.verbose = verbose
        self._token = None if lookup is not None else (token or new_token())
        self.guard = AccessGuard(self._token, port=port, users=lookup)
        with _quiet(not verbose), guarded_viser_server(self.guard):  # viser prints its banner whatever ``verbose`` says
            self.server = viser.ViserServer(host=host, port=port, label="FailAtlas", verbose=verbose)
        self.port = int(self.server.get_port())
        self.guard.port = self.port
        self.server.on_client_connect(self._on_connect)
        self.server.on_client_disconnect(self._on_disconnect)

    @property
    def base_url(self) -> str:
        """The server's address without the token."""
        host = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        host = f"[{host}]" if ":" in host else host
        return f"http://{host}:{self.port}/"

    @property
    def url(self) -> str:
        """The address to open in a browser: :attr:`base_url` with the access token.

        With users there is no server token: the address asks for the user's own (a placeholder).
        """
        return f"{self.base_url}?token={self._token if self._token else '<your token>'}"

    def user_of(self, client: Any) -> team.User | None:
        """The user a tab signed in as: the one whose token its websocket handshake presented.

        viser registers each connection under the client id before it calls the connect
        callbacks, and the access guard recorded the user on that connection.
        """
        live = getattr(getattr(self.server, "_websock_server", None), "_live_connections", {})
        connection = live.get(client.client_id)
        return AccessGuard.user_of(connection) if connection is not None else None

    def _on_connect(self, client: Any) -> None:
        user = self.user_of(client) if self.ctx.sign_in else None
        if self.ctx.sign_in and user is None:
            log.warning("explorer tab %s presented no user's token; not served", client.client_id)
            return
        try:
            session = ClientSession(self.ctx, client)
            if user is not None:
                _sign_in(session, user)
        except Exception as exc:  # a broken tab must not take the server down
            self.errors.append("".join(traceback.format_exception(exc)))
            log.exception("cannot build the explorer for client %s", client.client_id)
            return
        with self._connected:
            self.sessions[client.client_id] = session
            self._connected.notify_all()

    def _on_disconnect(self, client: Any) -> None:
        with self._lock:
            session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def wait_for_session(self, timeout_s: float = 30.0, *, count: int = 1) -> list[ClientSession]:
        """Block until ``count`` tabs are connected and built (for tests); returns the sessions."""
        with self._connected:
            ok = self._connected.wait_for(lambda: len(self.sessions) >= count, timeout=timeout_s)
            if not ok:
                raise TimeoutError(f"{len(self.sessions)} of {count} explorer tabs connected in {timeout_s} s; "
                                   f"errors: {self.errors}")
            return list(self.sessions.values())

    def stop(self) -> None:
        """Stop the server and every tab's playback."""
        with self._lock:
            sessions = list(self.sessions.values())
            self.sessions.clear()
        for s in sessions:
            s.close()
        with _quiet(not self.verbose):
            self.server.stop()

    def __enter__(self) -> ExplorerApp:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def _sign_in(session: ClientSession, user: team.User) -> None:
    """Make ``user`` the tab's author and role; its annotator field shows the name and cannot change it.

    Until this runs the tab's role is unset, which a signed-in server treats as a viewer's.
    """
    with session.state.lock:
        session.state.user, session.state.role, session.state.annotator = user.name, user.role, user.name
    field = getattr(session.browse, "annotator", None)
    if field is not None:
        field.value = user.name
        field.disabled = True
    session.signed_in()
