"""Shared helpers for CLI verbs: user-facing errors end the command with a clear message."""

from __future__ import annotations

import sys


class UserError(Exception):
    """An error caused by the user's input; printed without a traceback."""


def fail(message: str, *, code: int = 2) -> int:
    """Print ``message`` to stderr as ``failatlas: error: ...`` and return ``code``."""
    print(f"failatlas: error: {message}", file=sys.stderr)
    return code
