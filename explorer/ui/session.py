"""One browser tab: its state, its panels and its 3D scene, wired together.

Built in ``on_client_connect`` (viser's ``client.gui`` / ``client.scene`` belong to one connection
and vanish on reload). Layout at 1920x1080: the control panel (Browse with the signed-in user's
queue / Replay / Metrics) docked left, the pair panel (grid, texts, a reviewer's adjudication,
editor) docked right, the 3D replay between them.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from explorer.ui.browse import BrowsePanel
from explorer.ui.metrics import MetricsPanel
from explorer.ui.pair import PairPanel
from explorer.ui.queue import QueuePanel
from explorer.ui.scene import EpisodeScene
from explorer.ui.state import ClientState
from explorer.ui.suspects import SimilarPanel, SuspectsPanel
from explorer.ui.timeline import Timeline
from explorer.ui.widgets import LatestWorker
from explorer.viewing.episodes import nominal_of
from explorer.viewing.numbering import step_text

if TYPE_CHECKING:
    from explorer.ui.app import ExplorerContext

CONTROL_WIDTH_PX = 430
PAIR_WIDTH_PX = 760

# After a save the results list and the queue are read again once the tab's saves have paused
# this long: the save's answer does not wait for them, and a burst of saves refreshes once.
REFRESH_SETTLE_S = 0.3


class ClientSession:
    """Everything one tab shows. Its methods are what the GUI callbacks call (tests call them too)."""

    def __init__(self, ctx: ExplorerContext, client: Any) -> None:
        self.ctx, self.client = ctx, client
        self.state = ClientState(annotator=ctx.user)
        self.last_switch_s = 0.0
        self.switches = 0  # pairs shown so far (benchmarks wait for the next one)
        gui = client.gui
        gui.configure_theme(control_width="large", show_share_button=False, brand_color=(40, 90, 160))
        gui.set_panel_label("FailAtlas explorer")
        self.scene = EpisodeScene(client, robot_kind=ctx.robot_kind)
        self.refresher = LatestWorker("failatlas-refresh")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Browse"):
            self.queue = QueuePanel(gui, ctx, self.state, on_select=self.select, notify=self.notify)
            self.browse = BrowsePanel(gui, ctx, self.state, on_select=self.select, notify=self.notify)
            self.suspects = SuspectsPanel(gui, ctx, self.state, on_select=self.select, notify=self.notify)
        with tabs.add_tab("Replay"):
            self.timeline = Timeline(gui, self.scene, on_toggle_nominal=self.toggle_nominal)
            self.replay_note = gui.add_markdown("")
        with tabs.add_tab("Metrics"):
            self.metrics = MetricsPanel(gui, ctx)
        self.tabs = tabs
        self.pair_panel = gui.add_panel()
        with self.pair_panel.add_tab("Pair"):
            self.pair = PairPanel(gui, ctx, self.state, notify=self.notify, on_saved=self._saved,
                                  on_select=self.select)
        with self.pair_panel.add_tab("Similar"):
            self.similar = SimilarPanel(gui, ctx, self.state, on_select=self.select, notify=self.notify)
        gui.main_panel.dock_left()
        gui.main_panel.set_width(CONTROL_WIDTH_PX)
        self.pair_panel.dock_right()
        self.pair_panel.set_width(PAIR_WIDTH_PX)
        rows = self.state.page_rows
        if rows:
            self.select(rows[0]["qa_id"])

    # ------------------------------------------------------------------ actions
    def notify(self, title: str, body: str) -> None:
        """A short notification in this tab (plain text)."""
        try:
            self.client.add_notification(title, body, auto_close_seconds=5.0)
        except Exception:  # the tab went away
            pass

    def select(self, qa_id: str) -> None:
        """Select a QA pair: show it, its episode in the scene at its sub-task's keyframe."""
        with self.state.switch_lock:
            self._select(qa_id)

    def _select(self, qa_id: str) -> None:
        start = time.perf_counter()
        row = self.ctx.store.qa(qa_id)
        if row is None:
            self.notify("Unknown pair", f"QA pair {qa_id} is not in the store")
            return
        with self.state.lock:
            self.state.qa_id = qa_id
            self.state.showing_nominal = False
        self.pair.show(qa_id)
        self.browse.mark_selected(qa_id)
        self.queue.selected()
        self.suspects.mark_selected(qa_id)
        self.similar.show(qa_id)
        flush = getattr(self.client, "flush", None)
        if flush is not None:  # the grid leaves now, ahead of the scene's batch (built next, sent as one)
            flush()
        self._show_episode(row["episode_id"], subtask=int(row["subtask"]))
        self.last_switch_s = time.perf_counter() - start
        self.switches += 1

    def _show_episode(self, episode_id: str, *, subtask: int | None) -> None:
        loaded = self.ctx.episodes.get(episode_id)
        if loaded is None:
            self.replay_note.content = f"Episode {episode_id} cannot be drawn."
            return
        self.timeline.set_playing(False)
        if loaded.imported:  # nothing was simulated: an empty scene, not a robot that never moved
            self.scene.clear()
            with self.state.lock:
                self.state.episode_id = episode_id
            self.timeline.load(nominal_available=False, showing_nominal=False)
            self.replay_note.content = "  \n".join(loaded.problems)
            return
        ep = loaded.replay
        showing_nominal = self.state.showing_nominal
        nominal = None if showing_nominal else nominal_of(ep, self._replay_of)
        start_row = ep.row_of_step(ep.keyframes[subtask].step_index) if (
            subtask is not None and 0 <= subtask < len(ep.keyframes) and ep.num_steps) else 0
        self.scene.show(ep, nominal=nominal, row=start_row)  # the timeline seeks the same row: one frame update
        with self.state.lock:
            self.state.episode_id = episode_id
        failure_id = self._failure_episode_id()
        self.timeline.load(subtask=subtask, nominal_available=bool(ep.source_episode_id) or showing_nominal,
                           showing_nominal=showing_nominal)
        notes = list(loaded.problems)
        if self.scene.divergence_step is not None:
            notes.append(f"the failure leaves the nominal path (grey) at {step_text(self.scene.divergence_step)}")
        if showing_nominal and failure_id:
            notes.append("showing the nominal (unperturbed) episode of this failure")
        self.replay_note.content = "  \n".join(notes)

    def _replay_of(self, episode_id: str) -> Any:
        other = self.ctx.episodes.get(episode_id)
        return other.replay if other is not None and not other.imported else None

    def _failure_episode_id(self) -> str | None:
        row = self.ctx.store.qa(self.state.qa_id) if self.state.qa_id else None
        return row["episode_id"] if row else None

    def toggle_nominal(self) -> None:
        """Switch the scene between the selected failure episode and its nominal episode."""
        failure_id = self._failure_episode_id()
        if failure_id is None:
            return
        row = self.ctx.store.episode(failure_id) or {}
        nominal_id = row.get("source_episode_id")
        if not nominal_id:
            self.notify("No nominal episode", "this episode is itself nominal")
            return
        subtask = self._current_subtask()
        with self.state.lock:
            self.state.showing_nominal = not self.state.showing_nominal
            target = nominal_id if self.state.showing_nominal else failure_id
        self._show_episode(target, subtask=subtask)

    def _current_subtask(self) -> int | None:
        ep = self.scene.episode
        if ep is None or not ep.num_steps or not ep.keyframes:
            return None
        return ep.subtask_of_row(self.scene.row)

    def _saved(self, qa_id: str, action: str) -> None:
        """A write of this tab committed: the queue's progress counts it now; the results list (its
        counts and labels) and the queues are read again shortly after, off the save's path."""
        self.queue.saved(qa_id, action)
        self.refresher.submit(lambda: self._refresh_after_save(qa_id), settle_s=REFRESH_SETTLE_S)

    def _refresh_after_save(self, qa_id: str) -> None:
        self.browse.refresh()
        self.browse.mark_selected(qa_id)
        self.queue.refresh()

    def wait_refreshed(self, timeout_s: float = 10.0) -> bool:
        """Block until the refresh after the last save has run (tests); False on timeout."""
        return self.refresher.wait_idle(timeout_s)

    def signed_in(self) -> None:
        """The tab's user and role are set: show their queue (and open its first pair not done) and,
        for a reviewer, the selected pair's versions."""
        self.queue.refresh()
        q = self.queue.current
        with self.state.lock:
            here = self.state.qa_id
        if q is not None and q.position(here) is None:
            target = q.next_open(None)
            if target is not None:
                self.select(target)
                return
        self.pair.adjudication.show(here)

    def close(self) -> None:
        """The tab went away: stop its playback thread."""
        self.timeline.close()
        self.refresher.close()
        self.browse.gallery_worker.close()
