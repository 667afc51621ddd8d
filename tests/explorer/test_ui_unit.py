"""The explorer's UI objects driven against a real viser server on a free port (no browser).

Handles are set as the browser would set them (``handle.value = ...``, button clicks through the
panels' methods); callbacks then run in the calling thread.
"""

from __future__ import annotations

from datetime import datetime

import numpy as np
import pytest

from explorer.ui import images
from explorer.ui.app import ExplorerContext, ServerTarget
from explorer.ui.robot import load_panda, mesh_count
from explorer.ui.session import ClientSession
from explorer.ui.text import escape_markdown


def _session(store, server, user: str = "alice") -> ClientSession:
    ctx = ExplorerContext(store, user=user, robot_kind="collision")
    return ClientSession(ctx, ServerTarget(server))


def _failure_qa(store, failure_type: str) -> dict:
    rows = store.page(store_filter(failure_type=failure_type), limit=10).rows
    assert rows, f"no {failure_type} pair in the test dataset"
    return rows[0]


def store_filter(**kw):
    from store.queries import QAFilter

    return QAFilter(**kw)


def test_panda_meshes_resolve() -> None:
    assert mesh_count(load_panda("collision")) == 11  # one per collision file
    assert mesh_count(load_panda("visual")) == 41  # one per material of the visual files


def test_filter_counts_and_pages(store, server) -> None:
    s = _session(store, server)
    total = store.facets()["total"]
    assert s.state.total == total
    assert s.browse.task.handle.options[0] == f"all ({total})"
    assert f"{total}" in s.browse.summary.content
    n_grasp = store.facets(store_filter(failure_type="grasp"))["total"]
    label = next(o for o in s.browse.failure_type.handle.options if o.startswith("grasp ("))
    assert label == f"grasp ({n_grasp})"
    s.browse.failure_type.handle.value = label  # as the browser sets it
    assert s.state.choice.failure_type == "grasp"
    assert s.state.total == n_grasp and all(r["failure_type"] == "grasp" for r in s.state.page_rows)
    assert s.browse.failure_type.handle.value == label
    s.browse.set_filter(failure_type="all")
    s.state.page_size = 2
    s.browse.refresh()
    first = [r["qa_id"] for r in s.state.page_rows]
    s.browse.page(+1)
    second = [r["qa_id"] for r in s.state.page_rows]
    assert len(first) == 2 and second and not set(first) & set(second) and second[0] > first[-1]
    s.browse.page(-1)
    assert [r["qa_id"] for r in s.state.page_rows] == first


def test_text_filter_is_literal(store, server) -> None:
    s = _session(store, server)
    s.browse.text.value = "100%_<b>"
    s.browse._apply_text(None)
    assert s.state.total == 0 and "&lt;b&gt;" in s.browse.summary.content and "<b>" not in s.browse.summary.content
    s.browse.text.value = "gripper"
    s.browse._apply_text(None)
    assert s.state.total == store.facets(store_filter(text="gripper"))["total"] > 0


def test_select_draws_episode_with_nominal_and_keyframes(store, server) -> None:
    s = _session(store, server)
    qa = _failure_qa(store, "translation_x")
    s.browse.results.value  # noqa: B018 - the results list exists
    s.select(qa["qa_id"])
    ep = s.scene.episode
    assert ep.episode_id == qa["episode_id"] and ep.num_steps > 10
    assert {b.kind for b in ep.bodies} and set(ep.cameras) == {"front", "overhead", "wrist"}
    perturbed = [k for k in ep.keyframes if k.perturbed]
    assert perturbed and perturbed[0].label.startswith(f"k{perturbed[0].k} translation_x ") and "cm" in perturbed[0].label
    assert s.scene.nominal is not None and s.scene.nominal.failure_type == "none"
    assert s.scene.divergence_step is not None
    h, w = s.pair.grid.image.shape[:2]
    assert w >= 720 or h >= 340  # the grid fills its box in the pair panel
    assert "translation\\_x" in s.pair.truth.content
    assert s.last_switch_s < 5.0


def test_timeline_subtask_jump_and_nominal_toggle(store, server) -> None:
    s = _session(store, server)
    qa = _failure_qa(store, "translation_x")
    s.select(qa["qa_id"])
    ep = s.scene.episode
    k = len(ep.keyframes) - 1
    s.timeline.subtask.value = s.timeline.subtask.options[k]
    assert s.scene.row == ep.row_of_step(ep.keyframes[k].step_index)
    s.timeline.slider.value = int(ep.steps[5])  # the step box counts recorded steps, as the readout does
    assert s.scene.row == 5 and s.timeline.step_md.content.startswith(f"step {int(ep.steps[5])} ")
    s.toggle_nominal()
    assert s.scene.episode.episode_id == ep.source_episode_id and s.state.showing_nominal
    assert s.timeline.toggle.label == "Show failure episode"
    s.toggle_nominal()
    assert s.scene.episode.episode_id == ep.episode_id and not s.state.showing_nominal


