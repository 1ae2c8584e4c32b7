"""Argument groups and value types shared by the subcommands (``map``, ``reproduce``).

Value types reject a bad number while the arguments are parsed (exit 2, before any file is read).
Messages spell the expected values as the command line does (``'none'``, not Python's ``None``:
``Constraint.describe(cli=True)``) and quote the value as it was typed.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

from fuzzyterrain._checks import field_option
from fuzzyterrain._constraints import Constraint, OneOf, Real

__all__ = [
    "MAX_RANGE_M",
    "add_config_options",
    "add_filter_arguments",
    "add_pose_arguments",
    "argument_type",
    "checked_option",
    "config_options",
    "file_path",
    "folder_path",
    "input_path",
    "typed",
]

MAX_RANGE_M = 1e6
"""Largest range limit accepted (equal to ``fuzzyterrain.scan.range_scan.MAX_RANGE_LIMIT_M``)."""


_SIMPLE = re.compile(r"[\w.+-]{1,32}", flags=re.ASCII)


def typed(value: object) -> str:
    """A command-line value as a message shows it: a simple word or number as it was typed
    (``0``, ``1e400``, ``nan``), any other text quoted (``' 0'``), a parsed value as its repr."""
    if isinstance(value, str):
        return value if _SIMPLE.fullmatch(value) else repr(value)
    return repr(value)


def argument_type(constraint: Constraint, *, check: bool = True) -> Callable[[str], Any]:
    """An argparse ``type`` reading a value of ``constraint`` (and checking it, if ``check``)."""

    def parse(text: str) -> Any:
        try:
            value = constraint.parse(text)
            return constraint.check("value", value) if check else value
        except (TypeError, ValueError):
            msg = f"expected {constraint.describe(cli=True)}, got {text!r}"
            raise argparse.ArgumentTypeError(msg) from None

    return parse


def folder_path(text: str) -> Path:
    """An argparse ``type`` for ``--out DIR``: a path that is not empty (``--out ""`` would name
    the current folder)."""
    return _named(text, "a folder name")


def file_path(text: str) -> Path:
    """An argparse ``type`` for ``--out FILE``: a path that is not empty."""
    return _named(text, "a file name")


def input_path(text: str) -> Path:
    """An argparse ``type`` for an input (a SCAN file or ROS 2 bag folder): not empty (``""`` would
    name the current folder)."""
    return _named(text, "a file or folder name")


def _named(text: str, what: str) -> Path:
    if not text.strip():
        msg = f"expected {what}, got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return Path(text)


def _readable(constraint: Constraint) -> Callable[[str], str]:
    """An argparse ``type`` that refuses text ``constraint`` cannot read and keeps the text as
    typed (read again, and checked, by :func:`checked_option`)."""
    read = argument_type(constraint, check=False)

    def parse(text: str) -> str:
        read(text)
        return text

    return parse


def checked_option(constraint: Constraint, flag: str, given: object) -> Any:
    """The value of option ``flag``, ``given`` as typed (a ``str``, read by ``constraint``) or
    already read, checked by ``constraint``; the error names ``flag``, says what the command
    line accepts and shows ``given`` as typed: ``--cell must be a finite number > 0, or 'none',
    got 0.``

    Raises
    ------
    ValueError, TypeError
        If ``given`` cannot be read or is outside ``constraint``.
    """
    try:
        value = constraint.parse(given) if isinstance(given, str) else given
        return constraint.check(flag, value)
    except (TypeError, ValueError) as exc:
        msg = f"{flag} must be {constraint.describe(cli=True)}, got {typed(given)}."
        raise (TypeError if isinstance(exc, TypeError) else ValueError)(msg) from None


def _shown(default: object) -> str:
    if default is None:
        return "none"
    return f"{default:g}" if isinstance(default, float) else str(default)


def add_config_options(group: argparse._ArgumentGroup, config: type) -> None:
    """One option per field of the dataclass ``config`` that declares a flag (``cli``): its
    help, the field's default and the value type come from the field; the value is stored under
    the field's name, which is absent when the option is not given. A ``config`` with
    ``PRESETS`` (names of its ``preset`` constructor) adds ``--preset NAME`` (stored as
    ``preset``, default the first name): the preset sets the defaults, options override them."""
    presets = getattr(config, "PRESETS", None)
    if presets is not None:
        group.add_argument(
            "--preset",
            choices=presets,
            default=presets[0],
            help="settings the other options start from (default "
            f"{presets[0]}; paper: the paper's least squares in its 10 m box)",
        )
    for f in fields(config):
        option = field_option(f)
        if option is None or option.cli is None:
            continue
        c = option.constraint
        group.add_argument(
            option.cli,
            dest=f.name,
            # OneOf: argparse checks the choices; the rest is checked by config_options
            type=argument_type(c, check=False) if isinstance(c, OneOf) else _readable(c),
            choices=c.choices if isinstance(c, OneOf) else None,
            default=argparse.SUPPRESS,
            metavar=option.metavar,
            help=f"{option.help} (default {_shown(f.default)})",
        )


def config_options(args: argparse.Namespace, config: type) -> dict[str, Any]:
    """The options of :func:`add_config_options` that were given, each checked by its field's
    constraint under its flag's name (:func:`checked_option`: ``ValueError``/``TypeError``), as
    ``{field: value}``."""
    given: dict[str, Any] = {}
    for f in fields(config):
        option = field_option(f)
        if option is None or option.cli is None or not hasattr(args, f.name):
            continue
        given[f.name] = checked_option(option.constraint, option.cli, getattr(args, f.name))
    return given


def add_pose_arguments(group: argparse._ArgumentGroup) -> None:
    """``--transform FILE`` and ``--frame paper|rep103`` (the input's pose in the robot frame)."""
    group.add_argument(
        "--transform",
        type=file_path,
        metavar="FILE",
        help="4x4 text matrix from the input's frame to the robot frame (default: none; the map "
        "keeps the input's axes, turned by --frame, centred at the scanner)",
    )
    group.add_argument(
        "--frame",
        choices=("paper", "rep103"),
        help="robot frame convention: paper (X right, Y forward) or rep103 (x forward, "
        "y left); default rep103 for ROS bags, paper for other files",
    )


def add_filter_arguments(group: argparse._ArgumentGroup) -> None:
    """``--min-range M`` and ``--max-height M``."""
    group.add_argument(
        "--min-range",
        type=argument_type(Real(lo=0.0, hi=MAX_RANGE_M)),
        metavar="M",
        help="drop returns closer than this, metres (robot self-hits); default: range images "
        "the file's limit, else 0.1; point clouds and bags none (all kept)",
    )
    group.add_argument(
        "--max-height",
        type=argument_type(Real()),
        metavar="M",
        help="drop points higher than this above the map origin, metres (ceilings, canopies; "
        "default: none, all kept)",
    )
