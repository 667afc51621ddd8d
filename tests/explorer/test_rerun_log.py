"""Rerun recordings: written by `failatlas rerun` and `generate --rerun`, read back with RrdReader."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

rerun = pytest.importorskip("rerun")
from rerun.chunk import RrdReader  # noqa: E402

from failgen_core.dataset.replay import find_shard, read_episode  # noqa: E402

RED = 0xE62828FF  # explorer.rerun.world.PERTURBED_RGBA, packed RGBA


def failatlas(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "explorer", *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A tiny dataset (a drawer task and a pick task, 64 px, three cameras) and its --rerun recordings."""
    base = tmp_path_factory.mktemp("rerun")
    root, recordings = base / "ds", base / "rrd"
    proc = failatlas("generate", "--out", str(root), "--tasks", "open_drawer,pick_and_lift", "--types",
                     "translation_x,grasp", "--seeds", "1", "--image-size", "64", "--renderer", "tiny",
                     "--rerun", str(recordings))
    assert proc.returncode == 0, proc.stderr
    assert "(0 failed)" in proc.stderr
    return root, recordings


def episodes(root: Path) -> list[dict]:
    rows: list[dict] = []
    for shard in sorted((root / "shards").iterdir()):
        rows += pq.read_table(shard / "episodes.parquet").to_pylist()
    return rows


def read_rrd(path: Path) -> tuple[list, dict[str, list[dict]]]:
    """Recordings and, per entity path, every row of every chunk (columns by name)."""
    reader = RrdReader(path)
    rows: dict[str, list[dict]] = defaultdict(list)
    for chunk in reader.stream().to_chunks():
        rows[chunk.entity_path] += chunk.to_record_batch().to_pylist()
    return reader.recordings(), rows


def column(rows: list[dict], name: str) -> list:
    return [r[name] for r in rows if r.get(name) is not None]


def test_generate_writes_one_recording_per_kept_episode(generated: tuple[Path, Path]) -> None:
    root, recordings = generated
    expected = {(e["task"], e["episode_id"]) for e in episodes(root)}
    found = {(p.parent.name, p.stem) for p in recordings.rglob("*.rrd")}
    assert found == expected and len(found) >= 3


