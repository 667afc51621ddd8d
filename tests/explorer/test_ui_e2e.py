"""End to end in headless Chromium: open the explorer, filter, select, see the scene and the grid,
edit and save an explanation, reload and see it; a second browser context edits the same pair and
is shown the conflict. One browser for the whole module; screenshots go under ``tmp_path``
(and to ``$FAILATLAS_SCREENSHOT_DIR`` when set: that is how docs/screenshots/ are made).
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.explorer.browser import CHROMIUM_FLAGS, chromium_path, wait_until

playwright_api = pytest.importorskip("playwright.sync_api")
if chromium_path() is None and os.environ.get("CI"):
    raise RuntimeError("CI needs the system chromium for the explorer's browser tests (apt-get install chromium)")
pytestmark = pytest.mark.skipif(chromium_path() is None, reason="needs the system chromium (apt install chromium)")

VIEWPORT = {"width": 1920, "height": 1080}


@pytest.fixture(scope="module")
def browser() -> Iterator:
    """One headless Chromium for every test of this module."""
    with playwright_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_FLAGS, headless=True)
        yield b
        b.close()


@pytest.fixture
def app(store) -> Iterator:
    from explorer.ui import ExplorerApp

    robot = os.environ.get("FAILATLAS_E2E_ROBOT", "collision")
    with ExplorerApp(store, host="127.0.0.1", port=0, user="e2e", robot_kind=robot) as running:
        yield running


def _newest_session(app, count: int):
    sessions = app.wait_for_session(60, count=count)
    return max(sessions, key=lambda s: s.client.client_id)


def _open(browser, app, count: int):
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    # software WebGL: the first input after the scene loads can wait ~20 s while shaders compile
    page.set_default_timeout(120_000)
    page.goto(app.url)
    session = _newest_session(app, count)
    page.locator("canvas").first.wait_for(state="visible", timeout=60_000)
    wait_until(lambda: session.state.qa_id is not None, what="the first pair to be shown")
    _dismiss_notices(page)
    return context, page, session


def _dismiss_notices(page) -> None:
    """Close viser's "software WebGL" notice: while it is open, the page repaints ~1 CPU core (measured)."""
    close = page.locator("[class*='Notification'] button")
    for i in range(close.count()):
        try:
            close.nth(i).click(timeout=5_000)
        except playwright_api.Error:
            pass
    if close.count():
        page.wait_for_timeout(1_500)  # the notice fades out


def _field(page, label: str, tag: str = "input"):
    """The input (or textarea) nearest after a label text (Mantine does not link labels)."""
    return page.locator(f"xpath=(//*[normalize-space(text())='{label}']/following::{tag})[1]")


def _fill(page, session_value, label: str, text: str, tag: str = "input") -> None:
    box = _field(page, label, tag)
    box.click()
    box.fill(text)
    # the browser sends GUI updates through a 50 ms throttle: wait for the server to see the text
    wait_until(lambda: session_value() == text, what=f"{label!r} to reach the server")


def _choose(page, label: str, option: str) -> None:
    _field(page, label).click()
    page.get_by_role("option", name=re.compile(option)).first.click()


def _click(page, handle) -> None:
    page.locator(f"[id='{handle._impl.uuid}']").click()


def _shot(page, tmp_path: Path, name: str) -> Path:
    path = tmp_path / f"{name}.png"
    _dismiss_notices(page)  # viser's "software WebGL" notice
    page.screenshot(path=str(path), timeout=180_000)
    out = os.environ.get("FAILATLAS_SCREENSHOT_DIR")
    if out:  # the README's screenshots: 1440 px wide, 256 colours
        from PIL import Image

        Path(out).mkdir(parents=True, exist_ok=True)
        with Image.open(path) as img:
            small = img.convert("RGB").resize((1440, round(img.height * 1440 / img.width)), Image.Resampling.LANCZOS)
            small.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(Path(out) / path.name, optimize=True)
    return path


def _filter_and_select(page, session, failure_type: str) -> str:
    _choose(page, "Failure type", f"^{failure_type} \\(")
    wait_until(lambda: session.state.choice.failure_type == failure_type and session.state.page_rows and all(
        r["failure_type"] == failure_type for r in session.state.page_rows), what="the filter to apply")
    first = session.state.page_rows[0]
    _choose(page, "Result", re.escape("1. "))
    wait_until(lambda: session.state.qa_id == first["qa_id"] and session.scene.episode is not None
               and session.scene.episode.episode_id == first["episode_id"], what="the pair and its episode")
    return first["qa_id"]


def _grid_shown(page) -> bool:
    """An image fills the pair panel's grid box (720 px wide, or 340 px tall)."""
    return any((b := img.bounding_box()) and (b["width"] >= 700 or b["height"] >= 330) for img in page.locator("img").all())


