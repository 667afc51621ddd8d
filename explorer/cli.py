"""The ``failatlas`` command line: one verb per command, each a thin function over the library.

Each verb lives in a module of :mod:`explorer.commands` that exposes ``register(subparsers)``;
this module only composes them.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback

from failgen_core.errors import FailAtlasError

BUG_EXIT = 70  # EX_SOFTWARE: an unexpected exception (a bug)
USER_ERROR_EXIT = 2  # bad input or a refused operation (also argparse's code)

# Modules of explorer.commands, in the order their verbs appear in --help.
COMMAND_MODULES = ("tasks", "generate", "store_cmds", "curation", "team", "rerun", "imports", "lake", "evaluate", "suspects",
                   "serve")


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every registered verb."""
    parser = argparse.ArgumentParser(
        prog="failatlas",
        description="Generate, index, browse, curate and export robot-manipulation failure data.",
    )
    sub = parser.add_subparsers(dest="verb", metavar="<verb>")
    sub.required = True
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"explorer.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"explorer.commands.{name}":
                continue  # a verb module not written yet
            raise
        module.register(sub)
    return parser


def _os_error_line(exc: OSError) -> str:
    where = f"{exc.filename}: " if exc.filename else ""
    return f"{where}{exc.strerror or exc}"


def report_bug(exc: BaseException) -> None:
    """Print a short traceback (the last frames) and say that this is a bug."""
    frames = traceback.extract_tb(exc.__traceback__)[-4:]
    print("failatlas: internal error (this is a bug; please report it with the lines below):", file=sys.stderr)
    for line in traceback.format_list(frames):
        print(line.rstrip(), file=sys.stderr)
    print(f"{type(exc).__name__}: {exc}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code.

    The one error wrapper of the CLI: a :class:`failgen_core.errors.FailAtlasError` (bad input, a
    refused operation) or an OS error naming a file prints ``failatlas: error: ...`` and exits
    with status 2; any other exception is a bug: a short traceback and exit status 70.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.func(args)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except FailAtlasError as exc:
        print(f"failatlas: error: {exc}", file=sys.stderr)
        return USER_ERROR_EXIT
    except OSError as exc:  # a file that vanished or cannot be read/written mid-command
        print(f"failatlas: error: {_os_error_line(exc)}", file=sys.stderr)
        return USER_ERROR_EXIT
    except Exception as exc:  # noqa: BLE001 - the last resort: report it as a bug
        report_bug(exc)
        return BUG_EXIT
    return int(code or 0)


if __name__ == "__main__":
    raise SystemExit(main())
