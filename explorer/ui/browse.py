"""The browse panel: filters with counts, the paged results, "next unreviewed", a thumbnail gallery."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from explorer.ui import images
from explorer.ui.state import ALL, ClientState
from explorer.ui.text import escape_markdown, short_id
from explorer.ui.widgets import CountedDropdown, LatestWorker
from explorer.viewing.numbering import subtask_text
from store.queries import OPTION_DIMENSIONS, REVIEW_STATUSES, QAFilter, option_counts, option_total

if TYPE_CHECKING:
    from explorer.ui.app import ExplorerContext


def row_label(index: int, row: dict[str, Any]) -> str:
    """The results-list label of one QA row, e.g. ``3. pick_and_lift sub-task 2 no <failure type> · 1a2b3c4d``."""
    ftype = row.get("failure_type") or "none"
    status = row.get("review_status") or "unreviewed"
    mark = "" if status == "unreviewed" else f" [{status}]"
    return f"{index}. {row['task']} {subtask_text(row['subtask'])} {row['label']} {ftype}{mark} · {short_id(row['qa_id'])}"


GALLERY_CELL_PX = 180  # three thumbnails across the control panel


class _OptionCounts:
    """The count beside each option of a filter dropdown: what choosing that option gives, the other
    choices kept. A dimension not chosen reads the filter's own facets (or, with no other choice,
    the counts known since start-up); a chosen one is counted again without its own condition."""

    def __init__(self, store: Any, flt: QAFilter, facets: dict[str, Any]) -> None:
        self.store, self.flt, self.facets = store, flt, facets

    def of(self, dimension: str, *, chosen: bool, known: dict[str, int] | None = None,
           any_known: Any = True) -> tuple[dict[str, int], int]:
        """(value -> count, the count of "all") of one dimension."""
        total = int(self.facets["total"])
        relaxed = self.flt.replace(**OPTION_DIMENSIONS[dimension])
        if not chosen:
            if known is None:  # a facet of the filter itself
                key = "correct" if dimension == "correct" else dimension
                return dict(self.facets.get(key, {})), total
            if relaxed == QAFilter() or not any_known:  # nothing else chosen: the start-up counts are exact
                return dict(known), total
        with self.store.cursor() as cur:
            counts = option_counts(cur, self.flt, dimension)
            if not chosen:
                return counts, total
            if dimension in ("task", "failure_type", "review_status", "correct"):  # one value per pair
                return counts, sum(counts.values())
            return counts, option_total(cur, self.flt, dimension)


class BrowsePanel:
    """Filters, results and gallery of one tab. Call :meth:`refresh` after the filter changed."""

    def __init__(self, gui: Any, ctx: ExplorerContext, state: ClientState, *,
                 on_select: Callable[[str], None], notify: Callable[[str, str], None]) -> None:
        self.gui, self.ctx, self.state, self._on_select, self._notify = gui, ctx, state, on_select, notify
        self._quiet = False
        self.last_query_s = 0.0
        known = ctx.known()
        self.annotator = gui.add_text("Annotator", state.annotator, hint="your name, recorded with every save")
        self.annotator.on_update(self._annotator_changed)
        with gui.add_folder("Filters"):
            self.task = CountedDropdown(gui, "Task", on_change=lambda v: self._set("task", v))
            self.failure_type = CountedDropdown(gui, "Failure type", on_change=lambda v: self._set("failure_type", v))
            self.split = CountedDropdown(gui, "Split part", on_change=lambda v: self._set("split", v))
            self.review = CountedDropdown(gui, "Review status", on_change=lambda v: self._set("review_status", v))
            self.finding = CountedDropdown(gui, "Check finding", on_change=lambda v: self._set("finding_rule", v))
            self.run = CountedDropdown(gui, "Prediction run", on_change=self._run_changed)
            self.correct = CountedDropdown(gui, "Prediction", on_change=lambda v: self._set("correct", v),
                                           all_label="any")
            self.text = gui.add_text("Explanation contains", "", hint="case-insensitive substring; press Apply")
            self.apply = gui.add_button("Apply text filter")
            self.apply.on_click(self._apply_text)
            self.clear = gui.add_button("Clear filters", color="gray")
            self.clear.on_click(self._clear)
        self.summary = gui.add_markdown("")
        self.results = gui.add_dropdown("Result", ("(no results)",), hint="pairs on this page")
        self.results.on_update(self._result_chosen)
        self.prev_page = gui.add_button("Previous page", color="gray")
        self.prev_page.on_click(lambda _e: self.page(-1))
        self.next_page = gui.add_button("Next page", color="gray")
        self.next_page.on_click(lambda _e: self.page(+1))
        self.next_unreviewed = gui.add_button("Next unreviewed", color="green")
        self.next_unreviewed.on_click(lambda _e: self.go_next_unreviewed())
        self.gallery = gui.add_image(images.placeholder("loading"), label="Page gallery (row numbers)", format="jpeg",
                                     jpeg_quality=85)
        self._known = known
        self.gallery_worker = LatestWorker("failatlas-gallery")
        self.refresh()

    # ------------------------------------------------------------------ events
    def _annotator_changed(self, _event: Any) -> None:
        with self.state.lock:
            self.state.annotator = self.annotator.value.strip() or self.ctx.user

    def _set(self, name: str, value: str) -> None:
        with self.state.lock:
            setattr(self.state.choice, name, value)
            self.state.reset_pages()
        self.refresh()

    def _run_changed(self, value: str) -> None:
        with self.state.lock:
            self.state.choice.prediction_run = value
            if value == ALL:
                self.state.choice.correct = ALL
            self.state.reset_pages()
        self.refresh()

    def _apply_text(self, _event: Any) -> None:
        self._set("text", self.text.value)

    def _clear(self, _event: Any) -> None:
        with self.state.lock:
            self.state.choice = type(self.state.choice)()
            self.state.reset_pages()
        self.text.value = ""
        self.refresh()

    def _result_chosen(self, _event: Any) -> None:
        if self._quiet:
            return
        label = self.results.value
        for i, row in enumerate(self.state.page_rows):
            if row_label(self._row_number(i), row) == label:
                self._on_select(row["qa_id"])
                return

    # ------------------------------------------------------------------ actions
    def set_filter(self, **choice: str) -> None:
        """Change filter fields (as the dropdowns would) and refresh; for tests and scripts."""
        with self.state.lock:
            for name, value in choice.items():
                setattr(self.state.choice, name, value)
            self.state.reset_pages()
        self.refresh()

    def page(self, step: int) -> None:
        """Go one page forward (+1) or back (-1)."""
        with self.state.lock:
            if step > 0 and self.state.next_after is not None:
                self.state.page_starts.append(self.state.next_after)
            elif step < 0 and len(self.state.page_starts) > 1:
                self.state.page_starts.pop()
            else:
                return
        self.refresh(facets=False)

    def go_next_unreviewed(self) -> str | None:
        """Select the next unreviewed pair under the filter (after the selected one, wrapping)."""
        with self.state.lock:
            flt, after = self.state.qa_filter(), self.state.qa_id
        if self.state.choice.review_status not in (ALL, "unreviewed"):
            self._notify("Next unreviewed", "the review-status filter excludes unreviewed pairs")
            return None
        row = self.ctx.store.next_unreviewed(flt, after=after)
        if row is None:
            self._notify("Next unreviewed", "no unreviewed pair matches the filter")
            return None
        self._on_select(row["qa_id"])
        return row["qa_id"]

    def _row_number(self, i: int) -> int:
        return self.state.page_index * self.state.page_size + i + 1

    def refresh(self, *, facets: bool = True) -> None:
        """Query the store for the current filter and page; update counts, results and gallery."""
        start = time.perf_counter()
        with self.state.lock:
            flt = self.state.qa_filter()
            after, size = self.state.page_starts[-1], self.state.page_size
        store = self.ctx.store
        page = store.page(flt, after_qa_id=after, limit=size, fields="summary")  # a pair's full row: on select
        counts = store.facets(flt) if facets else None
        with self.state.lock:
            self.state.page_rows = page.rows
            self.state.next_after = page.next_after
            if counts is not None:
                self.state.total = counts["total"]
        self.last_query_s = time.perf_counter() - start
        if counts is not None:
            self._update_counts(counts)
        self._update_results()

    def _update_counts(self, counts: dict[str, Any]) -> None:
        """Label every option with what choosing it gives (the other choices kept)."""
        known, choice = self.ctx.known(), self.state.choice
        with self.state.lock:
            flt = self.state.qa_filter()
        options = _OptionCounts(self.ctx.store, flt, counts)
        task, task_all = options.of("task", chosen=choice.task != ALL)
        self.task.set_options(known.tasks, task, total=task_all)
        ftype, ftype_all = options.of("failure_type", chosen=choice.failure_type != ALL)
        self.failure_type.set_options(known.failure_types, ftype, total=ftype_all)
        split_values = [f"{name}:{part}" for name, parts in known.split_parts for part in parts]
        split, split_all = options.of("split", chosen=choice.split != ALL, known=known.split_counts, any_known=split_values)
        self.split.set_options(split_values, split, total=split_all)
        review, review_all = options.of("review_status", chosen=choice.review_status != ALL)
        self.review.set_options(REVIEW_STATUSES, review, total=review_all)
        finding, finding_all = options.of("finding_rule", chosen=choice.finding_rule != ALL, known=known.finding_counts,
                                          any_known=known.finding_rules)
        self.finding.set_options(known.finding_rules, finding, total=finding_all)
        runs, runs_all = options.of("prediction_run", chosen=choice.prediction_run != ALL, known=known.run_counts,
                                    any_known=known.runs)
        self.run.set_options([r for r, _ in known.runs], runs, total=runs_all, names=dict(known.runs))
        if choice.prediction_run != ALL:
            correct, correct_all = options.of("correct", chosen=choice.correct != ALL)
        else:
            correct, correct_all = {}, None
        self.correct.set_options(("correct", "incorrect"), correct, total=correct_all)
        self.correct.handle.disabled = choice.prediction_run == ALL
        for dropdown, value in ((self.task, choice.task), (self.failure_type, choice.failure_type),
                                (self.split, choice.split), (self.review, choice.review_status),
                                (self.finding, choice.finding_rule), (self.run, choice.prediction_run),
                                (self.correct, choice.correct)):
            dropdown.set_value(value)

    def _update_results(self) -> None:
        state = self.state
        rows = state.page_rows
        first = state.page_index * state.page_size + 1
        last = first + len(rows) - 1
        text = state.choice.text.strip()
        extra = f" · explanation contains “{escape_markdown(text)}”" if text else ""
        if rows:
            self.summary.content = f"**{state.total}** QA pairs match{extra} · showing {first}-{last}"
        else:
            self.summary.content = f"**0** QA pairs match{extra}"
        self.prev_page.disabled = state.page_index == 0
        self.next_page.disabled = state.next_after is None
        labels = tuple(row_label(self._row_number(i), r) for i, r in enumerate(rows))
        choose = f"(choose one of {len(rows)} pairs)" if rows else "(no results)"
        self._quiet = True
        try:
            self.results.options = (choose, *labels)
            selected = next((lab for lab, r in zip(labels, rows, strict=True) if r["qa_id"] == state.qa_id), None)
            self.results.value = selected or choose
        finally:
            self._quiet = False
        numbered = [(str(self._row_number(i)), r) for i, r in enumerate(rows[:12])]
        self.gallery_worker.submit(lambda: self._draw_gallery(numbered))

    def _draw_gallery(self, numbered: list[tuple[str, dict[str, Any]]]) -> None:
        grids = [(n, self._grid_path(r)) for n, r in numbered]
        self.gallery.image = images.gallery(grids, columns=3, cell_width=GALLERY_CELL_PX)

    def _grid_path(self, row: dict[str, Any]) -> Any:
        return images.gallery_source(self.ctx.store, row["grid_path"], cell_width=GALLERY_CELL_PX)

    def mark_selected(self, qa_id: str) -> None:
        """Show ``qa_id`` as chosen in the results list when it is on this page."""
        for i, r in enumerate(self.state.page_rows):
            if r["qa_id"] == qa_id:
                self._quiet = True
                try:
                    self.results.value = row_label(self._row_number(i), r)
                finally:
                    self._quiet = False
                return