def _assert_editor_above_the_fold(page, session) -> None:
    """Save, Accept, Reject and Undo lie inside the 1920x1080 viewport without scrolling; the
    explanation box is several lines tall."""
    assert page.evaluate("window.scrollY") == 0
    boxes = {"Save": page.locator(f"[id='{session.pair.save._impl.uuid}']").bounding_box()}
    for name in ("Accept", "Reject", "Undo"):
        boxes[name] = page.get_by_role("button", name=name, exact=True).bounding_box()
    for name, box in boxes.items():
        assert box is not None, f"{name} is not shown"
        assert box["x"] >= 0 and box["y"] >= 0, (name, box)
        assert box["x"] + box["width"] <= VIEWPORT["width"] and box["y"] + box["height"] <= VIEWPORT["height"], (name, box)
    text = _field(page, "Explanation", "textarea").bounding_box()
    assert text is not None and text["height"] >= 80, text  # viser's default is two lines (about 40 px)


def test_browse_select_edit_reload_conflict(browser, app, store, tmp_path: Path) -> None:
    ctx_a, page, alice = _open(browser, app, 1)
    _fill(page, lambda: alice.state.annotator, "Annotator", "alice")
    qa_id = _filter_and_select(page, alice, "translation_x")
    # the 3D canvas fills the space between the panels; the grid is legible (fills its 720x340 box)
    canvas = page.locator("canvas").first.bounding_box()
    assert canvas and canvas["width"] > 600 and canvas["height"] > 600
    wait_until(lambda: _grid_shown(page), what="the grid image in the pair panel")
    _shot(page, tmp_path, "explorer_replay")
    assert os.path.getsize(tmp_path / "explorer_replay.png") > 50_000
    _assert_editor_above_the_fold(page, alice)

    text = "No, the gripper closed <b>beside</b> the **cube** (edited in e2e)."
    _fill(page, lambda: alice.pair.explanation.value, "Explanation", text, tag="textarea")
    _click(page, alice.pair.save)
    wait_until(lambda: store.qa(qa_id)["explanation"] == text, what="the save to reach the store")
    assert store.qa(qa_id)["updated_by"] == "alice"
    # the explanation is shown as text: no <b> element, the characters themselves are on the page
    page.get_by_text("<b>beside</b>", exact=False).first.wait_for(timeout=20_000)
    assert page.locator("b", has_text="beside").count() == 0

    page.reload()
    alice2 = _newest_session(app, 1)
    page.locator("canvas").first.wait_for(state="visible", timeout=60_000)
    wait_until(lambda: alice2.state.qa_id is not None, what="the reloaded tab")
    _dismiss_notices(page)
    assert alice2.state.annotator == "e2e"  # a reload is a new tab: its own state
    _fill(page, lambda: alice2.state.annotator, "Annotator", "alice")
    assert _filter_and_select(page, alice2, "translation_x") == qa_id
    wait_until(lambda: _field(page, "Explanation", "textarea").input_value() == text, what="the saved text after reload")

    # a second browser context shows the same pair; alice saves again; bob's stale save is refused
    ctx_b, page_b, bob = _open(browser, app, 2)
    _fill(page_b, lambda: bob.state.annotator, "Annotator", "bob")
    assert _filter_and_select(page_b, bob, "translation_x") == qa_id
    second = text.replace("edited", "edited twice")
    _fill(page, lambda: alice2.pair.explanation.value, "Explanation", second, tag="textarea")
    _click(page, alice2.pair.save)
    wait_until(lambda: store.qa(qa_id)["explanation"] == second, what="alice's second save")
    mine = "No, bob thinks the grasp slipped."
    _fill(page_b, lambda: bob.pair.explanation.value, "Explanation", mine, tag="textarea")
    _click(page_b, bob.pair.save)
    page_b.get_by_text("Conflict — not saved", exact=False).first.wait_for(timeout=30_000)
    assert "alice" in bob.pair.conflict_md.content
    assert store.qa(qa_id)["explanation"] == second  # nothing overwritten
    assert _field(page_b, "Explanation", "textarea").input_value() == mine  # bob's text kept
    _shot(page_b, tmp_path, "explorer_conflict")
    ctx_b.close()
    ctx_a.close()


def test_imported_dataset_shows_grid_without_replay(browser, tmp_path: Path) -> None:
    from explorer.ui import ExplorerApp
    from failgen_core.importers import import_llava
    from store import Store
    from tests.failgen_core.import_factory import good_source

    src = good_source(tmp_path / "src")
    src.write()
    root = tmp_path / "imported"
    import_llava(src.json_path, images=src.images, out=root)
    with Store.open(root / "store.duckdb", root=root) as st:
        st.ingest()
        robot = os.environ.get("FAILATLAS_E2E_ROBOT", "collision")
        with ExplorerApp(st, host="127.0.0.1", port=0, user="e2e", robot_kind=robot) as app:
            context, page, session = _open(browser, app, 1)
            page.get_by_role("tab", name="Replay").click()
            page.get_by_text("No 3D replay was recorded").first.wait_for(state="visible", timeout=60_000)
            wait_until(lambda: _grid_shown(page), what="the imported grid in the pair panel")
            _shot(page, tmp_path, "e2e_imported")
            context.close()