def test_save_conflict_undo_and_escaping(store, server) -> None:
    import viser

    server_b = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)  # a second tab: its own scene
    try:
        _conflict_undo_escaping(store, server, server_b)
    finally:
        server_b.stop()


def _conflict_undo_escaping(store, server, server_b) -> None:
    alice, bob = _session(store, server, "alice"), _session(store, server_b, "bob")
    qa = _failure_qa(store, "grasp")
    alice.select(qa["qa_id"])
    bob.select(qa["qa_id"])
    markup = "No, <b>bold</b> **strong** [link](http://x) <script>alert(1)</script>"
    alice.pair.explanation.value = markup
    state = alice.pair.do_save()
    assert state is not None and state.revision > 0 and state.updated_by == "alice"
    assert store.qa(qa["qa_id"])["explanation"] == markup
    truth = alice.pair.truth.content
    assert "<b>" not in truth and "<script>" not in truth and "&lt;b&gt;" in truth and "\\*\\*strong\\*\\*" in truth
    assert "alice" in alice.pair.history.content
    # bob still edits the revision he was shown: refused, with who and when; his text is kept
    bob.pair.explanation.value = "No, bob's version."
    assert bob.pair.do_save() is None
    assert bob.pair.conflict is not None and bob.pair.conflict.updated_by == "alice"
    assert bob.pair.conflict_md.visible and "alice" in bob.pair.conflict_md.content
    assert bob.pair.explanation.value == "No, bob's version."
    assert store.qa(qa["qa_id"])["explanation"] == markup  # nothing overwritten
    assert ("Conflict", ) == bob.client.notifications[-1][:1]
    # undo restores the generator's text; the review status follows
    undone = alice.pair.do_review("undo")
    assert undone is not None and store.qa(qa["qa_id"])["explanation"] == qa["explanation"]
    accepted = alice.pair.do_review("accept")
    assert accepted.status == "accepted"
    assert alice.wait_refreshed()  # the results' counts are read again just after a save
    assert alice.browse.review.handle.options[0].startswith("all (")
    assert any(o.startswith("accepted (1)") for o in alice.browse.review.handle.options)


def test_next_unreviewed_skips_reviewed(store, server) -> None:
    s = _session(store, server)
    first = s.browse.go_next_unreviewed()
    assert first is not None and s.state.qa_id == first
    s.pair.do_review("accept")
    nxt = s.browse.go_next_unreviewed()
    assert nxt is not None and nxt != first
    assert store.qa(nxt)["review_status"] == "unreviewed"


def test_predictions_and_metrics(store, server) -> None:
    qa = _failure_qa(store, "grasp")
    with store.transaction() as cur:
        cur.execute("INSERT INTO prediction_run (run_id, name, model, created_at, settings) "
                    "VALUES ('run1', 'baseline', 'tiny-model', ?, '{}')", [datetime(2026, 1, 1)])
        cur.execute("INSERT INTO prediction (run_id, qa_id, text, label, correct) "
                    "VALUES ('run1', ?, 'Yes, <i>fine</i>.', 'yes', false)", [qa["qa_id"]])
    s = _session(store, server)
    assert s.metrics.overall.content.startswith("No evaluation yet")
    s.select(qa["qa_id"])
    assert "baseline" in s.pair.predictions.content and "&lt;i&gt;" in s.pair.predictions.content
    s.browse.set_filter(prediction_run="run1", correct="incorrect")
    assert s.state.total == 1 and s.state.page_rows[0]["qa_id"] == qa["qa_id"]
    with store.transaction() as cur:
        for scope, value, acc in (("failure_type", "grasp", 0.25), ("failure_type", "slip", 0.75),
                                  ("task", "pick_and_lift", 0.5), ("all", "all", 0.5)):
            cur.execute("INSERT INTO metric (run_id, metric, scope_kind, scope_value, value, settings) "
                        "VALUES ('run1', 'binary_accuracy', ?, ?, ?, '{}')", [scope, value, acc])
    s.metrics.refresh()
    assert "binary\\_accuracy **0.500**" in s.metrics.overall.content
    assert "| grasp | 0.250 |" in s.metrics.tables["failure_type"].content
    assert s.metrics.chart.visible and s.metrics.chart.image.shape[0] > 50


