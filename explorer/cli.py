"""The ``failatlas`` command line: one verb per command, each a thin function over the library.

Each verb lives in a module of :mod:`explorer.commands` that exposes ``register(subparsers)``;
this module only composes them.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# Modules of explorer.commands, in the order their verbs appear in --help.
COMMAND_MODULES = ("tasks", "generate", "store_cmds", "curation", "rerun")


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


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.func(args)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return int(code or 0)


if __name__ == "__main__":
    raise SystemExit(main())
