"""``failatlas serve`` and ``failatlas demo`` as a user runs them (real processes, real HTTP)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import urllib.error
import urllib.request
from collections.abc import Callable
from pathlib import Path

import pytest


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _listening_addresses(port: int) -> set[str]:
    """Local addresses (hex, as /proc/net/tcp writes them) listening on ``port``."""
    out = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            addr, hex_port = local.rsplit(":", 1)
            if int(hex_port, 16) == port and state == "0A":  # LISTEN
                out.add(addr)
    return out


def _stop_with_ctrl_c(proc: subprocess.Popen, err_path: Path) -> None:
    """Send Ctrl-C and wait for exit 0; on a hang, dump every thread's stack (faulthandler) into the failure."""
    proc.send_signal(signal.SIGINT)
    try:
        code = proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)  # PYTHONFAULTHANDLER=1: the child writes all thread stacks to stderr
        proc.wait(timeout=30)
        pytest.fail("serve did not stop within 30 s of Ctrl-C; its stderr:\n" + err_path.read_text()[-8000:])
    assert code == 0, err_path.read_text()[-4000:]


def _serve(args: list[str], err_path: Path, preexec_fn: Callable[[], None] | None = None) -> subprocess.Popen:
    """Start ``failatlas serve`` with stderr in a file (a pipe nobody reads can fill up and block the child)."""
    env = {**os.environ, "PYTHONFAULTHANDLER": "1"}
    with err_path.open("w") as err:
        return subprocess.Popen([sys.executable, "-m", "explorer", "serve", *args], stdout=subprocess.PIPE,
                                stderr=err, text=True, env=env, preexec_fn=preexec_fn)


def _ingested(root: Path) -> Path:
    from store import Store

    with Store.open(root / "store.duckdb", root=root) as st:
        st.ingest()
    return root


