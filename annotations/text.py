"""Validation of curated values: labels, failure types, review statuses and free text.

Explanations and notes are plain text. HTML is kept as literal text (it is never rendered as
markup by FailAtlas: the UI shows it escaped), control characters other than newline and tab are
stripped, line endings are normalised to ``\\n`` and text over the limit is refused with a message
that names the field, its length and the limit.
"""

from __future__ import annotations

import re
import unicodedata

from failgen_core.dataset.vocabulary import STORED_MODES, STORED_TYPES
from failgen_core.errors import FailAtlasError
from store.effective import REVIEW_STATUSES

MAX_EXPLANATION_CHARS = 2000  # longest explanation accepted (after sanitising)
MAX_NOTE_CHARS = 2000  # longest note accepted on an annotation event
MAX_AUTHOR_CHARS = 200  # longest author name

LABELS = ("yes", "no")
STATUSES = REVIEW_STATUSES  # defined once, in store.effective
ACTIONS = ("edit", "accept", "reject", "undo", "import")

# The registered failure types with their AHA modes, plus "none" (nominal) and "unknown" (imported
# answers that name no known type): the vocabulary's views, so a type registered later is accepted.
FAILURE_MODES = STORED_MODES
FAILURE_TYPES = STORED_TYPES

_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


class TextError(FailAtlasError, ValueError):
    """A curated value that cannot be accepted (bad label, unknown type, text over a limit)."""


def strip_controls(text: str) -> str:
    """Normalise line endings to ``\\n`` and remove control characters except newline and tab.

    Unicode format characters that hide text (zero-width and bidirectional overrides, category
    ``Cf``) are removed too, so what a reviewer sees is what is stored.
    """
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    text = _CONTROL.sub("", text)
    if any(unicodedata.category(ch) == "Cf" for ch in text):
        text = "".join(ch for ch in text if unicodedata.category(ch) != "Cf")
    return text


def clean_text(value: object, *, field: str, limit: int) -> str:
    """Sanitise a free-text value and enforce its length limit.

    Args:
        value: The submitted value; must be a string.
        field: Name used in error messages (``"explanation"``, ``"note"``).
        limit: Largest accepted length in characters, counted after sanitising.

    Returns:
        The text with control characters stripped and surrounding whitespace removed.

    Raises:
        TextError: When the value is not a string or is longer than ``limit``.
    """
    if not isinstance(value, str):
        raise TextError(f"{field} must be text, got {type(value).__name__}")
    text = strip_controls(value).strip()
    if len(text) > limit:
        raise TextError(f"{field} is {len(text):,} characters long; the limit is {limit:,}")
    return text


def clean_explanation(value: object) -> str:
    """An explanation ready to store (see :func:`clean_text`); an empty one is refused."""
    text = clean_text(value, field="explanation", limit=MAX_EXPLANATION_CHARS)
    if not text:
        raise TextError("explanation is empty")
    return text


def clean_note(value: object | None) -> str | None:
    """A note ready to store, or ``None`` when no note (or only whitespace) was given."""
    if value is None:
        return None
    text = clean_text(value, field="note", limit=MAX_NOTE_CHARS)
    return text or None


def clean_author(value: object) -> str:
    """An author name: non-empty single-line text of at most :data:`MAX_AUTHOR_CHARS`."""
    text = clean_text(value, field="author", limit=MAX_AUTHOR_CHARS).replace("\n", " ").replace("\t", " ")
    if not text:
        raise TextError("author is empty")
    return text


def clean_label(value: object) -> str:
    """``"yes"`` or ``"no"`` (case and surrounding whitespace ignored)."""
    text = value.strip().lower() if isinstance(value, str) else value
    if text not in LABELS:
        raise TextError(f"label must be 'yes' or 'no', got {value!r}")
    return str(text)


def clean_failure_type(value: object) -> str:
    """One of :data:`FAILURE_TYPES` (case and surrounding whitespace ignored)."""
    text = value.strip().lower() if isinstance(value, str) else value
    if text not in FAILURE_MODES:
        raise TextError(f"unknown failure type {value!r}; expected one of {', '.join(FAILURE_TYPES)}")
    return str(text)


def clean_status(value: object) -> str:
    """One of :data:`STATUSES`."""
    if value not in STATUSES:
        raise TextError(f"unknown review status {value!r}; expected one of {', '.join(STATUSES)}")
    return str(value)
