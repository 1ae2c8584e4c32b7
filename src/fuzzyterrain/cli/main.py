"""``fuzzyterrain`` command line: argument parsing only; each subcommand calls the public API.

Subcommand modules are imported when the parser is built, but they import numpy, scipy and the
library itself only inside their ``run`` function, so ``fuzzyterrain --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
import warnings
from collections.abc import Sequence

__all__ = ["main"]

#: subcommand name -> module defining ``add_parser(subparsers)`` and ``run(args) -> int``.
SUBCOMMANDS = {
    "map": "fuzzyterrain.cli.map_cmd",
    "simulate": "fuzzyterrain.cli.simulate_cmd",
    "reproduce": "fuzzyterrain.cli.reproduce_cmd",
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(2, f"fuzzyterrain: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every available subcommand."""
    parser = _Parser(
        prog="fuzzyterrain",
        description="Fuzzy elevation maps from one ground-based 3D laser scan.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--quiet", "-q", action="store_true", help="print nothing but errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for module_name in SUBCOMMANDS.values():
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name != module_name:
                raise
            continue
        module.add_parser(sub)
    for subparser in sub.choices.values():  # global flags also after the subcommand
        subparser.add_argument(
            "--debug",
            action="store_true",
            default=argparse.SUPPRESS,
            help="show tracebacks on errors",
        )
        subparser.add_argument(
            "--quiet",
            "-q",
            action="store_true",
            default=argparse.SUPPRESS,
            help="print nothing but errors",
        )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 1 error, 2 usage error)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    logging.basicConfig(
        level=logging.WARNING if args.quiet else logging.INFO,
        format="%(message)s",
        stream=sys.stderr,
    )
    from fuzzyterrain.cli.usage import UsageError
    from fuzzyterrain.errors import FitWarning, FuzzyTerrainError

    try:
        with warnings.catch_warnings():  # one line each on stderr; fit warnings never raise
            warnings.simplefilter("default", FitWarning)
            warnings.showwarning = lambda message, *_: print(
                f"fuzzyterrain: warning: {message}", file=sys.stderr
            )
            code: int = args.run(args)
    except UsageError as exc:
        print(f"fuzzyterrain: error: {exc}", file=sys.stderr)
        return 2
    except (FuzzyTerrainError, OSError, ValueError) as exc:
        if args.debug:
            raise
        print(f"fuzzyterrain: error: {exc}", file=sys.stderr)
        return 1
    except MemoryError as exc:
        if args.debug:
            raise
        detail = f" ({exc})" if str(exc) else ""
        print(
            f"fuzzyterrain: error: out of memory{detail}; the input or options ask for too much",
            file=sys.stderr,
        )
        return 1
    except KeyboardInterrupt:
        print("fuzzyterrain: interrupted", file=sys.stderr)
        return 130
    return code


if __name__ == "__main__":
    sys.exit(main())
