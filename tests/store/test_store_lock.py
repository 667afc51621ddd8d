"""The single-owner rule: a second opener fails at once, naming the owner's pid and command."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from store import Store, StoreLockedError

HOLDER = textwrap.dedent(
    """
    import sys
    from store import Store
    st = Store.open(sys.argv[1])
    print("ready", flush=True)
    sys.stdin.read()  # hold the store until the parent closes our stdin
    st.close()
    """
)


def test_second_process_is_refused_with_owner_pid(tmp_path: Path) -> None:
    path = tmp_path / "store.duckdb"
    script = tmp_path / "hold_store.py"
    script.write_text(HOLDER)
    child = subprocess.Popen(
        [sys.executable, str(script), str(path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        cwd=Path(__file__).resolve().parents[2],
    )
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "ready"
        start = time.perf_counter()
        with pytest.raises(StoreLockedError) as info:
            Store.open(path)
        assert time.perf_counter() - start < 1.0  # fails at once, does not wait
        assert info.value.pid == child.pid
        message = str(info.value)
        assert f"pid {child.pid}" in message and "hold_store.py" in message and str(path) in message
    finally:
        assert child.stdin is not None
        child.stdin.close()
        child.wait(timeout=20)
    with Store.open(path) as st:  # released when the owner closed
        assert st.revision() == 0


def test_second_open_in_the_same_process_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "store.duckdb"
    with Store.open(path):
        with pytest.raises(StoreLockedError, match="in use by pid"):
            Store.open(path)
    with Store.open(path) as again:
        assert not again.closed
    assert again.closed


def test_closed_store_refuses_requests(tmp_path: Path) -> None:
    st = Store.open(tmp_path / "store.duckdb")
    st.close()
    st.close()  # idempotent
    with pytest.raises(Exception, match="closed"):
        st.revision()


def test_threads_share_one_store(ingested: Store) -> None:
    import threading

    from annotations import corrections
    from store import QAFilter

    errors: list[BaseException] = []
    ids = [r["qa_id"] for r in ingested.page(limit=40).rows]

    def browse(n: int) -> None:
        try:
            for i in range(10):
                ingested.page(QAFilter(label="no"), after_qa_id=ids[i], limit=5)
                ingested.facets(QAFilter(task="pick_cube"))
                corrections.accept(ingested, ids[n * 10 + i], author=f"t{n}", base_revision=0)
        except BaseException as exc:  # collected and re-raised in the main thread
            errors.append(exc)

    threads = [threading.Thread(target=browse, args=(n,)) for n in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert ingested.stats()["by_review_status"]["accepted"] == 40


def test_a_file_that_is_not_a_store_is_reported(tmp_path: Path) -> None:
    from store import StoreError

    path = tmp_path / "store.duckdb"
    path.write_bytes(b"this is not a database" * 100)
    with pytest.raises(StoreError, match="cannot open store"):
        Store.open(path)
    path.unlink()
    with Store.open(path):  # and the failed open released the lock
        pass
