"""Benchmark of the explorer (viser) server side; prints JSON lines.

* ``switch``: selecting a QA pair of another episode (scene update + grid + panels), on a synthetic
  1,000-episode store (robot-only replays: synthetic shards have no scene records) and, with
  ``--real ROOT``, on a generated dataset (bodies, cameras, nominal ghost). Budget p50 <= 300 ms.
* ``filter_page``: changing a filter in the browse panel (facet counts + keyset page + the results
  list and the page's gallery) on a 1M-QA synthetic store. Budget p50 <= 100 ms.
* ``replay``: steps per second pushed to a tab while a headless Chromium is connected (with
  ``--browser``; else to the server's shared scene). Budget >= 30 steps/s.
* ``click_to_grid`` (with ``--real ROOT --browser``): in headless Chromium, from choosing a pair of
  another episode in the results list to the new grid image decoded in the page (p50 / p95), beside
  the server-side time of the same switches; each switch also reports whether its episode was
  already loaded and how many scene nodes it replaced, to tell the slow switches apart.

The robot uses its collision meshes (the mesh kind does not change per-step cost: the same joint
frames move). Each line carries the 1-minute load average: other work on the machine slows every figure.

Usage::

    .venv/bin/python benchmarks/ui.py --real data/demo --browser
    .venv/bin/python benchmarks/ui.py --qa-rows 200000      # a smaller store for a quick look
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
sys.path.insert(0, str(_HERE.parent))  # the repository root: tests.explorer.browser (Chromium flags)

import viser  # noqa: E402

from explorer.ui.app import ExplorerApp, ExplorerContext, ServerTarget  # noqa: E402
from explorer.ui.session import ClientSession  # noqa: E402
from store import Store  # noqa: E402
from store.synthetic import write_synthetic_dataset_json, write_synthetic_shard  # noqa: E402

BUDGETS = {"switch_p50_ms": 300.0, "filter_page_p50_ms": 100.0, "replay_steps_per_s": 30.0}


def emit(**fields: Any) -> None:
    """Print one JSON line with the load average."""
    print(json.dumps({**fields, "load_1m": round(os.getloadavg()[0], 2)}), flush=True)


def pct(values: list[float], q: float) -> float:
    """The q-quantile (0..1)."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def synthetic_store(root: Path, episodes: int, *, steps: int, shard_episodes: int = 50_000) -> Store:
    """A synthetic dataset of ``episodes`` x 4 QA pairs in shards of ``shard_episodes``, ingested."""
    write_synthetic_dataset_json(root)
    i = 0
    left = episodes
    while left > 0:
        n = min(shard_episodes, left)
        write_synthetic_shard(root, f"shard-{i:04d}", n_episodes=n, keyframes=4, steps_per_episode=steps, seed=i)
        left -= n
        i += 1
    st = Store.open(root / "store.duckdb", root=root)
    st.ingest()
    return st


def session_over(st: Store, server: viser.ViserServer) -> ClientSession:
    """A session driven without a browser (the server's shared GUI and scene)."""
    return ClientSession(ExplorerContext(st, user="bench", robot_kind="collision"), ServerTarget(server))


