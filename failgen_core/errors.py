"""The project's error base: every user-facing error of FailAtlas is a :class:`FailAtlasError`.

It lives here, at the bottom of the import graph (docs/ARCHITECTURE.md, layers), so that every package can
derive its own errors from it: ``failgen_core`` (task files, templates, generation), ``store``
(:class:`store.errors.StoreError`), ``annotations`` (corrections, text, splits, checks, exports)
and ``evaluation``. The ``failatlas`` CLI prints any of them as one ``failatlas: error: ...``
message and exits with status 2; anything else is a bug and is reported as one.

Messages name the file, line or field at fault and speak of the library's parameters, never of
command-line flags (the CLI maps its flags to parameters).
"""

from __future__ import annotations


class FailAtlasError(Exception):
    """Base of every user-facing FailAtlas error (bad input, refused operation); print the message."""


class InputFileError(FailAtlasError, ValueError):
    """An input file or folder that is missing, unreadable or not of the expected kind."""


class GenerationError(FailAtlasError, ValueError):
    """Generation options that cannot be used (bad parameter, dataset folder in the way)."""