def test_serve_answers_on_loopback_and_stops_on_ctrl_c(dataset_copy: Path, tmp_path: Path) -> None:
    root = _ingested(dataset_copy)
    port = _free_port()
    err_path = tmp_path / "serve.err"
    proc = _serve([str(root), "--port", str(port), "--light-robot"], err_path)
    try:
        line = proc.stdout.readline()
        assert f"http://127.0.0.1:{port}/?token=" in line, line + err_path.read_text()
        url = next(word for word in line.split() if word.startswith("http://"))
        with urllib.request.urlopen(url, timeout=20) as resp:  # the printed address, token included
            assert resp.status == 200 and b"<html" in resp.read().lower()
        with pytest.raises(urllib.error.HTTPError) as refused:  # without the token: refused
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=20)
        assert refused.value.code == 403
        assert url.split("token=")[1] not in err_path.read_text()  # the token is printed once, never logged
        if Path("/proc/net/tcp").exists():
            assert _listening_addresses(port) == {"0100007F"}  # 127.0.0.1 only
        # the store is owned while serving: a second writer is refused at once, naming the owner
        other = subprocess.run([sys.executable, "-m", "explorer", "ingest", str(root)], capture_output=True, text=True,
                               timeout=60)
        assert other.returncode != 0 and str(proc.pid) in other.stderr
        _stop_with_ctrl_c(proc, err_path)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def _ignore_and_block_sigint() -> None:
    """What some parents hand down: SIGINT ignored and blocked (Python then never sees Ctrl-C)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_serve_stops_even_when_its_parent_ignored_ctrl_c(dataset_copy: Path, tmp_path: Path, sig: int) -> None:
    root = _ingested(dataset_copy)
    err_path = tmp_path / "serve.err"
    proc = _serve([str(root), "--port", str(_free_port()), "--light-robot"], err_path, _ignore_and_block_sigint)
    try:
        assert "http://" in proc.stdout.readline(), err_path.read_text()
        if sig == signal.SIGINT:
            _stop_with_ctrl_c(proc, err_path)
        else:
            proc.send_signal(sig)
            assert proc.wait(timeout=30) == 0, err_path.read_text()[-4000:]
        assert "stopping the explorer" in err_path.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_serve_refuses_a_missing_store(tmp_path: Path) -> None:
    (tmp_path / "ds").mkdir()
    res = subprocess.run([sys.executable, "-m", "explorer", "serve", str(tmp_path / "ds")], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 2 and "failatlas ingest" in res.stderr


def test_serve_refuses_a_shared_host_without_users_and_warns_with_them(dataset_copy: Path, tmp_path: Path) -> None:
    root = _ingested(dataset_copy)
    port = _free_port()
    res = subprocess.run([sys.executable, "-m", "explorer", "serve", str(root), "--port", str(port), "--host",
                          "0.0.0.0", "--light-robot"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "without users" in res.stderr and "failatlas users" in res.stderr, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and res.stdout == ""
    added = subprocess.run([sys.executable, "-m", "explorer", "users", str(root), "add", "ann", "--role", "annotator"],
                           capture_output=True, text=True, timeout=60)
    assert added.returncode == 0, added.stderr
    token = added.stdout.strip().splitlines()[-1].split()[-1]
    err_path = tmp_path / "serve.err"
    proc = _serve([str(root), "--port", str(port), "--host", "0.0.0.0", "--light-robot"], err_path)
    try:
        line = proc.stdout.readline()
        assert "http://" in line and "?token=<your token>" in line and token not in line
        _stop_with_ctrl_c(proc, err_path)
        assert "over plain HTTP" in err_path.read_text() and token not in err_path.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


@pytest.mark.skipif(os.environ.get("FAILATLAS_SKIP_SLOW") == "1", reason="FAILATLAS_SKIP_SLOW=1")
def test_demo_pipeline_small(tmp_path: Path) -> None:
    from explorer.demo import run_demo
    from store import Store

    lines: list[str] = []
    result = run_demo(tmp_path / "demo", workers=1, tasks=("pick_and_lift",), seeds=1, log=lines.append, epochs=1)
    assert result.episodes >= 3 and result.qa >= 3 * 3 and set(result.seconds) >= {"generate", "ingest", "check", "split"}
    assert any(line.startswith("[demo] generate:") for line in lines)
    assert "demo ready in" in result.summary()
    with Store.open(tmp_path / "demo" / "store.duckdb", create=False) as st:
        assert st.splits() and st.info()["qa"] == result.qa
        assert result.run_name == "demo-baseline" and "binary" in result.metrics
        kinds = {r[0] for r in st.sql("SELECT DISTINCT scope_kind FROM metric").rows}
        assert {"overall", "failure_type", "task"} <= kinds  # what the metrics tab shows


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_serve_exits_within_2_s_with_clients_connected(dataset_copy: Path, tmp_path: Path, sig: int) -> None:
    import asyncio
    import time

    import viser
    import websockets

    root = _ingested(dataset_copy)
    port = _free_port()
    err_path = tmp_path / "serve.err"
    env = {**os.environ, "PYTHONFAULTHANDLER": "1", "FAILATLAS_TOKEN": "exit-test-token"}
    with err_path.open("w") as err:
        proc = subprocess.Popen([sys.executable, "-m", "explorer", "serve", str(root), "--port", str(port),
                                 "--light-robot"], stdout=subprocess.PIPE, stderr=err, text=True, env=env)

    async def connect_then_stop() -> float:
        clients = [await websockets.connect(f"ws://127.0.0.1:{port}/?token=exit-test-token", open_timeout=60,
                                            subprotocols=[f"viser-v{viser.__version__}"], max_size=None)
                   for _ in range(3)]
        for ws in clients:
            await asyncio.wait_for(ws.recv(), timeout=60)
        await asyncio.sleep(2.0)  # the tabs' sessions are built and idle
        t0 = time.perf_counter()
        proc.send_signal(sig)
        while proc.poll() is None and time.perf_counter() - t0 < 30:
            await asyncio.sleep(0.02)
        return time.perf_counter() - t0

    try:
        assert "?token=" in proc.stdout.readline(), err_path.read_text()
        seconds = asyncio.run(connect_then_stop())
        assert proc.returncode == 0, err_path.read_text()[-4000:]
        assert seconds < 2.0, f"serve took {seconds:.2f} s to exit with 3 clients connected"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