def bench_switch(st: Store, label: str, reps: int) -> None:
    """p50/p95 of selecting a pair of another (uncached) episode."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        s = session_over(st, server)
        rows = st.sql("SELECT qa_id FROM qa USING SAMPLE 200 ROWS").rows
        ids = [r[0] for r in rows]
        random.Random(0).shuffle(ids)
        s.select(ids[0])
        ms = []
        for qa_id in ids[1:reps + 1]:
            start = time.perf_counter()
            s.select(qa_id)
            ms.append((time.perf_counter() - start) * 1000)
        emit(bench="switch", store=label, episodes=st.info()["episodes"], reps=len(ms),
             p50_ms=round(pct(ms, 0.5), 1), p95_ms=round(pct(ms, 0.95), 1), budget_p50_ms=BUDGETS["switch_p50_ms"])
    finally:
        server.stop()


def bench_filter_page(st: Store, reps: int) -> None:
    """p50/p95 of a filter change in the browse panel (counts + page + results + gallery)."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        s = session_over(st, server)
        known = s.ctx.known()
        choices = [{"task": t} for t in known.tasks[:4]] + [{"failure_type": f} for f in known.failure_types[:4]] + [
            {"review_status": "unreviewed"}, {"task": "all", "failure_type": "all", "review_status": "all"}]
        ms, page_ms = [], []
        for i in range(reps):
            choice = choices[i % len(choices)]
            start = time.perf_counter()
            s.browse.set_filter(**choice)
            ms.append((time.perf_counter() - start) * 1000)
            start = time.perf_counter()
            s.browse.page(+1)
            page_ms.append((time.perf_counter() - start) * 1000)
        emit(bench="filter_page", qa=st.info()["qa"], reps=reps, p50_ms=round(pct(ms, 0.5), 1),
             p95_ms=round(pct(ms, 0.95), 1), next_page_p50_ms=round(pct(page_ms, 0.5), 1),
             budget_p50_ms=BUDGETS["filter_page_p50_ms"])
    finally:
        server.stop()


def bench_replay(st: Store, *, browser: bool, steps: int) -> None:
    """Steps per second of the timeline pushing poses to a tab."""
    if not browser:
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        try:
            s = session_over(st, server)
            _replay(s, steps, "server scene (no browser)")
        finally:
            server.stop()
        return
    from playwright.sync_api import sync_playwright

    from tests.explorer.browser import CHROMIUM_FLAGS, chromium_path

    with ExplorerApp(st, host="127.0.0.1", port=0, user="bench", robot_kind="collision") as app, sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_FLAGS, headless=True)
        page = b.new_context(viewport={"width": 1920, "height": 1080}).new_page()
        page.goto(app.url)
        s = app.wait_for_session(60)[0]
        page.locator("canvas").first.wait_for(state="visible", timeout=120_000)
        _replay(s, steps, "headless chromium tab")
        b.close()


# True once an <img> whose source is not among ``before`` has decoded (the pair panel's new grid).
_NEW_IMAGE_JS = """(before) => Array.from(document.querySelectorAll('img')).some(
    (img) => !before.includes(img.src) && img.complete && img.naturalWidth > 100)"""


def bench_click_to_grid(st: Store, *, switches: int, scene: bool = True, canvas: bool = True) -> None:
    """Click-to-grid in headless Chromium: choose a pair of another episode in the Result dropdown,
    wait until its grid image has decoded in the page. ``scene=False`` leaves the 3D scene alone
    (the pair panel alone is updated): the difference is what drawing the episode costs the page.
    ``canvas=False`` hides the 3D canvas (no WebGL frames are painted): what painting costs."""
    import re

    from playwright.sync_api import sync_playwright

    from tests.explorer.browser import CHROMIUM_FLAGS, chromium_path, wait_until

    with ExplorerApp(st, host="127.0.0.1", port=0, user="bench", robot_kind="collision") as app, sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_FLAGS, headless=True)
        page = b.new_context(viewport={"width": 1920, "height": 1080}).new_page()
        page.set_default_timeout(120_000)
        page.goto(app.url)
        s = app.wait_for_session(60)[0]
        page.locator("canvas").first.wait_for(state="visible", timeout=120_000)
        wait_until(lambda: s.state.qa_id is not None, 60, "the first pair")
        if not scene:
            s._show_episode = lambda *_a, **_k: None  # type: ignore[method-assign]
        if not canvas:
            page.add_style_tag(content="canvas { display: none !important; }")
        page.wait_for_timeout(3000)  # shaders compile on the first frames (software WebGL)
        field = page.locator("xpath=(//*[normalize-space(text())='Result']/following::input)[1]")
        ms, server_ms, slow = [], [], []
        last_episode = s.state.episode_id
        for i in range(switches):
            rows = s.state.page_rows
            # the next row of another episode (round robin over the page)
            j, row = next((j, r) for j, r in ((k % len(rows), rows[k % len(rows)]) for k in range(i * 7, i * 7 + len(rows)))
                          if r["episode_id"] != last_episode)
            loaded, done = s.ctx.episodes.loaded(), s.switches
            before = page.evaluate("Array.from(document.querySelectorAll('img')).map((img) => img.src)")
            nodes_before = len(s.scene.node_names())
            field.click()
            option = page.get_by_role("option", name=re.compile("^" + re.escape(f"{s.browse._row_number(j)}. ")))
            start = time.perf_counter()
            option.first.click()
            page.wait_for_function(_NEW_IMAGE_JS, arg=before, timeout=60_000)
            elapsed = (time.perf_counter() - start) * 1000
            wait_until(lambda: s.switches > done, 30, "the server to show the pair")  # noqa: B023 - waited here
            ms.append(elapsed)
            server_ms.append(s.last_switch_s * 1000)
            slow.append({"ms": round(elapsed), "server_ms": round(s.last_switch_s * 1000), "task": row["task"],
                         "first_load": s.ctx.episodes.loaded() > loaded, "nodes_removed": nodes_before, "nodes_added": len(s.scene.node_names())})
            last_episode = row["episode_id"]
            page.wait_for_timeout(300)
        emit(bench="click_to_grid", target="headless chromium tab", scene=scene, canvas=canvas, switches=len(ms), p50_ms=round(pct(ms, 0.5), 1),
             p95_ms=round(pct(ms, 0.95), 1), server_p50_ms=round(pct(server_ms, 0.5), 1),
             server_p95_ms=round(pct(server_ms, 0.95), 1), per_switch=slow)
        b.close()


