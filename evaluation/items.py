"""The QA items a predictor answers and a metric scores: effective labels and image paths.

:func:`load_items` is the one seam to the store's item iterator; everything in ``evaluation``
reads items through it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from failgen_core.errors import FailAtlasError
from store import Store

__all__ = ["EvalItem", "EvaluationError", "SplitPart", "load_items", "parse_split_part"]

PARTS = ("train", "val", "test")


class EvaluationError(FailAtlasError, ValueError):
    """Bad evaluation input (unknown split or run, a malformed predictions file, bad settings)."""


@dataclass(frozen=True)
class SplitPart:
    """A split name and (optionally) one of its parts."""

    name: str  # split name
    part: str | None  # "train" / "val" / "test", or None for the whole split


def parse_split_part(text: str) -> SplitPart:
    """Parse ``NAME`` or ``NAME:PART``.

    Raises:
        EvaluationError: an empty name or an unknown part.
    """
    name, _, part = text.partition(":")
    if not name.strip():
        raise EvaluationError(f"bad split {text!r}: expected NAME or NAME:PART")
    if part and part not in PARTS:
        raise EvaluationError(f"unknown split part {part!r} in {text!r}; expected one of {', '.join(PARTS)}")
    return SplitPart(name.strip(), part or None)


@dataclass(frozen=True)
class EvalItem:
    """One QA pair with its effective (possibly corrected) label, failure type and answer."""

    qa_id: str
    episode_id: str
    task: str
    subtask: int  # sub-task index k
    question: str
    label: str  # effective label, "yes" / "no"
    failure_type: str  # effective failure type of the episode ("none" for nominal)
    explanation: str  # effective answer text ("No, the gripper ...")
    image_path: Path  # absolute path of the grid PNG
    camera_order: tuple[str, ...]  # grid rows, top to bottom
    split_part: str | None  # the item's split part, when loaded from a split
    names_failure: bool  # True on the failed sub-task itself: its answer names the failure type

    @property
    def target_class(self) -> str:
        """"yes", the failure type on the failed sub-task, or "after_failure" on later sub-tasks."""
        if self.label == "yes":
            return "yes"
        return self.failure_type if self.names_failure and self.failure_type != "none" else "after_failure"


def _failed_subtasks(store: Store) -> dict[str, int | None]:
    rows = store.sql("SELECT episode_id, failed_subtask FROM episode").rows
    return {r[0]: (None if r[1] is None else int(r[1])) for r in rows}


def _known_split(store: Store, name: str) -> bool:
    return bool(store.sql("SELECT count(*) FROM split_assignment WHERE name = ?", [name]).rows[0][0])


def load_items(store: Store, split: SplitPart | None = None) -> list[EvalItem]:
    """All QA items of a split part (or of the whole store), ordered by qa_id, rejected ones left out.

    Reads :meth:`store.Store.items` (the one definition of effective labels) and adds what scoring
    needs: whether the item is the episode's failed sub-task (its answer names the failure type).

    Args:
        store: an open store.
        split: the split and part; None for every QA pair.

    Raises:
        EvaluationError: the split does not exist.
    """
    if split is not None and not _known_split(store, split.name):
        raise EvaluationError(f"unknown split {split.name!r}; create it with `failatlas split`")
    rows = list(store.items(split=split.name if split else None, part=split.part if split else None))
    failed = _failed_subtasks(store)
    # The first "no" of each episode, for episodes whose failed sub-task is not recorded.
    first_no: dict[str, int] = {}
    for r in rows:
        if r.label == "no":
            first_no[r.episode_id] = min(first_no.get(r.episode_id, 1 << 30), r.subtask)
    items = []
    for r in rows:
        if r.image_path is None:
            raise EvaluationError(f"QA {r.qa_id}: grid path {r.grid_path!r} escapes the dataset root {store.root}")
        fs = failed.get(r.episode_id)
        if fs is None:
            fs = first_no.get(r.episode_id)
        items.append(
            EvalItem(
                qa_id=r.qa_id,
                episode_id=r.episode_id,
                task=r.task,
                subtask=int(r.subtask),
                question=r.question,
                label=r.label,
                failure_type=r.failure_type or "none",
                explanation=r.explanation or "",
                image_path=r.image_path,
                camera_order=tuple(c for c in (r.camera_order or "").split(",") if c),
                split_part=r.part,
                names_failure=r.label == "no" and fs is not None and r.subtask == fs,
            )
        )
    return items
