"""The pair panel: the selected sub-task's grid, question, ground truth, generator parameters,
each prediction run's answer with its scores, for a reviewer the annotators' versions of a pair
they disagree on (:mod:`explorer.ui.adjudication`), and the editor (label, failure type,
explanation; Save, Accept, Reject, Undo; the pair's history).

Every save carries the revision the pair had when it was shown; a stale save is refused by
:mod:`annotations.corrections` with who and when, shown here, and the user's text stays in the
editor (nothing is overwritten on either side). Every text from the data or a user is escaped
before it reaches a markdown element (:func:`explorer.ui.text.escape_markdown`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from annotations import corrections
from annotations.corrections import AnnotationError, ConflictError, LabelState
from annotations.text import FAILURE_TYPES, TextError
from annotations.users import VIEWER
from explorer.ui import images
from explorer.ui.adjudication import AdjudicationView
from explorer.ui.text import escape_markdown, format_value, md_table, pretty_params, short_id, when
from explorer.viewing.numbering import subtask_text

if TYPE_CHECKING:
    from explorer.ui.app import ExplorerContext
    from explorer.ui.state import ClientState

GRID_WIDTH_PX = 720  # the pair panel's width less its margins
GRID_HEIGHT_PX = 340  # the grid's box is at most this tall, so the editor's buttons stay above the fold
EXPLANATION_MIN_HEIGHT = "7.5em"  # about six lines of the editor's text
REVIEW_ACTIONS = ("Accept", "Reject", "Undo")
SCORE_SKIP = {"run_id", "qa_id", "text", "label", "run_name", "model", "run_created_at", "settings"}


def _subtask_or_dash(k: int | None) -> str:
    return "-" if k is None else subtask_text(int(k))


class PairPanel:
    """Shows one QA pair and edits its label. Call :meth:`show` with a qa_id."""

    def __init__(self, gui: Any, ctx: ExplorerContext, state: ClientState, *,
                 notify: Callable[[str, str], None], on_saved: Callable[[str, str], None],
                 on_select: Callable[[str], None] | None = None) -> None:
        self.gui, self.ctx, self.state = gui, ctx, state
        self._notify, self._on_saved = notify, on_saved
        self.label_state: LabelState | None = None  # as last read: its revision is the save's base
        self.row: dict[str, Any] | None = None
        self.conflict: ConflictError | None = None
        self.title = gui.add_markdown("Select a QA pair in **Browse**.")
        self.grid = gui.add_image(images.placeholder("no pair selected", (640, 200)), label=None, format="png")
        self.question = gui.add_markdown("")
        self.truth = gui.add_markdown("")
        # a reviewer settles a disagreement looking at the grid and the versions together
        self.adjudication = AdjudicationView(self, on_select=on_select)
        # The editor comes right after what it judges: at 1920x1080 its buttons are on screen
        # without scrolling (an end-to-end test measures them); the rest is below it.
        with gui.add_folder("Correct the label"):
            self.status = gui.add_markdown("")
            self.conflict_md = gui.add_markdown("", visible=False)
            self.label = gui.add_dropdown("Label", ("yes", "no"), initial_value="yes")
            self.failure_type = gui.add_dropdown("Failure type", FAILURE_TYPES, initial_value=FAILURE_TYPES[0])
            self.explanation = gui.add_text("Explanation", "", multiline=True)
            # viser's multi-line box starts two lines tall; this is the explorer's only one, so a
            # page-wide rule makes it about six lines tall from the start (it still grows and scrolls)
            gui.add_html(f"<style>textarea {{ min-height: {EXPLANATION_MIN_HEIGHT} !important; }}</style>")
            self.note = gui.add_text("Note", "", hint="optional, kept with the event")
            self.save = gui.add_button("Save", color="blue")
            # one row for the three review actions: four full-width buttons would not fit above the fold
            self.review = gui.add_button_group("Review", REVIEW_ACTIONS)
            self.reload = gui.add_button("Reload pair", color="gray", visible=False)
        self.enlarge = gui.add_button("Enlarge grid", icon=None)
        self.enlarge.on_click(self._enlarge)
        with gui.add_folder("Predictions"):
            self.predictions = gui.add_markdown("No predictions yet.")
        with gui.add_folder("Generator parameters", expand_by_default=False):
            self.params = gui.add_markdown("")
        with gui.add_folder("History", expand_by_default=False):
            self.history = gui.add_markdown("No changes yet.")
        self.save.on_click(lambda _e: self.do_save())
        self.review.on_click(lambda e: self.do_review(str(e.target.value).lower()))
        self.reload.on_click(lambda _e: self.show(self.state.qa_id) if self.state.qa_id else None)
        self._set_editor_enabled(False)

    # ------------------------------------------------------------------ display
    def _set_editor_enabled(self, enabled: bool) -> None:
        for h in (self.label, self.failure_type, self.explanation, self.note, self.save, self.enlarge):
            h.disabled = not enabled  # a button group cannot be disabled: do_review ignores it without a pair

    def show(self, qa_id: str) -> None:
        """Show pair ``qa_id``: its grid, texts, predictions, editor values and history."""
        store = self.ctx.store
        row = store.qa(qa_id)
        if row is None:
            self._notify("Unknown pair", f"QA pair {qa_id} is not in the store")
            return
        state = corrections.get_label(store, qa_id)
        episode = store.episode(row["episode_id"]) or {}
        self.row, self.label_state, self.conflict = row, state, None
        total = episode.get("num_keyframes")
        self.title.content = (
            f"### {escape_markdown(row['task'])} · {subtask_text(row['subtask'], total)} · "
            f"`{escape_markdown(short_id(qa_id, 12))}`"
        )
        problem = images.grid_problem(store, row["grid_path"], row.get("grid_sha256"))
        grid = None if problem else images.panel_grid(self._grid_file(row), GRID_WIDTH_PX, GRID_HEIGHT_PX)
        self.grid.image = grid if grid is not None else images.placeholder(problem or "grid image missing", (640, 200))
        self.question.content = "**Question**  \n" + escape_markdown(row["question"].removeprefix("<image>\n"))
        self.truth.content = self._truth_md(row)
        self.params.content = self._params_md(row, episode)
        self.predictions.content = self._predictions_md(qa_id)
        self._fill_editor(state)
        self._show_history(qa_id)
        self.conflict_md.visible = False
        self.reload.visible = False
        self._set_editor_enabled(True)
        self.adjudication.show(qa_id)

    def _grid_file(self, row: dict[str, Any]) -> Any:
        return images.dataset_image(self.ctx.store, row["grid_path"], variant="view")

    @staticmethod
    def _truth_md(row: dict[str, Any]) -> str:
        lines = [
            f"**Ground truth** (effective, {escape_markdown(row.get('review_status') or 'unreviewed')}): "
            f"**{escape_markdown(row['label'])}** · {escape_markdown(row['failure_type'])}",
            escape_markdown(row["explanation"]),
        ]
        if (row["label"], row["failure_type"], row["explanation"]) != (
                row["original_label"], row["original_failure_type"], row["original_explanation"]):
            lines += ["", f"*Generated:* **{escape_markdown(row['original_label'])}** · "
                          f"{escape_markdown(row['original_failure_type'])} — "
                          f"{escape_markdown(row['original_explanation'])}"]
        return "  \n".join(lines)

    @staticmethod
    def _params_md(row: dict[str, Any], episode: dict[str, Any]) -> str:
        params = pretty_params(episode.get("params"))
        spec = pretty_params(episode.get("failure_spec"))
        rows = [
            ["episode", episode.get("episode_id", row["episode_id"])],
            ["seed", row.get("seed")],
            ["failure type", episode.get("failure_type", row.get("original_failure_type"))],
            ["mode", episode.get("failure_mode", row.get("failure_mode"))],
            ["injected at", _subtask_or_dash(episode.get("failure_keyframe"))],
            ["failed (measured)", _subtask_or_dash(episode.get("failed_subtask"))],
            ["nominal episode", episode.get("source_episode_id") or "-"],
            ["success", episode.get("success")],
            *[[f"param {k}", format_value(v)] for k, v in params.items()],
            *[[f"spec {k}", format_value(v)] for k, v in spec.items() if k not in ("type", "keyframe")],
            ["camera rows", row.get("camera_order")],
        ]
        return md_table(["field", "value"], rows)

    def _item_scores(self, qa_id: str) -> dict[str, dict[str, float]]:
        """Per-item scores by run (the evaluation's ``prediction_score`` table, when the store has it)."""
        try:
            rows = self.ctx.store.sql("SELECT run_id, metric, value FROM prediction_score WHERE qa_id = ? "
                                      "ORDER BY metric", [qa_id]).rows
        except Exception:  # an older store without per-item scores
            return {}
        out: dict[str, dict[str, float]] = {}
        for run_id, metric, value in rows:
            out.setdefault(run_id, {})[metric] = value
        return out

    def _predictions_md(self, qa_id: str) -> str:
        preds = self.ctx.store.predictions(qa_id)
        if not preds:
            return "No predictions yet."
        scores = self._item_scores(qa_id)
        for p in preds:
            for metric, value in scores.get(p.get("run_id"), {}).items():
                p.setdefault(metric, value)
        table = []
        score_names: list[str] = []
        for p in preds:
            for k, v in p.items():
                if k not in SCORE_SKIP and k not in score_names and (isinstance(v, int | float | bool) or v is None):
                    score_names.append(k)
        for p in preds:
            table.append([p.get("run_name") or p.get("run_id"), p.get("model") or "", p.get("text") or "",
                          p.get("label") or "", *[format_value(p.get(k)) if p.get(k) is not None else "" for k in score_names]])
        return md_table(["run", "model", "answer", "label", *score_names], table)

    def _fill_editor(self, state: LabelState) -> None:
        self.label.value = state.label if state.label in ("yes", "no") else "yes"
        self.failure_type.value = state.failure_type if state.failure_type in FAILURE_TYPES else FAILURE_TYPES[0]
        self.explanation.value = state.explanation
        self.note.value = ""
        by = f" by {escape_markdown(state.updated_by)} at {when(state.updated_at)}" if state.updated_by else ""
        self.status.content = f"Status **{state.status}** · revision {state.revision}{by}"

    def _show_history(self, qa_id: str) -> None:
        events = corrections.history(self.ctx.store, qa_id)
        if not events:
            self.history.content = "No changes yet."
            return
        rows = [[e.event_id, when(e.created_at), e.author, e.action, e.new_status,
                 f"{e.old_label} → {e.new_label}" if e.old_label != e.new_label else e.new_label,
                 e.new_explanation if e.old_explanation != e.new_explanation else "(unchanged)", e.note or ""]
                for e in reversed(events)]
        self.history.content = md_table(["#", "when", "who", "action", "status", "label", "explanation", "note"], rows)

    def _enlarge(self, _event: Any) -> None:
        if self.row is None or images.grid_problem(self.ctx.store, self.row["grid_path"], self.row.get("grid_sha256")):
            return
        grid = images.read_rgb(self._grid_file(self.row))
        if grid is None:
            return
        with self.gui.add_modal(f"Grid · {self.row['task']} · {subtask_text(self.row['subtask'])}") as modal:
            box = (2 * GRID_WIDTH_PX, round(2 * GRID_WIDTH_PX / images.PANEL_ASPECT))
            big = images.fold(grid, box) if images.fold_rows(grid.shape, box) > 1 else images.fit_width(grid, box[0])
            self.gui.add_image(big, format="png")
            self.gui.add_markdown(escape_markdown(self.row["question"].removeprefix("<image>\n")))
            self.gui.add_button("Close").on_click(lambda _e: modal.close())

    # ------------------------------------------------------------------ writing
    def author(self) -> str:
        """Who the tab's writes are recorded as: the signed-in user, else the typed annotator."""
        with self.state.lock:
            return self.state.user or self.state.annotator or self.ctx.user

    def role(self) -> str | None:
        """The role the server checks each write against (None: no users, every write allowed)."""
        with self.state.lock:
            return self.state.role or (VIEWER if self.ctx.sign_in else None)

    def do_save(self) -> LabelState | None:
        """Save the editor's label, failure type and explanation (based on the revision shown)."""
        with self.state.switch_lock:  # not during a switch to another pair
            if self.label_state is None:
                return None
            base = self.label_state
            label, ftype, text = self.label.value, self.failure_type.value, self.explanation.value
            if self.state.user is not None and (label, ftype, text) == base.values:
                # A signed-in annotator who agrees with what the pair shows records that too.
                return self.write(lambda: corrections.annotate(
                    self.ctx.store, base.qa_id, author=self.author(), base_revision=base.revision, label=label,
                    failure_type=ftype, explanation=text, note=self.note.value or None, role=self.role(),
                ), "Saved", action="annotate")
            return self.write(lambda: corrections.edit(
                self.ctx.store, base.qa_id, author=self.author(), base_revision=base.revision,
                label=label if label != base.label else None,
                failure_type=ftype if ftype != base.failure_type else None,
                explanation=text if text != base.explanation else None,
                note=self.note.value or None, role=self.role(),
            ), "Saved", action="edit")

    def do_review(self, action: str) -> LabelState | None:
        """Accept, reject or undo the pair (based on the revision shown)."""
        with self.state.switch_lock:  # not during a switch to another pair
            if self.label_state is None:
                return None
            fn = {"accept": corrections.accept, "reject": corrections.reject, "undo": corrections.undo}[action]
            base = self.label_state
            return self.write(lambda: fn(self.ctx.store, base.qa_id, author=self.author(), base_revision=base.revision,
                                          note=self.note.value or None, role=self.role()),
                              action.capitalize() + "ed" if action != "undo" else "Undone", action=action)

    def notify(self, title: str, body: str) -> None:
        """A short notification in this tab."""
        self._notify(title, body)

    def write(self, op: Callable[[], LabelState], done: str, *, action: str) -> LabelState | None:
        """Run the write ``op`` (an ``action`` of the event log); show a conflict or a refusal, else
        the new state: the notification first (the write is committed), then editor and history."""
        try:
            new_state = op()
        except ConflictError as exc:
            self.conflict = exc
            self.conflict_md.content = (
                f"**Conflict — not saved.** This pair was changed by **{escape_markdown(exc.updated_by or 'someone')}** "
                f"at {when(exc.updated_at)} (revision {exc.revision}; you edited revision {exc.base_revision}). "
                "Your text is still in the editor; press *Reload pair* to see their version, then apply yours again."
            )
            self.conflict_md.visible = True
            self.reload.visible = True
            self._notify("Conflict", f"changed by {exc.updated_by or 'someone'} at {when(exc.updated_at)}")
            return None
        except (TextError, AnnotationError) as exc:
            self._notify("Not saved", str(exc))
            return None
        qa_id = new_state.qa_id
        self.label_state = new_state
        self.conflict = None
        self.conflict_md.visible = False
        self.reload.visible = False
        self._notify(done, f"revision {new_state.revision}, status {new_state.status}")
        row = self.ctx.store.qa(qa_id)
        if row is not None:
            self.row = row
            self.truth.content = self._truth_md(row)
        self._fill_editor(new_state)
        self._show_history(qa_id)
        self._on_saved(qa_id, action)
        return new_state
