"""The reviewer's adjudication view in the pair panel: every annotator's version of a pair they
disagree on, side by side, and "Use this version".

A pair is a disagreement when, in an assignment batch, the versions of its annotators differ in
label or failure type (:func:`annotations.agreement.disagreements`). A reviewer or admin sees
the versions as a table, picks one (or the editor's values, for a merged version) and the pair's
effective label becomes it through :func:`annotations.corrections.adjudicate`, with the signed-in
reviewer as author. "Next disagreement" walks the disagreements no reviewer has settled yet.

Viewers and annotators are shown nothing of this (annotators label blind: the other versions are
not even sent to their tab), and an adjudication their tab asks for anyway is refused by
:mod:`annotations.corrections`, which checks the tab's role.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from annotations import agreement, assignments, corrections
from annotations.agreement import Disagreement
from annotations.corrections import LabelState
from annotations.users import can_adjudicate
from explorer.ui.text import escape_markdown, md_table

if TYPE_CHECKING:
    from explorer.ui.pair import PairPanel

MERGED = "the editor's values (merged)"
NO_CHOICE = "(no versions)"


class AdjudicationView:
    """Shows the versions of the pair the pair panel shows; call :meth:`show` with its qa_id."""

    def __init__(self, pair: PairPanel, *, on_select: Callable[[str], None] | None) -> None:
        self.pair, self._on_select = pair, on_select
        self.disagreement: Disagreement | None = None
        gui = pair.gui
        self.folder = gui.add_folder("Adjudicate", visible=False)
        with self.folder:
            self.summary = gui.add_markdown("")
            self.table = gui.add_markdown("")
            self.choice = gui.add_dropdown("Version", (NO_CHOICE,), hint="whose version the pair keeps")
            self.use = gui.add_button("Use this version", color="green")
            self.next = gui.add_button("Next disagreement", color="gray")
        self.use.on_click(lambda _e: self.do_adjudicate())
        self.next.on_click(lambda _e: self.go_next())

    # ------------------------------------------------------------------ reading
    def _reviewer(self) -> bool:
        return can_adjudicate(self.pair.role())

    def disagreement_of(self, qa_id: str) -> Disagreement | None:
        """The pair's disagreement: the newest batch's not yet settled one, else the newest settled one."""
        store = self.pair.ctx.store
        found = [d for name in assignments.batches_of(store, qa_id)
                 for d in agreement.disagreements(store, name) if d.qa_id == qa_id]
        open_ = [d for d in found if not d.adjudicated]
        return (open_ or found or [None])[-1]

    def unsettled(self) -> list[Disagreement]:
        """Every disagreement not settled yet, by batch (oldest first) and qa_id."""
        store = self.pair.ctx.store
        return [d for name in assignments.batch_names(store) for d in agreement.disagreements(store, name)
                if not d.adjudicated]

    def show(self, qa_id: str | None) -> None:
        """Show the versions of ``qa_id`` (a reviewer's tab; hidden in every other)."""
        if not self._reviewer():  # nothing is read for a tab that may not adjudicate
            self.disagreement = None
            self.folder.visible = False
            return
        self.disagreement = self.disagreement_of(qa_id) if qa_id else None
        left = len(self.unsettled())
        d = self.disagreement
        if d is None:
            self.folder.visible = left > 0
            self.summary.content = f"The annotators agree on this pair (or it is in no batch) · **{left}** " \
                                   "disagreement(s) left to settle"
            self.table.content = ""
            self.choice.options = (NO_CHOICE,)
            self.use.disabled = True
            self.next.disabled = left == 0
            return
        state = "settled" if d.adjudicated else "open"
        self.summary.content = (
            f"The annotators of `{escape_markdown(d.batch)}` disagree on the "
            f"{escape_markdown(' and '.join(x.replace('_', ' ') for x in d.differs_in))} · {state} · "
            f"**{left}** disagreement(s) left to settle")
        self.table.content = md_table(["annotator", "label", "failure type", "explanation"],
                                      [[v.user, v.label, v.failure_type, v.explanation] for v in d.versions])
        names = tuple(v.user for v in d.versions)
        keep = self.choice.value if self.choice.value in names else names[0]
        self.choice.options = (*names, MERGED)
        self.choice.value = keep
        self.use.disabled = False
        self.next.disabled = left == 0 or (left == 1 and not d.adjudicated)
        self.folder.visible = True

    # ------------------------------------------------------------------ writing
    def do_adjudicate(self, version: str | None = None) -> LabelState | None:
        """Settle the shown pair with ``version`` (an annotator's name or :data:`MERGED`; the dropdown's when None).

        The role is checked where the label is written: a tab that may not adjudicate writes nothing.
        """
        with self.pair.state.switch_lock:  # not during a switch to another pair
            return self._adjudicate(version)

    def _adjudicate(self, version: str | None) -> LabelState | None:
        pair, base = self.pair, self.pair.label_state
        if base is None:
            return None
        d = self.disagreement
        if d is None or d.qa_id != base.qa_id:  # a tab that was shown nothing: the write below checks its role
            d = self.disagreement_of(base.qa_id)
        if d is None:
            return None
        version = version if version is not None else self.choice.value
        if version == MERGED:
            values = (pair.label.value, pair.failure_type.value, pair.explanation.value)
            note = f"merged version (batch {d.batch})"
        else:
            picked = next((v for v in d.versions if v.user == version), None)
            if picked is None:
                pair.notify("Not adjudicated", f"{version} gave no version of this pair in {d.batch}")
                return None
            values = (picked.label, picked.failure_type, picked.explanation)
            note = f"{picked.user}'s version (batch {d.batch})"
        label, ftype, text = values
        done = pair.write(lambda: corrections.adjudicate(
            pair.ctx.store, base.qa_id, author=pair.author(), role=pair.role(), label=label, failure_type=ftype,
            explanation=text, note=note, base_revision=base.revision), "Adjudicated", action="adjudicate")
        if done is not None:
            self.show(base.qa_id)
        return done

    def go_next(self) -> str | None:
        """Select the next disagreement not settled yet (after the shown pair, wrapping)."""
        if not self._reviewer() or self._on_select is None:
            return None
        here = self.pair.label_state.qa_id if self.pair.label_state else None
        ids = list(dict.fromkeys(d.qa_id for d in self.unsettled()))
        start = ids.index(here) + 1 if here in ids else 0
        for k in range(len(ids)):
            target = ids[(start + k) % len(ids)]
            if target != here:
                self._on_select(target)
                return target
        self.pair.notify("Next disagreement", "no other disagreement is left to settle")
        return None
