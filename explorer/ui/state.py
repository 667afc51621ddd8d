"""Per-tab state of the explorer: the filter the user chose, the page, the selection, the annotator.

Each browser tab (viser client) owns one :class:`ClientState`; nothing here is shared between
tabs. The state is plain data: the panels read and change it, :meth:`ClientState.qa_filter`
turns it into the store's :class:`store.QAFilter`.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

from store.queries import QAFilter

ALL = "all"  # the value of a filter choice that matches everything


@dataclass
class FilterChoice:
    """What the user picked in the browse panel (``ALL`` or None: no restriction)."""

    task: str = ALL
    failure_type: str = ALL
    split: str = ALL  # "name:part" or ALL
    review_status: str = ALL
    finding_rule: str = ALL
    prediction_run: str = ALL  # run_id or ALL
    correct: str = ALL  # "correct", "incorrect" or ALL (needs prediction_run)
    text: str = ""

    def to_filter(self) -> QAFilter:
        """The store filter of this choice."""
        split = part = None
        if self.split != ALL and ":" in self.split:
            split, part = self.split.split(":", 1)
        run = None if self.prediction_run == ALL else self.prediction_run
        correct = None
        if run is not None and self.correct in ("correct", "incorrect"):
            correct = self.correct == "correct"
        return QAFilter(
            task=None if self.task == ALL else self.task,
            failure_type=None if self.failure_type == ALL else self.failure_type,
            split=split,
            split_part=part or None,
            review_status=None if self.review_status == ALL else self.review_status,
            finding_rule=None if self.finding_rule == ALL else self.finding_rule,
            prediction_run=run,
            correct=correct,
            text=self.text.strip() or None,
        )


@dataclass
class ClientState:
    """Everything one tab has chosen. Guard changes with :attr:`lock` (callbacks run in a pool)."""

    annotator: str
    choice: FilterChoice = field(default_factory=FilterChoice)
    page_size: int = 25
    page_starts: list[str | None] = field(default_factory=lambda: [None])  # cursor of each page visited
    next_after: str | None = None  # cursor of the page after the current one
    total: int = 0  # QA pairs matching the filter
    page_rows: list[dict] = field(default_factory=list)
    qa_id: str | None = None  # the selected pair
    episode_id: str | None = None  # the episode shown in the scene (the pair's or its nominal)
    showing_nominal: bool = False
    user: str | None = None  # the signed-in user (None without users: the typed annotator is recorded)
    role: str | None = None  # the signed-in user's role (annotations.users.ROLES)
    lock: threading.RLock = field(default_factory=threading.RLock, repr=False)
    # Held while the tab shows another pair and while it writes: a Save that arrives during a
    # switch waits for it, so it never mixes the editor values of two pairs.
    switch_lock: threading.RLock = field(default_factory=threading.RLock, repr=False)

    @property
    def page_index(self) -> int:
        """0-based number of the current page."""
        return len(self.page_starts) - 1

    def qa_filter(self) -> QAFilter:
        """The store filter of the current choice."""
        return self.choice.to_filter()

    def reset_pages(self) -> None:
        """Back to the first page (after the filter changed)."""
        self.page_starts = [None]
        self.next_after = None
