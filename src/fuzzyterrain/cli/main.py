"""``fuzzyterrain`` command line: argument parsing only; each subcommand calls the public API.

Subcommand modules are imported when the parser is built, but they import numpy, scipy and the
library itself only inside their command function, so ``fuzzyterrain --help`` stays fast. Each
command is a typed function with keyword parameters returning the exit code
(``map_command``, ``simulate_command``, ``reproduce_command``), which tests call in-process;
its module's ``run(args)`` adapts the parsed arguments to it.

SIGTERM and SIGHUP stop a run like Ctrl-C does: partial outputs are removed, one line goes to
stderr and the exit code is 128 + the signal number (143, 129); Ctrl-C exits with 130.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from types import FrameType

from fuzzyterrain.cli.version import VersionAction
from fuzzyterrain.cli.vocabulary import in_cli_terms, option_table

__all__ = ["main"]

#: subcommand name -> module defining ``add_parser(subparsers)`` and ``run(args) -> int``
#: (the adapter from the parsed arguments to its typed command function).
SUBCOMMANDS = {
    "map": "fuzzyterrain.cli.map_cmd",
    "simulate": "fuzzyterrain.cli.simulate_cmd",
    "reproduce": "fuzzyterrain.cli.reproduce_cmd",
}


_STOP_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name)
)


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived; raised like ``KeyboardInterrupt`` so that cleanup code runs."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _stop(signum: int, frame: FrameType | None) -> None:
    for sig in _STOP_SIGNALS:  # a second signal must not interrupt the cleanup
        signal.signal(sig, signal.SIG_IGN)
    raise Terminated(signum)


@contextmanager
def _stop_signals_raise() -> Iterator[None]:
    """Turn SIGTERM/SIGHUP into :class:`Terminated` (not where they are ignored, as by nohup)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.getsignal(sig) for sig in _STOP_SIGNALS}
    for sig, handler in previous.items():
        if handler is not signal.SIG_IGN:
            signal.signal(sig, _stop)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, signal.SIG_DFL if handler is None else handler)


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
    parser.add_argument("--version", action=VersionAction)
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


class _Formatter(logging.Formatter):
    """Info as is; warnings and errors as one ``fuzzyterrain: warning: ...`` line."""

    def format(self, record: logging.LogRecord) -> str:
        text = super().format(record)
        if record.levelno < logging.WARNING:
            return text
        return f"fuzzyterrain: {record.levelname.lower()}: {' '.join(text.split())}"


def _warning_printer(table: dict[str, argparse.Action]) -> Callable[..., None]:
    """A ``warnings.showwarning`` that prints one ``fuzzyterrain: warning: ...`` line in the
    CLI's terms (:func:`~fuzzyterrain.cli.vocabulary.in_cli_terms`)."""

    def show(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: object = None,
        line: str | None = None,
    ) -> None:
        text = in_cli_terms(" ".join(str(message).split()), table)
        print(f"fuzzyterrain: warning: {text}", file=sys.stderr)

    return show


@contextlib.contextmanager
def _console(*, quiet: bool, debug: bool, table: dict[str, argparse.Action]) -> Iterator[None]:
    """Log records and Python warnings to stderr for one run, then restore the previous state.

    ``quiet`` keeps errors only (no info, no warnings); ``debug`` leaves Python warnings in their
    standard form (with file and line); else they name the options of ``table``.
    """
    root = logging.getLogger()
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_Formatter("%(message)s"))
    handler.setLevel(logging.ERROR if quiet else logging.INFO)
    old_level = root.level
    root.addHandler(handler)
    root.setLevel(min(old_level or logging.WARNING, handler.level))
    try:
        with warnings.catch_warnings():
            if quiet:
                warnings.simplefilter("ignore")
            else:  # the package's own warnings are shown, never raised (even under -W error)
                from fuzzyterrain.errors import FuzzyTerrainWarning

                warnings.simplefilter("default", FuzzyTerrainWarning)
                if not debug:
                    warnings.showwarning = _warning_printer(table)
            yield
    finally:
        root.removeHandler(handler)
        root.setLevel(old_level)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 1 error, 2 usage error, 128 + N signal N)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    table = option_table(sub.choices[args.command])
    with _console(quiet=args.quiet, debug=args.debug, table=table):
        return _run(args, table)


def _run(args: argparse.Namespace, table: dict[str, argparse.Action]) -> int:
    """Run the chosen subcommand; its errors become one line on stderr and the exit code."""
    from fuzzyterrain.cli.usage import UsageError
    from fuzzyterrain.errors import FuzzyTerrainError

    try:
        with _stop_signals_raise():
            code: int = args.run(args)
    except UsageError as exc:
        print(f"fuzzyterrain: error: {in_cli_terms(str(exc), table)}", file=sys.stderr)
        return 2
    except (FuzzyTerrainError, OSError, ValueError) as exc:
        if args.debug:
            raise
        print(f"fuzzyterrain: error: {in_cli_terms(str(exc), table)}", file=sys.stderr)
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
    except Terminated as exc:
        print(f"fuzzyterrain: stopped by {signal.Signals(exc.signum).name}", file=sys.stderr)
        return 128 + exc.signum
    return code


if __name__ == "__main__":
    sys.exit(main())