def test_recording_content_matches_the_dataset(generated: tuple[Path, Path]) -> None:
    root, recordings = generated
    ep = next(e for e in episodes(root) if e["failure_type"] == "translation_x")
    replay = read_episode(root, ep["episode_id"])
    recs, rows = read_rrd(recordings / ep["task"] / f"{ep['episode_id']}.rrd")
    assert [r.recording_id for r in recs] == [ep["episode_id"]]

    # End-effector translations equal steps.parquet, on the step timeline.
    shard = root / "shards" / find_shard(root, ep["episode_id"])
    steps = sorted(pq.read_table(shard / "steps.parquet", filters=[("episode_id", "=", ep["episode_id"])]).to_pylist(),
                   key=lambda r: r["step"])
    ee = sorted((r for r in rows["/world/ee"] if r.get("Transform3D:translation") is not None), key=lambda r: r["step"])
    assert [r["step"] for r in ee] == [s["step"] for s in steps]
    assert np.array_equal(np.array([r["Transform3D:translation"][0] for r in ee], dtype=np.float32),
                          np.array([s["ee_pos"] for s in steps], dtype=np.float32))
    # The robot's grasp-point link (forward kinematics of the joints) sits on the recorded path.
    tip = sorted((r for r in rows["/world/robot/panda_grasptarget"] if r.get("Transform3D:translation")),
                 key=lambda r: r["step"])
    assert np.allclose([r["Transform3D:translation"][0] for r in tip], [s["ee_pos"] for s in steps], atol=3e-4)

    # One JPEG per camera and frame, at the frame's step, with a pinhole per camera.
    from PIL import Image

    for cam in ("front", "overhead", "wrist"):
        entity = rows[f"/world/cameras/{cam}/image"]
        images = [r for r in entity if r.get("EncodedImage:blob") is not None]
        poses = [r for r in rows[f"/world/cameras/{cam}"] if r.get("Transform3D:translation") is not None]
        assert sorted(r["step"] for r in poses) == list(replay.frame_steps)
        assert np.allclose(sorted(poses, key=lambda r: r["step"])[-1]["Transform3D:translation"][0],
                           replay.cameras[cam].at_frame(replay.num_frames - 1)[:3, 3], atol=1e-6)
        assert sorted(r["step"] for r in images) == list(replay.frame_steps)
        assert all(r["EncodedImage:media_type"] == ["image/jpeg"] for r in images)
        with Image.open(io.BytesIO(bytes(images[0]["EncodedImage:blob"][0]))) as im:
            assert im.size == (64, 64)
        assert column(entity, "Pinhole:image_from_camera")

    # The perturbed keyframe is red and names its type and parameters; the others are not red.
    delta_cm = json.loads(ep["params"])["delta_m"] * 100
    k = ep["failure_keyframe"]
    marker = rows[f"/world/keyframes/k{k}"][0]
    assert marker["Points3D:colors"] == [RED]
    # numbered as the questions number sub-tasks (from 1); the stored index k stays in the entity path
    assert marker["Points3D:labels"] == [f"sub-task {k + 1}: translation_x {delta_cm:+.1f} cm"]
    assert rows[f"/world/keyframes/k{k}/nominal"]
    others = [kk for kk in range(ep["num_keyframes"]) if kk != k]
    assert all(rows[f"/world/keyframes/k{kk}"][0]["Points3D:colors"] != [RED] for kk in others)
    # The nominal ghost path and the divergence marker.
    assert rows["/world/nominal/ee_path"] and rows["/world/nominal/divergence"]

    # Bodies and fixtures, grids per sub-task, texts, scalars.
    for body in replay.bodies:
        for link in body.links:
            poses = [r for r in rows[f"/world/bodies/{body.name}/{link.name}"] if r.get("Transform3D:translation")]
            assert len(poses) == len(steps)
            shapes = {v.shape for v in link.visuals}
            assert all(rows[f"/world/bodies/{body.name}/{link.name}/{s}{'es' if s == 'box' else 's'}"] for s in shapes)
    # A time timeline beside the step one: seconds since the episode start.
    seconds = [r["time"].total_seconds() if hasattr(r["time"], "total_seconds") else r["time"] / 1e9 for r in ee]
    assert np.allclose(seconds, [s["t"] for s in steps], atol=1e-6)
    grids = [r for r in rows["/grid"] if r.get("EncodedImage:blob") is not None]
    assert sorted(r["subtask"] for r in grids) == list(range(ep["num_keyframes"]))
    questions = {r["subtask"]: r["TextDocument:text"][0] for r in rows["/qa/question"]}
    qa = pq.read_table(shard / "qa.parquet", filters=[("episode_id", "=", ep["episode_id"])]).to_pylist()
    assert questions == {q["subtask"]: q["question"] for q in qa}
    assert len(column(rows["/scalars/gripper/opening_m"], "Scalars:scalars")) == len(steps)
    assert RrdReader(recordings / ep["task"] / f"{ep['episode_id']}.rrd").blueprints()


def test_fixture_links_move_with_the_drawer(generated: tuple[Path, Path]) -> None:
    root, recordings = generated
    ep = next(e for e in episodes(root) if e["task"] == "open_drawer" and e["failure_type"] == "none")
    _, rows = read_rrd(recordings / ep["task"] / f"{ep['episode_id']}.rrd")
    drawer = sorted((r for r in rows["/world/bodies/drawer/drawer"] if r.get("Transform3D:translation")),
                    key=lambda r: r["step"])
    cabinet = sorted((r for r in rows["/world/bodies/drawer/cabinet"] if r.get("Transform3D:translation")),
                     key=lambda r: r["step"])
    start = np.subtract(drawer[0]["Transform3D:translation"][0], cabinet[0]["Transform3D:translation"][0])
    end = np.subtract(drawer[-1]["Transform3D:translation"][0], cabinet[-1]["Transform3D:translation"][0])
    assert np.linalg.norm(end - start) > 0.09  # pulled open by at least 9 cm
    assert rows["/world/bodies/drawer/drawer/boxes"]


