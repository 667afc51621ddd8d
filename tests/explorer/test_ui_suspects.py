"""Suspect labels in the explorer: the Suspects order, a pair's reasons, Find similar and the search box.

One test drives the panels against a real viser server (no browser); the other does the same in
headless Chromium.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator

import pytest

from annotations.corrections import Change, apply_changes
from evaluation.items import load_items
from evaluation.suspects.run import run_suspects
from explorer.commands.suspects import check_findings
from explorer.ui.app import ExplorerContext, ServerTarget
from explorer.ui.session import ClientSession
from tests.explorer.browser import CHROMIUM_FLAGS, chromium_path, wait_until


def _planted_run(store) -> str:
    """Flip the label of a failed sub-task to "yes" and run suspects (2 folds, 1 epoch); returns the flipped pair."""
    target = next(it for it in load_items(store) if it.names_failure)
    apply_changes(store, [Change(qa_id=target.qa_id, action="edit", label="yes")], author="test")
    run_suspects(store, folds=2, epochs=1, findings=check_findings(store))
    return target.qa_id


def test_suspects_panels_without_a_browser(store, server) -> None:
    s = ClientSession(ExplorerContext(store, user="alice", robot_kind="collision"), ServerTarget(server))
    assert "No suspects run yet" in s.suspects.summary.content
    planted = _planted_run(store)
    s.select(next(r["qa_id"] for r in store.page(limit=20).rows if r["qa_id"] != planted))
    s.suspects.refresh()
    first = s.suspects.rows[0]
    assert first["qa_id"] == planted and s.suspects.results.options[1].startswith("1. ")
    s.suspects.results.value = s.suspects.results.options[1]  # as the browser sets it
    assert s.state.qa_id == planted
    reasons = s.similar.reasons.content.replace("\\_", "_")
    assert "rank 1" in reasons and re.search("physics_label_contradiction|yes_after_failure", reasons)
    found = s.similar.find_similar()
    assert found and "Nearest by grid" in s.similar.by_grid.content and "Nearest by explanation" in s.similar.by_text.content
    s.similar.go.value = s.similar.go.options[1]
    assert s.state.qa_id == found[0].qa_id
    like = s.similar.search_like("the gripper never closed its fingers")
    assert like and "grasp" in s.similar.search_md.content
    assert s.suspects.go_next_suspect() is not None
    s.close()


playwright_api = pytest.importorskip("playwright.sync_api")


@pytest.fixture(scope="module")
def browser() -> Iterator:
    if chromium_path() is None:
        pytest.skip("needs the system chromium (apt install chromium)")
    with playwright_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_FLAGS, headless=True)
        yield b
        b.close()


def test_suspects_order_reasons_and_find_similar_in_the_browser(browser, store) -> None:
    from explorer.ui import ExplorerApp

    planted = _planted_run(store)
    with ExplorerApp(store, host="127.0.0.1", port=0, user="e2e", robot_kind=os.environ.get(
            "FAILATLAS_E2E_ROBOT", "collision")) as app:
        context = browser.new_context(viewport={"width": 1920, "height": 1080})
        page = context.new_page()
        page.set_default_timeout(120_000)
        page.goto(app.url)
        session = app.wait_for_session(60)[0]
        wait_until(lambda: session.state.qa_id is not None, what="the first pair")
        page.get_by_text("Suspects", exact=True).first.click()  # open the folder
        page.locator("xpath=(//*[normalize-space(text())='Most suspect']/following::input)[1]").click()
        page.get_by_role("option", name=re.compile(r"^1\. ")).first.click()
        wait_until(lambda: session.state.qa_id == planted, what="the most suspect pair to open")
        page.get_by_role("tab", name="Similar").click()
        page.get_by_text(re.compile("physics_label_contradiction|yes_after_failure")).first.wait_for(timeout=30_000)
        page.get_by_role("button", name="Find similar").click()
        page.get_by_text("Nearest by grid", exact=False).first.wait_for(timeout=30_000)
        page.get_by_text("Nearest by explanation", exact=False).first.wait_for(timeout=30_000)
        assert session.similar.found
        context.close()
