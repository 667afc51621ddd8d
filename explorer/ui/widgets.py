"""Small GUI building blocks over viser handles: a dropdown whose options carry counts."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from explorer.ui.state import ALL


class CountedDropdown:
    """A dropdown whose options read ``value (count)``; it reports the value, not the label.

    Setting options or the value from Python does not call ``on_change`` (viser would run the
    update callback in the calling thread).
    """

    def __init__(self, gui: Any, label: str, *, on_change: Callable[[str], None], all_label: str = "all",
                 hint: str | None = None) -> None:
        self._all_label = all_label
        self._labels: dict[str, str] = {ALL: all_label}  # value -> label
        self._values: dict[str, str] = {all_label: ALL}  # label -> value
        self._quiet = False
        self._on_change = on_change
        self.handle = gui.add_dropdown(label, (all_label,), initial_value=all_label, hint=hint)
        self.handle.on_update(self._changed)

    def _changed(self, _event: Any) -> None:
        if self._quiet:
            return
        self._on_change(self.value)

    @property
    def value(self) -> str:
        """The chosen value (``ALL`` when nothing is chosen)."""
        return self._values.get(self.handle.value, ALL)

    def set_value(self, value: str) -> None:
        """Select ``value`` without calling ``on_change`` (ALL when unknown)."""
        label = self._labels.get(value, self._all_label)
        self._quiet = True
        try:
            self.handle.value = label
        finally:
            self._quiet = False

    def set_options(self, values: Iterable[str], counts: Mapping[str, int], *, total: int | None = None,
                    names: Mapping[str, str] | None = None) -> None:
        """Replace the options: ``values`` in order, each labelled with its count.

        Args:
            values: the option values (besides "all").
            counts: value -> count (missing values show 0).
            total: the count shown beside "all".
            names: value -> display name (default: the value itself).
        """
        current = self.value
        all_label = self._all_label if total is None else f"{self._all_label} ({total})"
        labels = {ALL: all_label}
        for v in values:
            name = (names or {}).get(v, v)
            labels[v] = f"{name} ({counts.get(v, 0)})"
        self._labels = labels
        self._values = {lab: v for v, lab in labels.items()}
        options = tuple(labels.values())
        value = labels.get(current, all_label)
        self._quiet = True
        try:
            if tuple(self.handle.options) != options:  # each change is a message to the browser
                self.handle.options = options
            if self.handle.value != value:
                self.handle.value = value
        finally:
            self._quiet = False


class LatestWorker:
    """Runs submitted jobs in one daemon thread, newest first; a job replaced before it started is dropped.

    For slow, cosmetic updates (the page gallery) that must not hold up the answer to a click.
    """

    def __init__(self, name: str) -> None:
        import threading

        self._cond = threading.Condition()
        self._job: Callable[[], None] | None = None
        self._not_before = 0.0  # monotonic time before which the pending job waits
        self._busy = False
        self._closed = False
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, job: Callable[[], None], *, settle_s: float = 0.0) -> None:
        """Run ``job`` soon (replacing a job that has not started); with ``settle_s``, once no other
        job was submitted for that long (a burst of saves refreshes once, after it)."""
        with self._cond:
            self._job = job
            self._not_before = time.monotonic() + settle_s
            self._cond.notify_all()

    def wait_idle(self, timeout_s: float = 10.0) -> bool:
        """Block until no job is pending or running (tests); returns False on timeout."""
        with self._cond:
            return self._cond.wait_for(lambda: self._job is None and not self._busy, timeout=timeout_s)

    def close(self) -> None:
        """Stop the thread after the current job."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._job is not None or self._closed)
                while not self._closed and (left := self._not_before - time.monotonic()) > 0:
                    self._cond.wait(left)  # a newer submit moves the time on
                if self._closed:
                    return
                job, self._job, self._busy = self._job, None, True
            try:
                job()
            except Exception:  # a tab that went away, an unreadable image: the next job may work
                pass
            finally:
                with self._cond:
                    self._busy = False
                    self._cond.notify_all()