@pytest.mark.parametrize("text", ["<img src=x onerror=alert(1)>", "# title", "`code` | pipe", "a\nb"])
def test_escape_markdown_shows_text(text: str) -> None:
    out = escape_markdown(text)
    assert "<" not in out and "`" not in out.replace("\\`", "")
    assert not out.startswith("#")


def test_gallery_and_chart_images(tmp_path) -> None:
    sheet = images.gallery([("1", None), ("2", None)], columns=2, cell_width=100)
    assert sheet.shape[1] == 2 * 106 + 6
    chart = images.bar_chart(["a", "b"], {"acc": [0.5, None]}, title="t")
    assert chart.shape[2] == 3


def test_imported_episode_shows_grid_and_says_no_replay(tmp_path, server) -> None:
    from failgen_core.importers import import_llava
    from store import Store
    from tests.failgen_core.import_factory import good_source

    src = good_source(tmp_path / "src")
    src.write()
    root = tmp_path / "imported"
    import_llava(src.json_path, images=src.images, out=root)
    with Store.open(root / "store.duckdb", root=root) as st:
        st.ingest()
        s = _session(st, server)
        wide = next(r for r in st.page(limit=50).rows if r["qa_id"] == "7")  # the 12,000-px-wide grid
        s.select(wide["qa_id"])
        assert "No 3D replay was recorded for imported data" in s.replay_note.content
        # an empty scene: no episode nodes and no robot (nothing was simulated)
        assert s.scene.episode is None and not s.scene.node_names()
        assert not [n for n in server.scene._handle_from_node_name if n.startswith("/episode")]
        assert s.scene.robot.root_node.visible is False
        assert s.timeline.slider.disabled
        grid = s.pair.grid.image
        assert grid is not None and grid.shape[1] >= 720  # the downscaled view, fitted to the panel
        thumb = images.dataset_image(st, wide["grid_path"], variant="thumb")
        assert thumb is not None and "thumbs" in thumb.parts
        # the gallery cell of that grid is readable: the cell's width, folded into rows of real height
        cell = images.fold(images.read_rgb(images.gallery_source(st, wide["grid_path"], cell_width=180)), (180, 120))
        assert cell.shape[1] == 180 and cell.shape[0] >= 60, cell.shape


def test_a_wide_strip_is_folded_into_readable_rows() -> None:
    # a 12-frame single-row grid with 10-px separators, like an imported REFLECT grid
    frame, sep, n = (72, 128), 10, 12
    strip = np.full((frame[0], n * frame[1] + (n - 1) * sep, 3), 255, np.uint8)
    rng = np.random.default_rng(0)
    for i in range(n):
        x = i * (frame[1] + sep)
        strip[:, x:x + frame[1]] = rng.integers(0, 200, (frame[0], frame[1], 3), dtype=np.uint8)
    thumb = images.fold(strip, (180, 120))
    assert thumb.shape[1] == 180 and thumb.shape[0] >= 100  # shrunk as one row it would be 180x8
    assert images.thumbnail(strip, 180).shape[0] < 10
    cuts = images._cuts(strip, images.fold_rows(strip.shape, (180, 120)))
    assert all(strip[:, c].min() == 255 for c in cuts[1:-1])  # cut on separators, not through frames
    sheet = images.gallery([("1", None)], columns=1, cell_width=180)
    assert sheet.shape[1] == 180 + 12
    normal = np.zeros((288, 672, 3), np.uint8)  # a generated 3x7 grid keeps one row
    assert images.fold_rows(normal.shape, (180, 120)) == 1 and images.fold(normal, (180, 120)).shape == (77, 180, 3)


def test_a_damaged_grid_is_not_shown(store, server) -> None:
    """A grid whose bytes no longer match the checksum its writer recorded (valid PNG signature and
    end marker, damaged body) is replaced by a notice in the pair panel, without decoding it."""
    row = store.qa(_failure_qa(store, "grasp")["qa_id"])
    assert row["grid_sha256"]
    s = _session(store, server)
    s.select(row["qa_id"])
    shown = np.asarray(s.pair.grid.image)
    assert shown.shape != images.placeholder("grid image missing", (640, 200)).shape  # the real grid
    path = store.resolve_path(row["grid_path"])
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle:middle + 64] = bytes(b ^ 0x5A for b in data[middle:middle + 64])
    path.write_bytes(bytes(data))
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[-8:-4] == b"IEND"  # passes a header/trailer check
    s.select(row["qa_id"])
    expected = images.placeholder("grid image damaged (checksum mismatch)", (640, 200))
    assert np.array_equal(np.asarray(s.pair.grid.image), expected)
    assert images.grid_problem(store, row["grid_path"], None) is None  # without a checksum: the quick check
