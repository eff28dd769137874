"""Entry point of the ``sb3_plume`` command: one sub-command per module of this package.

Each sub-command module defines ``add_parser(subparsers)`` that registers its parser and sets
``func`` (called with the parsed arguments, returning an exit code). Expected user errors (bad values,
missing files) become a one-line message and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: Sub-command modules, in the order ``--help`` lists them.
COMMAND_MODULES = ("train", "dagger", "evaluate", "validate", "tables", "export", "plot", "sweep", "zoo")


class UsageError(ValueError):
    """A bad command-line value; reported as one line."""


def build_parser() -> argparse.ArgumentParser:
    from sb3_plume import __version__

    parser = argparse.ArgumentParser(prog="sb3_plume", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"sb3_plume {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"sb3_plume.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"sb3_plume.cli.{name}":
                raise
            continue
        module.add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    # Bad input raises ValueError (or FileNotFoundError) with a message naming it; anything else, a KeyError
    # included, is a bug and keeps its traceback.
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError) as exc:
        print(f"sb3_plume {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sb3_plume {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
