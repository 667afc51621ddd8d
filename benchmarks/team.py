"""Concurrent saves of signed-in explorer clients: nothing lost or doubled, and how long a save takes.

Copies a dataset folder (generated, e.g. the demo's) to a temporary folder and indexes it, adds
``--clients`` annotators, assigns them ``clients x rounds`` pairs (one user per pair), and starts
the explorer in this process. Then ``--clients`` websocket clients connect, each with its own
user's token, exactly as a browser tab does (same handshake, Origin and token check, the same GUI
messages a tab sends). In each round every client types a new explanation into its pair's editor
and presses Save at the same moment, then moves to the next pair of its queue. A save's latency
runs from the Save click leaving the client until the tab receives the server's "Saved"
notification, which the server sends after the event is committed (what the annotator waits
for). Afterwards the event log is counted once: prints one JSON line with saves sent, events
committed, lost, doubled, saves the server refused, and the latency's p50 / p95 / max. (The store
is not polled during the run: polling would take the store's lock the explorer's saves need.)

    python benchmarks/team.py --real data/demo --clients 10 --rounds 5
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import msgspec.msgpack  # noqa: E402 - viser's wire format
import viser  # noqa: E402
import websockets  # noqa: E402
import zstandard  # noqa: E402 - viser compresses each frame's messages

_ZSTD = zstandard.ZstdDecompressor()

from annotations import assignments, users  # noqa: E402
from explorer.ui import ExplorerApp  # noqa: E402
from store import Store  # noqa: E402


def _update(uuid: str, value: Any) -> bytes:
    """A ``GuiUpdateMessage`` as a browser tab sends it (one msgpack map per websocket message)."""
    return msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})


def _camera() -> bytes:
    """The first message a browser tab sends (its viewport camera): viser builds the tab after it."""
    return msgspec.msgpack.encode({
        "type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [1.0, 1.0, 1.0], "fov": 1.0,
        "near": 0.01, "far": 100.0, "image_height": 1080, "image_width": 1920, "look_at": [0.0, 0.0, 0.0],
        "up_direction": [0.0, 0.0, 1.0]})


async def _drain(ws: Any, saved: asyncio.Event, refused: list[bytes]) -> None:
    """Read everything the server sends the tab; note its "Saved" (and any refusal) notifications."""
    try:
        async for raw in ws:
            if not isinstance(raw, bytes) or len(raw) < 16:
                continue
            # viser's frame: inner size, compressed size, zstd-compressed msgpack, raw buffers.
            size, packed = int.from_bytes(raw[:8], "little"), int.from_bytes(raw[8:16], "little")
            inner = _ZSTD.decompress(raw[16:16 + packed], max_output_size=size)
            if b"NotificationShowMessage" in inner:
                if b"Saved" in inner:
                    saved.set()
                elif b"Not saved" in inner or b"Conflict" in inner:
                    refused.append(inner)
    except websockets.exceptions.ConnectionClosed:
        return


def _ready(session: Any) -> bool:
    """The tab is signed in and shows a pair of its queue in the editor (what an annotator waits
    for before typing: the sign-in opens the queue's first pair, replacing the first page's)."""
    shown, here, q = session.pair.label_state, session.state.qa_id, session.queue.current
    return shown is not None and shown.qa_id == here and q is not None and q.position(here) is not None


async def _until(condition: Any, timeout_s: float = 60.0) -> None:
    t0 = time.perf_counter()
    while not condition():
        if time.perf_counter() - t0 > timeout_s:
            raise TimeoutError(f"the explorer did not answer within {timeout_s:.0f} s")
        await asyncio.sleep(0.005)


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] if ordered else float("nan")


async def _run(app: ExplorerApp, store: Store, tokens: dict[str, str], rounds: int) -> dict[str, Any]:
    subprotocol = f"viser-v{viser.__version__}"
    origin = f"http://127.0.0.1:{app.port}"
    sockets = {name: await websockets.connect(f"ws://127.0.0.1:{app.port}/?token={token}", origin=origin,
                                              subprotocols=[subprotocol], max_size=None, open_timeout=120)
               for name, token in tokens.items()}
    for ws in sockets.values():
        await ws.send(_camera())
    saved = {name: asyncio.Event() for name in tokens}
    refused: list[bytes] = []
    drains = [asyncio.create_task(_drain(ws, saved[name], refused)) for name, ws in sockets.items()]
    sessions = await asyncio.to_thread(app.wait_for_session, 300.0, count=len(tokens))
    by_user = {s.state.user: s for s in sessions}
    await _until(lambda: all(_ready(s) for s in by_user.values()), timeout_s=300.0)  # each tab opens its first pair
    await asyncio.sleep(1.0)  # and has finished drawing it
    latencies: list[float] = []

    async def save(name: str, round_no: int) -> None:
        session = by_user[name]
        pair = session.pair
        text = f"No, benchmark round {round_no} by {name}."
        await sockets[name].send(_update(pair.explanation._impl.uuid, text))
        await _until(lambda: pair.explanation.value == text)  # the server has the typed text (a tab sees its echo)
        saved[name].clear()
        t0 = time.perf_counter()
        await sockets[name].send(_update(pair.save._impl.uuid, True))
        try:
            await asyncio.wait_for(saved[name].wait(), timeout=30)
        except TimeoutError:
            return  # no "Saved": the count below says whether the event was lost
        latencies.append(time.perf_counter() - t0)

    for r in range(rounds):
        await asyncio.gather(*(save(name, r) for name in tokens))
        if r == rounds - 1:
            break
        for name in tokens:  # the queue's Next button, clicked as a tab clicks it
            session, shown = by_user[name], by_user[name].switches
            await sockets[name].send(_update(session.queue.moves._impl.uuid, "Next"))
            await _until(lambda s=session, n=shown: s.switches > n and _ready(s))  # the next pair is drawn
    for ws in sockets.values():
        await ws.close()
    for task in drains:
        task.cancel()
    texts = [f"No, benchmark round {r} by {name}." for r in range(rounds) for name in tokens]
    counts = {t: store.sql("SELECT count(*) FROM annotation_event WHERE new_explanation = ?", [t]).rows[0][0]
              for t in texts}
    return {
        "saves": len(texts),
        "committed": sum(1 for t in texts if counts[t] >= 1),
        "lost": sum(1 for t in texts if counts[t] == 0),
        "doubled": sum(1 for t in texts if counts[t] > 1),
        "refused": len(refused),
        "save_p50_ms": round(_pct(latencies, 0.5) * 1000, 1),
        "save_p95_ms": round(_pct(latencies, 0.95) * 1000, 1),
        "save_max_ms": round(max(latencies) * 1000, 1) if latencies else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--real", type=Path, required=True, help="a dataset folder (generated, e.g. the demo's)")
    parser.add_argument("--clients", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="failatlas-team-") as tmp:
        root = Path(tmp) / "ds"
        shutil.copytree(args.real, root, ignore=shutil.ignore_patterns("store.duckdb*", "reports", "exports"))
        with Store.open(root / "store.duckdb", root=root) as store:
            store.ingest()
            names = [f"annotator{i:02d}" for i in range(args.clients)]
            tokens = {name: users.add_user(store, name, role="annotator")[1] for name in names}
            assignments.create_batch(store, "bench", where="subtask >= 0", users=names, overlap=1,
                                     limit=args.clients * args.rounds)
            t0 = time.perf_counter()
            with ExplorerApp(store, host="127.0.0.1", port=0, robot_kind="collision") as app:
                result = asyncio.run(_run(app, store, tokens, args.rounds))
            print(json.dumps({"bench": "team_saves", "clients": args.clients, "rounds": args.rounds, **result,
                              "budget_p95_ms": 300.0, "seconds": round(time.perf_counter() - t0, 1),
                              "load_1m": round(os.getloadavg()[0], 2)}), flush=True)


if __name__ == "__main__":
    main()
