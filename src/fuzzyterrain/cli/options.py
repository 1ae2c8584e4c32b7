"""Argument groups and value types shared by the subcommands (``map``, ``reproduce``).

Value types reject a bad number while the arguments are parsed (exit 2, before any file is read).
"""

from __future__ import annotations

import argparse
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
    "config_options",
]

MAX_RANGE_M = 1e6
"""Largest range limit accepted (equal to ``fuzzyterrain.scan.range_scan.MAX_RANGE_LIMIT_M``)."""


def argument_type(constraint: Constraint, *, check: bool = True) -> Callable[[str], Any]:
    """An argparse ``type`` reading a value of ``constraint`` (and checking it, if ``check``)."""

    def parse(text: str) -> Any:
        try:
            value = constraint.parse(text)
            return constraint.check("value", value) if check else value
        except (TypeError, ValueError):
            msg = f"expected {constraint.describe()}, got {text!r}"
            raise argparse.ArgumentTypeError(msg) from None

    return parse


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
            type=argument_type(c, check=False),  # checked with the config (usage errors)
            choices=c.choices if isinstance(c, OneOf) else None,
            default=argparse.SUPPRESS,
            metavar=option.metavar,
            help=f"{option.help} (default {_shown(f.default)})",
        )


def config_options(args: argparse.Namespace, config: type) -> dict[str, Any]:
    """The options of :func:`add_config_options` that were given, each checked by its field's
    constraint under its flag's name (``ValueError``/``TypeError``), as ``{field: value}``."""
    given: dict[str, Any] = {}
    for f in fields(config):
        option = field_option(f)
        if option is None or option.cli is None or not hasattr(args, f.name):
            continue
        given[f.name] = option.constraint.check(option.cli, getattr(args, f.name))
    return given


def add_pose_arguments(group: argparse._ArgumentGroup) -> None:
    """``--transform FILE`` and ``--frame paper|rep103`` (the input's pose in the robot frame)."""
    group.add_argument(
        "--transform",
        type=Path,
        metavar="FILE",
        help="4x4 text matrix from the input's frame to the robot frame",
    )
    group.add_argument(
        "--frame",
        choices=("paper", "rep103"),
        help="robot frame convention: paper (X right, Y forward) or rep103 (x forward, "
        "y left); default paper",
    )


def add_filter_arguments(group: argparse._ArgumentGroup) -> None:
    """``--min-range M`` and ``--max-height M``."""
    group.add_argument(
        "--min-range",
        type=argument_type(Real(lo=0.0, hi=MAX_RANGE_M)),
        metavar="M",
        help="drop returns closer than this (robot self-hits; range images: default the "
        "file's limit, else 0.1)",
    )
    group.add_argument(
        "--max-height",
        type=argument_type(Real()),
        metavar="M",
        help="drop points higher than this above the map origin (ceilings, canopies)",
    )
