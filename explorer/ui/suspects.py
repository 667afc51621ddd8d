"""Suspect labels in the explorer: the "Suspects" order and the pair panel's "Similar" tab.

:class:`SuspectsPanel` (a folder of the Browse tab) lists the latest ``failatlas suspects`` run's
pairs most suspect first, a page at a time, with each pair's score, and "Next suspect to review"
(the review queue in suspect order: the most suspect pair not yet reviewed). :class:`SimilarPanel`
(a tab of the pair panel) shows the selected pair's suspect reasons, "Find similar" (the nearest
pairs by grid and by explanation, with their labels) and a search box for explanations like a
typed text. Both read :mod:`store.suspects`; without a suspects run they say how to make one.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from explorer.ui.text import escape_markdown, md_table, short_id
from explorer.viewing.numbering import subtask_text
from store.suspects import Neighbour, SuspectError, neighbours, search_text, suspect_page, suspect_rows

if TYPE_CHECKING:
    from explorer.ui.app import ExplorerContext
    from explorer.ui.state import ClientState

SUSPECTS_PAGE = 25
SIMILAR_K = 5
NO_RUN = "No suspects run yet: run `failatlas suspects ROOT`, then reload."


def _kind(label: str, failure_type: str) -> str:
    return f"no ({failure_type})" if label == "no" and failure_type not in ("none", "") else label


def suspect_label(row: dict[str, Any]) -> str:
    """The list label of one suspect, e.g. ``3. 0.912 · pick_and_lift sub-task 2 yes · 1a2b3c4d``."""
    mark = "" if row["review_status"] == "unreviewed" else f" [{row['review_status']}]"
    return (f"{row['rank']}. {row['score']:.3f} · {row['task']} {subtask_text(row['subtask'])} "
            f"{_kind(row['label'], row['failure_type'])}{mark} · {short_id(row['qa_id'])}")


class SuspectsPanel:
    """The "Suspects" order: the latest run's pairs, most suspect first. Call :meth:`refresh` after a save."""

    def __init__(self, gui: Any, ctx: ExplorerContext, state: ClientState, *,
                 on_select: Callable[[str], None], notify: Callable[[str, str], None]) -> None:
        self.ctx, self.state, self._on_select, self._notify = ctx, state, on_select, notify
        self.offset = 0
        self.rows: list[dict[str, Any]] = []
        self._quiet = False
        with gui.add_folder("Suspects", expand_by_default=False):
            self.summary = gui.add_markdown("")
            self.results = gui.add_dropdown("Most suspect", ("(no suspects run)",),
                                            hint="the latest suspects run, most suspect first")
            self.moves = gui.add_button_group("Suspects page", ("Previous", "Next"))
            self.next_suspect = gui.add_button("Next suspect to review", color="orange")
        self.results.on_update(self._chosen)
        self.moves.on_click(lambda e: self.page(-1 if e.target.value == "Previous" else +1))
        self.next_suspect.on_click(lambda _e: self.go_next_suspect())
        self.refresh()

    def refresh(self) -> None:
        """Read the current page of the latest run again."""
        try:
            info, self.rows = suspect_page(self.ctx.store, limit=SUSPECTS_PAGE, offset=self.offset)
        except SuspectError:
            self.rows = []
            self.summary.content = NO_RUN
            self._set_options(("(no suspects run)",), None)
            return
        last = self.offset + len(self.rows)
        self.summary.content = (f"Run **{escape_markdown(info.name)}**: {info.pairs} pairs scored · showing "
                                f"{self.offset + 1 if self.rows else 0}-{last}, most suspect first")
        labels = tuple(suspect_label(r) for r in self.rows)
        self._set_options((f"(choose one of {len(labels)} suspects)", *labels), self._label_of(self.state.qa_id))

    def _label_of(self, qa_id: str | None) -> str | None:
        return next((suspect_label(r) for r in self.rows if r["qa_id"] == qa_id), None)

    def _set_options(self, options: tuple[str, ...], value: str | None) -> None:
        self._quiet = True
        try:
            self.results.options = options
            self.results.value = value or options[0]
        finally:
            self._quiet = False

    def _chosen(self, _event: Any) -> None:
        if self._quiet:
            return
        for row in self.rows:
            if suspect_label(row) == self.results.value:
                self._on_select(row["qa_id"])
                return

    def page(self, step: int) -> None:
        """Go one page forward (+1) or back (-1)."""
        offset = max(0, self.offset + step * SUSPECTS_PAGE)
        if step > 0 and len(self.rows) < SUSPECTS_PAGE:
            return
        self.offset = offset
        self.refresh()

    def go_next_suspect(self) -> str | None:
        """Select the most suspect pair not yet reviewed (the review queue in suspect order)."""
        try:
            _, rows = suspect_page(self.ctx.store, limit=2, unreviewed_only=True)
        except SuspectError:
            self._notify("Suspects", NO_RUN)
            return None
        rows = [r for r in rows if r["qa_id"] != self.state.qa_id] or rows
        if not rows:
            self._notify("Suspects", "every scored pair has been reviewed")
            return None
        self._on_select(rows[0]["qa_id"])
        return rows[0]["qa_id"]

    def mark_selected(self, qa_id: str) -> None:
        """Show ``qa_id`` as chosen in the list when it is on this page."""
        label = self._label_of(qa_id)
        if label is not None:
            self._quiet = True
            try:
                self.results.value = label
            finally:
                self._quiet = False


