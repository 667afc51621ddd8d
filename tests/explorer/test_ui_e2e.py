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


def _open(browser, app, count: int):
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    # software WebGL: the first input after the scene loads can wait ~20 s while shaders compile
    page.set_default_timeout(120_000)
    before = set(app.sessions)
    page.goto(app.url)
    app.wait_for_session(60, count=count)
    session = wait_until(lambda: next((s for cid, s in list(app.sessions.items()) if cid not in before), None),
                         timeout_s=60, what="the new tab")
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
    before = alice.client.client_id  # the reloaded page is a new tab, with a higher client id
    alice2 = wait_until(lambda: next((s for s in list(app.sessions.values()) if s.client.client_id > before), None),
                        timeout_s=60, what="the reloaded tab")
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


def _cohen_kappa(a: list[str], b: list[str]) -> float:
    """Cohen's kappa from its definition (observed vs chance agreement): the test's own oracle."""
    n = len(a)
    observed = sum(x == y for x, y in zip(a, b, strict=True)) / n
    chance = sum((a.count(c) / n) * (b.count(c) / n) for c in set(a) | set(b))
    return (observed - chance) / (1 - chance)


def _work_queue(page, session, st, queue: list[str], *, planted: dict[str, str], tmp_path: Path,
                shot: str | None = None) -> None:
    """Go through ``queue`` in the browser: agree with each pair (Save), or, for a planted pair,
    flip the label and write the given explanation first; Next after each."""
    from annotations import corrections

    user = session.state.user
    page.get_by_text(f"done 0 of {len(queue)}").first.wait_for(timeout=30_000)
    for i, qa_id in enumerate(queue):
        wait_until(lambda q=qa_id: session.state.qa_id == q and session.pair.label_state is not None
                   and session.pair.label_state.qa_id == q
                   and session.pair.explanation.value == session.pair.label_state.explanation,
                   what=f"{user}'s queue pair {i + 1}")
        if qa_id in planted:
            flipped = "no" if session.pair.label_state.label == "yes" else "yes"
            _choose(page, "Label", f"^{flipped}$")
            wait_until(lambda v=flipped: session.pair.label.value == v, what="the flipped label to reach the server")
            _fill(page, lambda: session.pair.explanation.value, "Explanation", planted[qa_id], tag="textarea")
        _click(page, session.pair.save)
        wait_until(lambda q=qa_id: user in [e.author for e in corrections.history(st, q)], what=f"{user}'s save")
        page.get_by_text(f"done {i + 1} of {len(queue)}").first.wait_for(timeout=30_000)
        if shot and i == 2:
            _shot(page, tmp_path, shot)
        if i < len(queue) - 1:
            page.get_by_role("button", name="Next", exact=True).click()


