"""The replay timeline of one tab: step slider, play / pause, speed, sub-task jump, failure ↔ nominal.

Playing runs in a daemon thread per tab that advances the slider about 30 times a second; the
slider's callback poses the scene, so scrubbing and playing go through one path, serialised by
the scene's lock. The slider counts recorded simulation steps, as every readout does
(:mod:`explorer.viewing.numbering`); sub-tasks are numbered from 1, as the questions number them.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from explorer.ui.scene import EpisodeScene
from explorer.viewing.numbering import step_text, subtask_text

SPEEDS = {"0.25x": 0.25, "0.5x": 0.5, "1x": 1.0, "2x": 2.0, "4x": 4.0}
TICK_S = 1.0 / 30.0  # UI updates per second while playing
SIM_HZ = 240.0  # recorded steps per simulated second


class Timeline:
    """Controls of the replay; :meth:`load` after the scene shows a new episode."""

    def __init__(self, gui: Any, scene: EpisodeScene, *, on_toggle_nominal: Callable[[], None]) -> None:
        self.gui, self.scene = gui, scene
        self._on_toggle = on_toggle_nominal
        self._playing = threading.Event()
        self._stop = threading.Event()
        self._quiet = False
        self.info = gui.add_markdown("No episode loaded.")
        self.slider = gui.add_slider("Step", min=0, max=1, step=1, initial_value=0)
        self.slider.on_update(self._slider_moved)
        self.play = gui.add_button_group("Playback", ("Play", "Pause"))
        self.play.on_click(lambda e: self.set_playing(e.target.value == "Play"))
        self.speed = gui.add_dropdown("Speed", tuple(SPEEDS), initial_value="1x")
        self.subtask = gui.add_dropdown("Jump to sub-task", ("-",), initial_value="-")
        self.subtask.on_update(self._subtask_chosen)
        self.toggle = gui.add_button("Show nominal episode", color="violet", disabled=True)
        self.toggle.on_click(lambda _e: self._on_toggle())
        self.step_md = gui.add_markdown("")
        self._thread = threading.Thread(target=self._run, name="failatlas-timeline", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ state
    def load(self, *, subtask: int | None = None, nominal_available: bool, showing_nominal: bool) -> None:
        """Reset the controls for the scene's episode, starting at ``subtask``'s keyframe (0-based)."""
        ep = self.scene.episode
        if ep is None:  # nothing to replay (an imported pair)
            self.set_playing(False)
            self.info.content = "No replay."
            self.step_md.content = ""
            self._quiet = True
            try:
                self.subtask.options = ("-",)
            finally:
                self._quiet = False
            for handle in (self.slider, self.speed, self.subtask, self.toggle):  # a button group cannot be
                handle.disabled = True
            return
        for handle in (self.slider, self.speed, self.subtask):
            handle.disabled = False
        self._quiet = True
        try:
            first = int(ep.steps[0]) if ep.num_steps else 0
            last = int(ep.steps[-1]) if ep.num_steps else 0
            # widen before narrowing, so the old value never falls outside the range on the way
            self.slider.min, self.slider.max = min(first, int(self.slider.min)), max(last, first + 1, int(self.slider.max))
            self.slider.value = first
            self.slider.min, self.slider.max = first, max(last, first + 1)
            options = tuple(f"{subtask_text(kf.k)}: steps {kf.step_index}-{kf.end_step}"
                            + (" (perturbed)" if kf.perturbed else "") for kf in ep.keyframes) or ("-",)
            self.subtask.options = options
            if subtask is not None and 0 <= subtask < len(ep.keyframes):
                self.subtask.value = options[subtask]
        finally:
            self._quiet = False
        self.toggle.disabled = not nominal_available and not showing_nominal
        self.toggle.label = "Show failure episode" if showing_nominal else "Show nominal episode"
        kind = "nominal episode" if ep.failure_type == "none" else f"failure **{ep.failure_type}**"
        self.info.content = f"{kind} · {ep.num_steps} steps · {len(ep.keyframes)} sub-tasks"
        row = self.row_of_subtask(subtask) if subtask is not None else 0
        self.seek(row)

    def row_of_subtask(self, k: int) -> int:
        """The first row of keyframe ``k``'s motion (0 when unknown)."""
        ep = self.scene.episode
        if ep is None or not 0 <= k < len(ep.keyframes):
            return 0
        return ep.row_of_step(ep.keyframes[k].step_index)

    def seek(self, row: int) -> None:
        """Move the slider (to the step of ``row``) and the scene (to ``row``)."""
        ep = self.scene.episode
        if ep is None or not ep.num_steps:
            return
        row = int(min(max(row, 0), ep.num_steps - 1))
        self._quiet = True
        try:
            self.slider.value = int(ep.steps[row])
        finally:
            self._quiet = False
        self._apply(row)

    def set_playing(self, playing: bool) -> None:
        """Start or pause playback."""
        if playing:
            self._playing.set()
        else:
            self._playing.clear()

    @property
    def playing(self) -> bool:
        """Whether the replay is playing."""
        return self._playing.is_set()

    def close(self) -> None:
        """Stop the playback thread (the tab went away)."""
        self._stop.set()
        self._playing.set()

    # ------------------------------------------------------------------ internals
    def _apply(self, row: int) -> None:
        self.scene.set_row(row)
        ep = self.scene.episode
        if ep is not None and ep.num_steps:
            i = self.scene.row
            k = ep.subtask_of_row(i) if ep.keyframes else 0
            self.step_md.content = (f"{step_text(ep.steps[i])} · t = {float(ep.t[i]):.2f} s · "
                                    f"{subtask_text(k, len(ep.keyframes) or 1)} · frame {self.scene.frame}")

    def _slider_moved(self, _event: Any) -> None:
        ep = self.scene.episode
        if not self._quiet and ep is not None and ep.num_steps:
            self._apply(ep.row_of_step(int(self.slider.value)))

    def _subtask_chosen(self, _event: Any) -> None:
        if self._quiet or self.scene.episode is None:
            return
        options = list(self.subtask.options)
        if self.subtask.value in options:
            self.seek(self.row_of_subtask(options.index(self.subtask.value)))

    def _run(self) -> None:
        while not self._stop.is_set():
            self._playing.wait()
            if self._stop.is_set():
                return
            start = time.perf_counter()
            ep = self.scene.episode
            if ep is not None and ep.num_steps > 1:
                advance = max(1, round(SPEEDS.get(self.speed.value, 1.0) * SIM_HZ * TICK_S))
                row = self.scene.row + advance
                if row >= ep.num_steps:
                    row = ep.num_steps - 1
                    self._playing.clear()
                try:
                    self.seek(row)
                except Exception:  # the client went away mid-update: stop quietly
                    self._playing.clear()
            time.sleep(max(0.0, TICK_S - (time.perf_counter() - start)))