def test_curated_explanation_replaces_the_generated_one(generated: tuple[Path, Path], tmp_path: Path) -> None:
    from annotations.corrections import edit, get_label
    from store import Store

    root, _ = generated
    ep = next(e for e in episodes(root) if e["failure_type"] == "grasp")
    qa = read_episode(root, ep["episode_id"]).qa
    target = qa[ep["failed_subtask"]]
    new_text = "No, the fingers stayed open above the handle, corrected by a reviewer."
    with Store.open(root / "store.duckdb") as st:
        assert st.ingest().ok
        state = get_label(st, target.qa_id)
        edit(st, target.qa_id, author="tester", base_revision=state.revision, explanation=new_text)
        with st.transaction() as cur:
            cur.execute("INSERT INTO prediction_run (run_id, name, model, created_at) VALUES ('r1', 'cnn', 'tiny', now())")
            cur.execute("INSERT INTO prediction (run_id, qa_id, text, label, correct) VALUES "
                        "('r1', ?, 'Yes, the drawer opened.', 'yes', false)", [target.qa_id])
    out = tmp_path / "one.rrd"
    proc = failatlas("rerun", str(root), "--episode", ep["episode_id"], "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    _, rows = read_rrd(out)
    curated = {r["subtask"]: r["TextDocument:text"][0] for r in rows["/qa/curated"]}
    truth = {r["subtask"]: r["TextDocument:text"][0] for r in rows["/qa/ground_truth"]}
    assert new_text in curated[target.subtask] and "corrected by tester" in curated[target.subtask]
    assert target.explanation not in curated[target.subtask]
    assert target.explanation in truth[target.subtask]  # the generated text stays visible as such
    predictions = {r["subtask"]: r["TextDocument:text"][0] for r in rows["/qa/predictions"]}
    assert predictions[target.subtask].startswith("[cnn] yes (wrong): Yes, the drawer opened.")
    # --where goes through the store: several episodes, one recording each in a folder.
    folder = tmp_path / "many"
    proc = failatlas("rerun", str(root), "--where", "failure_type <> 'none'", "--out", str(folder))
    assert proc.returncode == 0, proc.stderr
    failures = {e["episode_id"] for e in episodes(root) if e["failure_type"] != "none"}
    assert {p.stem for p in folder.glob("*.rrd")} == failures
    proc = failatlas("rerun", str(root), "--where", "failure_type <> 'none'", "--out", str(tmp_path / "x.rrd"))
    assert proc.returncode == 2 and "need a folder" in proc.stderr
    proc = failatlas("rerun", str(root), "--where", "1=1; DELETE FROM episode", "--out", str(folder))
    assert proc.returncode == 2 and "--where" in proc.stderr
    (root / "store.duckdb").unlink()


def test_without_rerun_the_verb_says_how_to_install(generated: tuple[Path, Path], tmp_path: Path) -> None:
    root, _ = generated
    code = ("import sys; sys.modules['rerun'] = None; from explorer.cli import main; "
            f"raise SystemExit(main(['rerun', {str(root)!r}, '--episode', 'x', '--out', {str(tmp_path / 'a.rrd')!r}]))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "pip install 'failatlas[rerun]'" in proc.stderr


def test_logging_never_raises_into_its_caller(generated: tuple[Path, Path], tmp_path: Path) -> None:
    from explorer.rerun import ShardRecorder, try_save_episode

    root, _ = generated
    assert "failed" in (try_save_episode(tmp_path / "a.rrd", root, "0000000000000000") or "")
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    recorder = ShardRecorder(root, blocker)
    recorder.record_shard(sorted(p.name for p in (root / "shards").iterdir())[0])
    recorder.record_shard("no-such-shard")
    assert recorder.written == 0 and recorder.failed >= 2


def test_connect_streams_to_a_listening_viewer(generated: tuple[Path, Path]) -> None:
    import socket

    root, _ = generated
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen(
        [sys.executable, "-c", "import rerun as rr, sys, time; rec = rr.RecordingStream('viewer'); "
         f"print(rec.serve_grpc(grpc_port={port}), flush=True); time.sleep(120)"],
        stdout=subprocess.PIPE, text=True)
    try:
        url = server.stdout.readline().strip()
        assert url.endswith(f":{port}/proxy")
        eid = episodes(root)[0]["episode_id"]
        proc = failatlas("rerun", str(root), "--episode", eid, "--connect", url, "--no-store", "--timeout", "30")
        assert proc.returncode == 0, proc.stderr
        assert f"sent {eid}" in proc.stdout
    finally:
        server.kill()
        server.wait()


def test_generation_recorder_without_rerun_only_warns(generated: tuple[Path, Path], tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    from explorer.rerun import ShardRecorder

    root, _ = generated
    monkeypatch.setitem(sys.modules, "rerun", None)
    recorder = ShardRecorder(root, tmp_path / "rrd")
    recorder.record_shard(sorted(p.name for p in (root / "shards").iterdir())[0])
    assert not recorder.available and recorder.written == 0 and not (tmp_path / "rrd").exists()
    assert "pip install 'failatlas[rerun]'" in capsys.readouterr().err


def test_example_05_replays_and_writes_a_recording(tmp_path: Path) -> None:
    script = Path(__file__).resolve().parents[2] / "examples" / "05_replay_and_rerun.py"
    assert script.read_text().lstrip().startswith('"""')
    proc = subprocess.run([sys.executable, str(script), "--out", str(tmp_path / "ds"), "--image-size", "32"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "(perturbed)" in proc.stdout and "leaves the nominal path at step" in proc.stdout
    recs, rows = read_rrd(tmp_path / "ds" / "episode.rrd")
    assert len(recs) == 1 and "/world/bodies/drawer/drawer" in rows
