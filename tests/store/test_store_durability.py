"""kill -9 of the owner in the middle of a stream of committed writes loses no acknowledged write."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

from store import Store

WRITER = textwrap.dedent(
    """
    import sys
    from store import Store
    st = Store.open(sys.argv[1])
    event_id = 0
    while True:
        event_id += 1
        qa_id = f"qa{event_id % 7}"
        with st.transaction() as cur:
            cur.execute(
                "INSERT INTO annotation_event (event_id, qa_id, author, created_at, base_revision, action, "
                "new_label, new_status) VALUES (?, ?, 'writer', now()::TIMESTAMP, ?, 'edit', 'no', 'corrected')",
                [event_id, qa_id, event_id - 1],
            )
            cur.execute(
                "INSERT OR REPLACE INTO current_label (qa_id, label, status, revision, updated_by, updated_at) "
                "VALUES (?, 'no', 'corrected', ?, 'writer', now()::TIMESTAMP)",
                [qa_id, event_id],
            )
        print(event_id, flush=True)  # acknowledged only after COMMIT returned
    """
)


def test_kill_9_loses_no_acknowledged_write(tmp_path: Path) -> None:
    path = tmp_path / "store.duckdb"
    Store.open(path).close()  # create the schema first, so the writer starts writing at once
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    child = subprocess.Popen(
        [sys.executable, str(script), str(path)], stdout=subprocess.PIPE, text=True,
        cwd=Path(__file__).resolve().parents[2],
    )
    acked: list[int] = []
    assert child.stdout is not None
    try:
        for line in child.stdout:
            acked.append(int(line))
            if len(acked) >= 150:
                break
    finally:
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=20)
    assert child.returncode == -signal.SIGKILL
    assert len(acked) >= 150
    with Store.open(path) as st:  # the dead owner's lock is gone with it
        with st.cursor() as cur:
            stored = {r[0] for r in cur.execute("SELECT event_id FROM annotation_event").fetchall()}
            labels = dict(cur.execute("SELECT qa_id, revision FROM current_label").fetchall())
        assert set(acked) <= stored
        assert st.revision() >= max(acked)
        for qa_id, revision in labels.items():  # current labels agree with the events that were kept
            assert revision == max(e for e in stored if f"qa{e % 7}" == qa_id)
