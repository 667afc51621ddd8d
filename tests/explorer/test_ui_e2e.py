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
