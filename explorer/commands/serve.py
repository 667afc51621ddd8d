"""CLI verbs ``serve`` (the explorer over a dataset's store) and ``demo`` (generate … evaluate, then serve)."""

from __future__ import annotations

import argparse
import getpass
import os
import signal
import sys
import threading
from pathlib import Path

from explorer.commands.errors import UserError, fail, open_store
from store import Store

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def _default_user() -> str:
    try:
        return os.environ.get("FAILATLAS_USER") or getpass.getuser()
    except Exception:  # no user database entry (containers)
        return "annotator"


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``serve`` and ``demo`` verbs."""
    p = subparsers.add_parser("serve", help="browse, replay and correct a dataset in the browser (viser)")
    p.add_argument("root", type=Path, help="dataset folder (holds dataset.json and shards/)")
    p.add_argument("--store", type=Path, default=None, help="store file (default: ROOT/store.duckdb)")
    p.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    p.add_argument("--user", default=_default_user(), help="default annotator name of new browser tabs")
    p.add_argument("--light-robot", action="store_true", help="draw the robot with its light collision meshes")
    p.set_defaults(func=cmd_serve)

    d = subparsers.add_parser("demo", help="generate a small dataset, index, check, split, train, predict, evaluate, serve")
    d.add_argument("--out", type=Path, default=Path("data/demo"), help="dataset folder (default data/demo)")
    d.add_argument("--no-serve", action="store_true", help="run everything but the server and exit")
    d.add_argument("--port", type=int, default=8080, help="port of the explorer (default 8080)")
    d.add_argument("--host", default="127.0.0.1", help="interface of the explorer (default 127.0.0.1)")
    d.add_argument("--workers", type=int, default=2, help="generation worker processes (default 2)")
    d.set_defaults(func=cmd_demo)


def _listen_for_ctrl_c() -> None:
    """Make Ctrl-C (SIGINT) and SIGTERM stop the server, whatever this process inherited.

    A parent that ignores or blocks SIGINT (a test runner, a job wrapper, ``nohup``-like launchers)
    passes that on to its children, and Python then never raises KeyboardInterrupt: the server
    would run until killed. Only the main thread may install handlers; elsewhere this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        return
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    signal.signal(signal.SIGINT, signal.default_int_handler)

    def _terminate(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _terminate)


def serve_store(st: Store, *, host: str, port: int, user: str, light_robot: bool = False,
                stop: threading.Event | None = None) -> int:
    """Run the explorer over an open store until Ctrl-C (or ``stop`` is set); returns the exit code."""
    from annotations.users import has_users
    from explorer.ui import ExplorerApp
    from explorer.ui.access import TOKEN_ENV

    signed_in = has_users(st)
    if host not in LOOPBACK:
        if not signed_in:
            raise UserError(f"refusing to serve on {host} without users: add them first with "
                            "`failatlas users ROOT add NAME --role ROLE`, or serve on 127.0.0.1")
        print(f"failatlas: warning: serving on {host} over plain HTTP: tokens and labels cross the network "
              "unencrypted", file=sys.stderr)
    _listen_for_ctrl_c()
    app = ExplorerApp(st, host=host, port=port, user=user, robot_kind="collision" if light_robot else "visual",
                      token=os.environ.get(TOKEN_ENV) or None)
    try:
        if app.port != port and port != 0:
            print(f"failatlas: warning: port {port} is busy; serving on port {app.port} instead", file=sys.stderr)
        how = ("replace <your token> with the token `failatlas users ROOT add` printed for you" if signed_in
               else "open this address, token included")
        print(f"FailAtlas explorer: {app.url}  (store {st.path}; {how}; Ctrl-C stops)", flush=True)
        waiter = stop or threading.Event()
        while not waiter.wait(0.5):
            pass
    except KeyboardInterrupt:
        print("stopping the explorer", file=sys.stderr)
    finally:
        app.stop()
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    """``failatlas serve ROOT [--store PATH] [--host H] [--port P] [--user NAME]``."""
    if not 0 <= args.port <= 65535:
        return fail(f"--port must be within 0..65535, got {args.port}")
    try:
        with open_store(args.root, args.store) as st:
            return serve_store(st, host=args.host, port=args.port, user=args.user, light_robot=args.light_robot)
    except OSError as exc:
        return fail(f"cannot start the explorer on {args.host}:{args.port}: {exc}")


def cmd_demo(args: argparse.Namespace) -> int:
    """``failatlas demo [--out DIR] [--no-serve] [--port P]``."""
    from explorer.demo import run_demo

    if args.out.exists() and not args.out.is_dir():
        return fail(f"--out {args.out} exists and is not a folder")
    result = run_demo(args.out.resolve(), workers=args.workers, log=lambda line: print(line, flush=True))
    for note in result.notes:
        print(f"[demo] note: {note}", flush=True)
    print(result.summary(), flush=True)
    if args.no_serve:
        return 0
    with open_store(args.out) as st:
        return serve_store(st, host=args.host, port=args.port, user=_default_user())