def _replay(s: ClientSession, steps: int, target: str) -> None:
    ep = s.scene.episode
    n = min(steps, ep.num_steps) if ep is not None else 0
    if n < 2:
        emit(bench="replay", error="no episode with steps")
        return
    start = time.perf_counter()
    for i in range(n):
        s.timeline.seek(i)
    elapsed = time.perf_counter() - start
    emit(bench="replay", target=target, steps=n, bodies=len(ep.bodies), cameras=len(ep.cameras),
         steps_per_s=round(n / elapsed, 1), budget_steps_per_s=BUDGETS["replay_steps_per_s"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=1000, help="episodes of the switch store")
    parser.add_argument("--qa-rows", type=int, default=1_000_000, help="QA rows of the filter store")
    parser.add_argument("--reps", type=int, default=30)
    parser.add_argument("--real", type=Path, default=None, help="a generated dataset with an ingested store")
    parser.add_argument("--browser", action="store_true", help="measure replay and click-to-grid in headless Chromium")
    parser.add_argument("--switches", type=int, default=30, help="pair switches of the click-to-grid benchmark")
    parser.add_argument("--without-scene", action="store_true",
                        help="click_to_grid updating the pair panel only (what the 3D scene costs the page)")
    parser.add_argument("--hide-canvas", action="store_true",
                        help="click_to_grid with the 3D canvas hidden (what painting WebGL frames costs the page)")
    parser.add_argument("--only", choices=("switch", "filter_page", "replay", "click_to_grid"), default=None,
                        help="run one benchmark only (click_to_grid and replay need --real)")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="failatlas-ui-bench-"))
    try:
        def wanted(name: str) -> bool:
            return args.only in (None, name)

        if wanted("switch"):
            # the generator writes one shard per (task, seed), about 10-25 episodes: shards of 25 here
            with synthetic_store(work / "small", args.episodes, steps=400, shard_episodes=25) as st:
                bench_switch(st, "synthetic", args.reps)
        if args.real is not None:
            with Store.open(args.real / "store.duckdb", root=args.real, create=False) as st:
                if wanted("switch"):
                    bench_switch(st, f"generated {args.real.name}", args.reps)
                if wanted("replay"):
                    bench_replay(st, browser=args.browser, steps=300)
                if args.browser and wanted("click_to_grid"):
                    bench_click_to_grid(st, switches=args.switches, scene=not args.without_scene,
                                        canvas=not args.hide_canvas)
        if wanted("filter_page"):
            with synthetic_store(work / "large", args.qa_rows // 4, steps=1) as st:
                bench_filter_page(st, args.reps)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
