"""Text limits and value validation of curated labels."""

from __future__ import annotations

import pytest

from annotations.text import (
    MAX_EXPLANATION_CHARS,
    TextError,
    clean_explanation,
    clean_failure_type,
    clean_label,
    clean_note,
    strip_controls,
)


def test_control_characters_are_stripped_but_newlines_and_tabs_kept() -> None:
    raw = "No,\x00 the\x07 gripper\r\nslipped\tout\x1b[31m.\u200b\x7f"
    assert strip_controls(raw) == "No, the gripper\nslipped\tout[31m."
    assert clean_explanation("  Yes, it worked.\x0c \n") == "Yes, it worked."


def test_html_is_kept_as_literal_text() -> None:
    text = "No, <b>the</b> <script>alert('x')</script> &amp; more"
    assert clean_explanation(text) == text


def test_explanation_over_the_limit_is_refused_with_a_clear_message() -> None:
    assert len(clean_explanation("x" * MAX_EXPLANATION_CHARS)) == MAX_EXPLANATION_CHARS
    with pytest.raises(TextError, match=r"explanation is 2,001 characters long; the limit is 2,000"):
        clean_explanation("x" * (MAX_EXPLANATION_CHARS + 1))
    # Control characters do not count: they are stripped before the length is measured.
    assert len(clean_explanation("x" * MAX_EXPLANATION_CHARS + "\x00" * 10)) == MAX_EXPLANATION_CHARS


def test_bad_values_are_refused() -> None:
    with pytest.raises(TextError, match="empty"):
        clean_explanation(" \x00 ")
    with pytest.raises(TextError, match="must be text"):
        clean_explanation(42)
    with pytest.raises(TextError, match="'yes' or 'no'"):
        clean_label("maybe")
    with pytest.raises(TextError, match="unknown failure type"):
        clean_failure_type("explosion")
    assert clean_label(" YES ") == "yes"
    assert clean_failure_type("Slip") == "slip"
    assert clean_note("  ") is None
