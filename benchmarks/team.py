"""Concurrent saves of signed-in explorer clients: nothing lost or doubled, and how long a save takes.

Copies a dataset folder (generated, e.g. the demo's) to a temporary folder and indexes it, adds
``--clients`` annotators, assigns them ``clients x rounds`` pairs (one user per pair), and starts
the explorer in this process. Then ``--clients`` websocket clients connect, each with its own
user's token, exactly as a browser tab does (same handshake, Origin and token check, the same GUI
messages a tab sends). In each round every client types a new explanation into its pair's editor
and presses Save at the same moment, then moves to the next pair of its queue. A save's latency
runs from the Save click leaving the client until its event is committed in the store (polled
every 2 ms through the store the explorer owns). Prints one JSON line: saves sent, events
committed, lost, doubled, and the latency's p50 / p95 / max.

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


async def _drain(ws: Any) -> None:
    try:
        async for _ in ws:
            pass
    except websockets.exceptions.ConnectionClosed:
        return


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
    drains = [asyncio.create_task(_drain(ws)) for ws in sockets.values()]
    sessions = await asyncio.to_thread(app.wait_for_session, 300.0, count=len(tokens))
    by_user = {s.state.user: s for s in sessions}
    while any(s.state.qa_id is None for s in by_user.values()):  # each tab opens its queue's first pair
        await asyncio.sleep(0.05)
    latencies: list[float] = []
    expected: dict[str, int] = {}

    def committed(author: str, text: str) -> bool:
        rows = store.sql("SELECT count(*) FROM annotation_event WHERE author = ? AND new_explanation = ?",
                         [author, text]).rows
        return rows[0][0] > 0

    async def save(name: str, round_no: int) -> None:
        session = by_user[name]
        pair = session.pair
        text = f"No, benchmark round {round_no} by {name}."
        await sockets[name].send(_update(pair.explanation._impl.uuid, text))
        while pair.explanation.value != text:  # the server has the typed text (a tab waits for its echo too)
            await asyncio.sleep(0.002)
        t0 = time.perf_counter()
        await sockets[name].send(_update(pair.save._impl.uuid, True))
        while not await asyncio.to_thread(committed, name, text):
            if time.perf_counter() - t0 > 30:
                return  # counted as lost
            await asyncio.sleep(0.002)
        latencies.append(time.perf_counter() - t0)
        expected[text] = expected.get(text, 0) + 1

    for r in range(rounds):
        await asyncio.gather(*(save(name, r) for name in tokens))
        if r == rounds - 1:
            break
        for name in tokens:  # the queue's Next button, clicked as a tab clicks it
            before, t0 = by_user[name].state.qa_id, time.perf_counter()
            await sockets[name].send(_update(by_user[name].queue.moves._impl.uuid, "Next"))
            while by_user[name].state.qa_id == before and time.perf_counter() - t0 < 30:
                await asyncio.sleep(0.005)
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