def _open_as(browser, app, token: str):
    """A new browser context signed in with ``token``; its page and the tab's session."""
    before = set(app.sessions)
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.set_default_timeout(120_000)
    page.goto(f"{app.base_url}?token={token}")
    new = wait_until(lambda: [s for cid, s in list(app.sessions.items()) if cid not in before], timeout_s=60,
                     what="the signed-in tab")
    session = new[0]
    wait_until(lambda: session.state.qa_id is not None and session.state.user is not None,
               what="the tab to be signed in")
    _dismiss_notices(page)
    return context, page, session


def test_team_queue_and_adjudication(browser, tmp_path: Path) -> None:
    """Two annotators and a reviewer: alice works through her queue in the browser, bob (through the
    library) disagrees on one pair, the reviewer settles it in the browser and the export carries it."""
    import pyarrow.parquet as pq

    from annotations import assignments, corrections, splits, users
    from annotations.exports import ExportOptions, export
    from explorer.ui import ExplorerApp
    from store import Store
    from tests.annotations.curation_factory import make_dataset

    tokens = {"alice": "alice-token-0123456789", "bob": "bob-token-0123456789", "rita": "rita-token-0123456789"}
    roles = {"alice": "annotator", "bob": "annotator", "rita": "reviewer"}
    ds = make_dataset(tmp_path / "data", tasks=("pick_cube",), seeds=range(2))

    def exported(st: Store, name: str) -> dict[str, dict]:
        out = tmp_path / name
        export(st, ExportOptions(format="parquet", split="main", images="none", require="adjudicated"), out)
        return {r["qa_id"]: r for part in ("train", "val", "test") for r in pq.read_table(out / f"{part}.parquet").to_pylist()}

    with Store.open(ds.root / "store.duckdb", root=ds.root) as st:
        assert st.ingest().ok
        for name, role in roles.items():
            users.add_user(st, name, role=role, token=tokens[name])
        splits.create_split(st, "main", heldout_tasks=[], val_percent=20)
        assignments.create_batch(st, "week1", where="task = 'pick_cube'", users=["alice", "bob"], overlap=2, limit=4)
        queue = [q for q, _ in assignments.queue(st, "week1", "alice")]
        robot = os.environ.get("FAILATLAS_E2E_ROBOT", "collision")
        with ExplorerApp(st, host="127.0.0.1", port=0, robot_kind=robot) as app:
            ctx_a, page, alice = _open_as(browser, app, tokens["alice"])
            assert alice.state.qa_id == queue[0]  # signed in on the queue's first pair
            page.get_by_text("done 0 of 4").first.wait_for(timeout=30_000)
            for i, qa_id in enumerate(queue):
                wait_until(lambda q=qa_id: alice.state.qa_id == q, what=f"queue pair {i + 1}")
                _click(page, alice.pair.save)  # she agrees with what the pair shows
                wait_until(lambda q=qa_id: [e.author for e in corrections.history(st, q)] == ["alice"],
                           what="alice's save")
                page.get_by_text(f"done {i + 1} of 4").first.wait_for(timeout=30_000)
                if i == 2:
                    _shot(page, tmp_path, "team_queue")
                if i < len(queue) - 1:
                    page.get_by_role("button", name="Next", exact=True).click()
            ctx_a.close()

            versions = {}
            for i, qa_id in enumerate(queue):
                state = corrections.get_label(st, qa_id)
                label = ("no" if state.label == "yes" else "yes") if i == 1 else state.label
                text = "bob says otherwise" if i == 1 else state.explanation
                versions[qa_id] = (state.label, state.failure_type, state.explanation)
                corrections.annotate(st, qa_id, author="bob", role="annotator", base_revision=state.revision,
                                     label=label, failure_type=state.failure_type, explanation=text)
            disputed = queue[1]
            assert disputed not in exported(st, "before")  # an unsettled disagreement is left out

            ctx_r, page_r, rita = _open_as(browser, app, tokens["rita"])
            view = rita.pair.adjudication
            wait_until(lambda: view.folder.visible, what="the reviewer's adjudication section")
            _click(page_r, view.next)
            wait_until(lambda: rita.state.qa_id == disputed, what="the disagreement to be selected")
            page_r.get_by_text("bob says otherwise").first.wait_for(timeout=30_000)
            _choose(page_r, "Version", "^alice$")
            wait_until(lambda: view.choice.value == "alice", what="the chosen version to reach the server")
            _click(page_r, view.use)
            wait_until(lambda: corrections.history(st, disputed)[-1].action == "adjudicate", what="the adjudication")
            last = corrections.history(st, disputed)[-1]
            assert last.author == "rita"
            row = st.qa(disputed)
            assert (row["label"], row["failure_type"], row["explanation"]) == versions[disputed]
            page_r.get_by_text("settled", exact=False).first.wait_for(timeout=30_000)
            _shot(page_r, tmp_path, "team_adjudicate")
            ctx_r.close()
        settled = exported(st, "after")
        assert settled[disputed]["label"] == versions[disputed][0]
        assert settled[disputed]["answer"] == versions[disputed][2]