def test_team_queue_and_adjudication(browser, tmp_path: Path) -> None:
    """Two annotators and a reviewer, all in the browser: 20 pairs assigned with overlap 2; alice
    agrees with every pair, bob disagrees on 5 (planted); the agreement's label kappa is the one
    computed here from the two versions; the reviewer settles the 5 (3 to alice's version, 2 to
    bob's) and the export that requires adjudication carries exactly the settled labels."""
    import pyarrow.parquet as pq

    from annotations import agreement, assignments, corrections, splits, users
    from annotations.exports import ExportOptions, export
    from explorer.ui import ExplorerApp
    from store import Store
    from tests.annotations.curation_factory import make_dataset

    tokens = {"alice": "alice-token-0123456789", "bob": "bob-token-0123456789", "rita": "rita-token-0123456789"}
    roles = {"alice": "annotator", "bob": "annotator", "rita": "reviewer"}
    ds = make_dataset(tmp_path / "data", tasks=("pick_cube",), seeds=range(3))

    def exported(st: Store, name: str) -> dict[str, dict]:
        out = tmp_path / name
        export(st, ExportOptions(format="parquet", split="main", images="none", require="adjudicated"), out)
        return {r["qa_id"]: r for part in ("train", "val", "test") for r in pq.read_table(out / f"{part}.parquet").to_pylist()}

    with Store.open(ds.root / "store.duckdb", root=ds.root) as st:
        assert st.ingest().ok
        for name, role in roles.items():
            users.add_user(st, name, role=role, token=tokens[name])
        splits.create_split(st, "main", heldout_tasks=[], val_percent=20)
        batch = assignments.create_batch(st, "week1", where="task = 'pick_cube'", users=["alice", "bob"], overlap=2,
                                         limit=20)
        assert batch.pairs == 20 and batch.per_user == {"alice": 20, "bob": 20}
        queue_a = [q for q, _ in assignments.queue(st, "week1", "alice")]
        queue_b = [q for q, _ in assignments.queue(st, "week1", "bob")]
        assert sorted(queue_a) == sorted(queue_b)
        shown = {q: corrections.get_label(st, q) for q in queue_a}
        disputed = queue_b[1:20:4]  # 5 pairs spread over bob's queue
        planted = {q: f"No, bob sees it otherwise (pair {i + 1})." for i, q in enumerate(disputed)}
        robot = os.environ.get("FAILATLAS_E2E_ROBOT", "collision")
        with ExplorerApp(st, host="127.0.0.1", port=0, robot_kind=robot) as app:
            ctx_a, page_a, alice = _open_as(browser, app, tokens["alice"])
            assert alice.state.qa_id == queue_a[0]  # signed in on the queue's first pair
            _work_queue(page_a, alice, st, queue_a, planted={}, tmp_path=tmp_path, shot="team_queue")
            ctx_a.close()
            ctx_b, page_b, bob = _open_as(browser, app, tokens["bob"])
            _work_queue(page_b, bob, st, queue_b, planted=planted, tmp_path=tmp_path)
            ctx_b.close()

            mine = {u: {q: corrections.history(st, q) for q in queue_a} for u in ("alice", "bob")}
            last = {u: {q: [e for e in mine[u][q] if e.author == u][-1] for q in queue_a} for u in mine}
            labels = {u: [last[u][q].new_label for q in queue_a] for u in last}
            assert sum(x != y for x, y in zip(labels["alice"], labels["bob"], strict=True)) == 5
            report = agreement.batch_agreement(st, "week1")
            assert report["items"] == 20 and report["disagreements"] == 5 and report["adjudicated"] == 0
            expected = _cohen_kappa(labels["alice"], labels["bob"])
            assert report["label"]["kappa"] == pytest.approx(expected, abs=1e-9)
            assert report["pairs"][0]["label"]["kappa"] == pytest.approx(expected, abs=1e-9)
            assert report["label"]["agreement"] == pytest.approx(15 / 20)
            assert not set(disputed) & set(exported(st, "before"))  # unsettled disagreements are left out

            ctx_r, page_r, rita = _open_as(browser, app, tokens["rita"])
            view = rita.pair.adjudication
            wait_until(lambda: view.folder.visible, what="the reviewer's adjudication section")
            picks: dict[str, str] = {}
            for n in range(5):
                _click(page_r, view.next)
                wait_until(lambda: rita.state.qa_id in planted and rita.state.qa_id not in picks
                           and view.use is not None and not view.use.disabled, what=f"disagreement {n + 1}")
                qa_id = rita.state.qa_id
                page_r.get_by_text(planted[qa_id]).first.wait_for(timeout=30_000)  # bob's version, side by side
                picks[qa_id] = "alice" if n < 3 else "bob"
                _choose(page_r, "Version", f"^{picks[qa_id]}$")
                wait_until(lambda p=picks[qa_id]: view.choice.value == p, what="the chosen version to reach the server")
                if n == 4:
                    _shot(page_r, tmp_path, "team_adjudicate")
                _click(page_r, view.use)
                wait_until(lambda q=qa_id: corrections.history(st, q)[-1].action == "adjudicate", what="the adjudication")
                assert corrections.history(st, qa_id)[-1].author == "rita"
            page_r.get_by_text("settled", exact=False).first.wait_for(timeout=30_000)
            ctx_r.close()
        assert sorted(picks) == sorted(disputed)
        assert agreement.batch_agreement(st, "week1")["adjudicated"] == 5
        settled = exported(st, "after")
        for qa_id, user in picks.items():
            version = last[user][qa_id]
            assert (settled[qa_id]["label"], settled[qa_id]["answer"]) == (version.new_label, version.new_explanation)
            if user == "alice":  # alice agreed with what the pair showed
                assert settled[qa_id]["label"] == shown[qa_id].label
            else:
                assert settled[qa_id]["label"] != shown[qa_id].label and settled[qa_id]["answer"] == planted[qa_id]
