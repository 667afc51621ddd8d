"""kill -9 of the owner in the middle of a stream of committed writes loses no acknowledged write."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

from store import Store
from store.synthetic import write_synthetic_dataset_json, write_synthetic_shard

WRITER = textwrap.dedent(
    """
    import sys
    from annotations import corrections
    from store import Store
    st = Store.open(sys.argv[1])
    with st.cursor() as cur:
        ids = [r[0] for r in cur.execute("SELECT qa_id FROM qa ORDER BY qa_id LIMIT 7").fetchall()]
    revision = dict.fromkeys(ids, 0)
    n = 0
    while True:
        n += 1
        qa_id = ids[n % 7]
        state = corrections.edit(st, qa_id, author="writer", base_revision=revision[qa_id],
                                 explanation=f"No, edit {n}.")
        revision[qa_id] = state.revision
        print(state.revision, qa_id, flush=True)  # acknowledged only after edit() returned (COMMIT)
    """
)


def test_kill_9_loses_no_acknowledged_write(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    write_synthetic_dataset_json(root)
    write_synthetic_shard(root, "shard-000", n_episodes=3, seed=0)
    path = root / "store.duckdb"
    with Store.open(path) as st:  # ingest first, so the writer starts editing at once
        assert st.ingest().rows == 12
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    child = subprocess.Popen(
        [sys.executable, str(script), str(path)], stdout=subprocess.PIPE, text=True,
        cwd=Path(__file__).resolve().parents[2],
    )
    acked: dict[int, str] = {}
    assert child.stdout is not None
    try:
        for line in child.stdout:
            revision, qa_id = line.split()
            acked[int(revision)] = qa_id
            if len(acked) >= 150:
                break
    finally:
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=20)
    assert child.returncode == -signal.SIGKILL
    assert len(acked) >= 150
    with Store.open(path) as st:  # the dead owner's lock is gone with it
        with st.cursor() as cur:
            stored = dict(cur.execute("SELECT event_id, qa_id FROM annotation_event").fetchall())
            explained = dict(cur.execute("SELECT event_id, new_explanation FROM annotation_event").fetchall())
            labels = {r[0]: r[1:] for r in cur.execute(
                "SELECT qa_id, revision, explanation FROM current_label").fetchall()}
        assert set(acked.items()) <= set(stored.items())
        assert st.revision() >= max(acked)
        assert set(labels) == set(acked.values())
        for qa_id, (revision, explanation) in labels.items():  # current labels agree with the events kept
            assert revision == max(e for e, q in stored.items() if q == qa_id)
            assert explanation == explained[revision]
