"""The records of label curation: a pair's current label, one annotation event, a requested change.

Their field order is the column order of the ``annotation_event`` table and of the exported
corrections files; :mod:`annotations.corrections` applies them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from datetime import datetime

import pyarrow as pa

from failgen_core.errors import FailAtlasError

__all__ = ["EVENT_COLUMNS", "AnnotationError", "AnnotationEvent", "Change", "ConflictError", "LabelState"]


class AnnotationError(FailAtlasError, ValueError):
    """A correction that cannot be applied (unknown QA pair, nothing to change or to undo)."""


class ConflictError(AnnotationError):
    """A save based on a stale revision: someone else changed the pair since it was read.

    Attributes:
        qa_id: the pair.
        base_revision: the revision the refused save was based on.
        revision: the pair's current revision.
        updated_by: who made the current revision.
        updated_at: when (UTC).
    """

    def __init__(self, qa_id: str, *, base_revision: int, revision: int, updated_by: str | None,
                 updated_at: datetime | None) -> None:
        when = f"{updated_at:%Y-%m-%d %H:%M:%S} UTC" if updated_at else "an unknown time"
        super().__init__(
            f"conflict on QA pair {qa_id}: it was changed by {updated_by or 'someone'} at {when} "
            f"(revision {revision}) after the revision {base_revision} your change was based on; "
            f"reload it and apply your change again"
        )
        self.qa_id = qa_id
        self.base_revision = base_revision
        self.revision = revision
        self.updated_by = updated_by
        self.updated_at = updated_at


@dataclass(frozen=True)
class LabelState:
    """The current curated label of one QA pair, with the generator's original values."""

    qa_id: str
    label: str  # "yes" / "no"
    failure_type: str  # failure type named by the curated label
    explanation: str  # curated answer text
    status: str  # unreviewed / accepted / corrected / rejected
    revision: int  # event id of the last event, 0 when never touched
    updated_by: str | None
    updated_at: datetime | None
    original_label: str  # as generated
    original_failure_type: str
    original_explanation: str

    @property
    def values(self) -> tuple[str, str, str]:
        """(label, failure_type, explanation)."""
        return (self.label, self.failure_type, self.explanation)

    @property
    def original_values(self) -> tuple[str, str, str]:
        """The generator's (label, failure_type, explanation)."""
        return (self.original_label, self.original_failure_type, self.original_explanation)


@dataclass(frozen=True)
class AnnotationEvent:
    """One row of ``annotation_event`` (field order is the table's column order)."""

    event_id: int
    qa_id: str
    author: str
    created_at: datetime
    base_revision: int
    action: str  # edit / annotate / accept / reject / undo / import / adjudicate
    old_label: str
    new_label: str
    old_failure_type: str
    new_failure_type: str
    old_explanation: str
    new_explanation: str
    old_status: str
    new_status: str
    note: str | None


@dataclass(frozen=True)
class Change:
    """A requested change of one QA pair; ``None`` values keep the current value."""

    qa_id: str
    action: str  # edit / annotate / accept / reject / undo / import / adjudicate
    label: str | None = None
    failure_type: str | None = None
    explanation: str | None = None
    status: str | None = None  # explicit new status (imports only); derived when None
    note: str | None = None
    author: str | None = None  # overrides the caller's author (imports keep the line's author)
    base_revision: int | None = None  # checked when not None


EVENT_COLUMNS = tuple(f.name for f in fields(AnnotationEvent))
EVENT_SCHEMA = pa.schema([
    ("event_id", pa.int64()), ("qa_id", pa.string()), ("author", pa.string()),
    ("created_at", pa.timestamp("us")), ("base_revision", pa.int64()), ("action", pa.string()),
    *[(name, pa.string()) for name in EVENT_COLUMNS[6:]],
])
