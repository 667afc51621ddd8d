"""Shared helpers for CLI verbs: user-facing errors end the command with a clear message."""

from __future__ import annotations

import sys

from failgen_core.errors import FailAtlasError


class UserError(FailAtlasError):
    """An error caused by the user's command line; printed without a traceback."""


def fail(message: str, *, code: int = 2) -> int:
    """Print ``message`` to stderr as ``failatlas: error: ...`` and return ``code``."""
    print(f"failatlas: error: {message}", file=sys.stderr)
    return code