def _neighbour_rows(found: list[Neighbour]) -> list[list[Any]]:
    return [[f"{n.similarity:.3f}", short_id(n.qa_id), f"{n.task} {subtask_text(n.subtask)}",
             _kind(n.label, n.failure_type), n.explanation[:80]] for n in found]


class SimilarPanel:
    """The pair panel's "Similar" tab: suspect reasons, Find similar, and a search for explanations."""

    def __init__(self, gui: Any, ctx: ExplorerContext, state: ClientState, *,
                 on_select: Callable[[str], None], notify: Callable[[str, str], None]) -> None:
        self.ctx, self.state, self._on_select, self._notify = ctx, state, on_select, notify
        self.found: list[Neighbour] = []
        self._quiet = False
        self._embedder_lock = threading.Lock()
        self.reasons = gui.add_markdown("")
        self.find = gui.add_button("Find similar", hint="the nearest pairs by grid and by explanation")
        self.by_grid = gui.add_markdown("")
        self.by_text = gui.add_markdown("")
        self.query = gui.add_text("Search explanations", "", hint="pairs whose explanation reads like this text")
        self.search = gui.add_button("Search", color="gray")
        self.search_md = gui.add_markdown("")
        self.go = gui.add_dropdown("Go to pair", ("(find similar first)",), hint="open one of the pairs above")
        self.find.on_click(lambda _e: self.find_similar())
        self.search.on_click(lambda _e: self.search_like(self.query.value))
        self.go.on_update(self._go)

    def show(self, qa_id: str) -> None:
        """The selected pair changed: show its suspect reasons; clear the last search."""
        try:
            rows = suspect_rows(self.ctx.store, qa_ids=[qa_id])
        except SuspectError:
            self.reasons.content = NO_RUN
        else:
            if not rows:
                self.reasons.content = "This pair was not scored by the latest suspects run (ingested later?)."
            else:
                r = rows[0]
                why = "\n".join(f"- {escape_markdown(x)}" for x in r.reasons) or "- no signal flags it"
                self.reasons.content = f"**Suspect score {r.score:.3f}** (rank {r.rank})\n\n{why}"
        self.by_grid.content = self.by_text.content = ""
        self.found = []
        self._options(("(find similar first)",))

    def find_similar(self) -> list[Neighbour]:
        """Show the pairs nearest to the selected one, by grid and by explanation."""
        qa_id = self.state.qa_id
        if qa_id is None:
            return []
        try:
            grid = neighbours(self.ctx.store, qa_id, by="grid", k=SIMILAR_K)
            text = neighbours(self.ctx.store, qa_id, by="text", k=SIMILAR_K)
        except SuspectError as exc:
            self._notify("Find similar", str(exc))
            return []
        header = ["similarity", "pair", "sub-task", "label", "explanation"]
        self.by_grid.content = "**Nearest by grid**\n\n" + md_table(header, _neighbour_rows(grid))
        self.by_text.content = "**Nearest by explanation**\n\n" + md_table(header, _neighbour_rows(text))
        self.found = grid + [n for n in text if n.qa_id not in {g.qa_id for g in grid}]
        self._options(tuple(self._go_label(n) for n in self.found))
        return self.found

    def search_like(self, text: str) -> list[Neighbour]:
        """Show the pairs whose explanations are nearest to ``text`` (embedded with MiniLM)."""
        text = text.strip()
        if not text:
            self._notify("Search", "type a text to search for")
            return []
        from evaluation.metrics.cosine import default_embedder

        with self._embedder_lock:  # the model loads once per process; one embedding at a time
            vector = default_embedder().embed([text])[0]
        try:
            found = search_text(self.ctx.store, vector, k=SIMILAR_K * 2)
        except SuspectError as exc:
            self._notify("Search", str(exc))
            return []
        self.search_md.content = (f"**Explanations like “{escape_markdown(text)}”**\n\n"
                                  + md_table(["similarity", "pair", "sub-task", "label", "explanation"],
                                             _neighbour_rows(found)))
        self.found = found
        self._options(tuple(self._go_label(n) for n in found))
        return found

    @staticmethod
    def _go_label(n: Neighbour) -> str:
        return f"{short_id(n.qa_id)} · {n.task} {subtask_text(n.subtask)} {_kind(n.label, n.failure_type)}"

    def _options(self, labels: tuple[str, ...]) -> None:
        self._quiet = True
        try:
            first = f"(open one of {len(labels)} pairs)" if self.found else labels[0]
            self.go.options = (first, *labels) if self.found else labels
            self.go.value = first
        finally:
            self._quiet = False

    def _go(self, _event: Any) -> None:
        if self._quiet:
            return
        for n in self.found:
            if self._go_label(n) == self.go.value:
                self._on_select(n.qa_id)
                return
