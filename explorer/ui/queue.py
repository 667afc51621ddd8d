"""The "My queue" section of the Browse panel: the signed-in user's assignment queues.

A batch dropdown (one entry per batch that holds pairs for the user), the progress ("done N of
M") and Previous / Next: Next selects the next pair of the queue the user has not done yet, after
the selected one (wrapping round); Previous the pair before the selected one. What counts as done
is :mod:`annotations.assignments`' rule (an edit, annotate, accept or reject by the user after
the batch was made). The section stays hidden without a signed-in user or without a queue.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from annotations import assignments
from annotations.assignments import UserQueue
from explorer.ui.text import escape_markdown

if TYPE_CHECKING:
    from explorer.ui.app import ExplorerContext
    from explorer.ui.state import ClientState

QUEUE_MOVES = ("Previous", "Next")


class QueuePanel:
    """The user's queues. Call :meth:`refresh` after sign-in, :meth:`saved` after each save."""

    def __init__(self, gui: Any, ctx: ExplorerContext, state: ClientState, *,
                 on_select: Callable[[str], None], notify: Callable[[str, str], None]) -> None:
        self.ctx, self.state, self._on_select, self._notify = ctx, state, on_select, notify
        self.queues: list[UserQueue] = []
        self._quiet = False
        self.folder = gui.add_folder("My queue", visible=False)
        with self.folder:
            self.batch = gui.add_dropdown("Batch", ("(none)",), hint="your assignment batches")
            self.progress = gui.add_markdown("")
            self.moves = gui.add_button_group("Queue", QUEUE_MOVES)
        self.batch.on_update(self._batch_chosen)
        self.moves.on_click(lambda e: self.go_next() if e.target.value == "Next" else self.go_previous())

    @property
    def current(self) -> UserQueue | None:
        """The queue of the chosen batch (None: no queue)."""
        return next((q for q in self.queues if q.batch == self.batch.value), None)

    def refresh(self) -> None:
        """Read the signed-in user's queues again; hide the section when there are none."""
        with self.state.lock:
            user = self.state.user
        self.queues = assignments.queue_for(self.ctx.store, user) if user else []
        if not self.queues:
            self.folder.visible = False
            return
        names = tuple(q.batch for q in self.queues)
        chosen = self.batch.value if self.batch.value in names else names[0]
        self._quiet = True
        try:
            self.batch.options = names
            self.batch.value = chosen
        finally:
            self._quiet = False
        self._show_progress()
        self.folder.visible = True

    def saved(self, qa_id: str, action: str) -> None:
        """The tab's user wrote ``action`` on ``qa_id``: an action that counts as done marks the pair
        done in their queues at once (the next :meth:`refresh` reads the same from the log)."""
        if action not in assignments.DONE_ACTIONS or not self.queues:
            return
        self.queues = [q.marked_done(qa_id) for q in self.queues]
        self._show_progress()

    def _batch_chosen(self, _event: Any) -> None:
        if not self._quiet:
            self._show_progress()

    def _show_progress(self) -> None:
        q = self.current
        if q is None:
            self.progress.content = ""
            return
        with self.state.lock:
            here = q.position(self.state.qa_id)
        where = f" · this is pair {here + 1}" if here is not None else " · the selected pair is not in it"
        left = "" if q.done_count < q.total else " · all done"
        self.progress.content = (f"**done {q.done_count} of {q.total}** in `{escape_markdown(q.batch)}`"
                                 f"{where}{left}")

    def selected(self) -> None:
        """The selection changed: update where the progress says the user is."""
        if self.queues:
            self._show_progress()

    def go_next(self) -> str | None:
        """Select the next pair of the queue not done yet (after the selected one, wrapping)."""
        q = self.current
        if q is None:
            return None
        with self.state.lock:
            here = self.state.qa_id
        target = q.next_open(here)
        if target is None:
            self._notify("My queue", f"no other pair of {q.batch} is left to do")
            return None
        self._on_select(target)
        return target

    def go_previous(self) -> str | None:
        """Select the pair before the selected one in the queue."""
        q = self.current
        if q is None:
            return None
        with self.state.lock:
            here = self.state.qa_id
        target = q.previous(here)
        if target is None:
            self._notify("My queue", f"this is the first pair of {q.batch}")
            return None
        self._on_select(target)
        return target
