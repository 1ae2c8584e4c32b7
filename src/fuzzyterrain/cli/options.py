"""Argument groups and value types shared by the subcommands (``map``, ``reproduce``).

Value types reject a bad number while the arguments are parsed (exit 2, before any file is read).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path

__all__ = ["MAX_RANGE_M", "add_filter_arguments", "add_pose_arguments", "real_type"]

MAX_RANGE_M = 1e6
"""Largest range limit accepted (equal to ``fuzzyterrain.scan.range_scan.MAX_RANGE_LIMIT_M``)."""


def real_type(
    lo: float | None = None, hi: float | None = None, *, lo_open: bool = False
) -> Callable[[str], float]:
    """An argparse ``type``: a finite float in ``[lo, hi]`` (``(lo, hi]`` if ``lo_open``)."""
    if lo is not None and hi is not None:
        expected = f"in {'(' if lo_open else '['}{lo:g}, {hi:g}]"
    elif lo is not None:
        expected = f"{'>' if lo_open else '>='} {lo:g}"
    else:
        expected = "" if hi is None else f"<= {hi:g}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        ok = math.isfinite(value)
        if ok and lo is not None:
            ok = value > lo if lo_open else value >= lo
        if ok and hi is not None:
            ok = value <= hi
        if not ok:
            msg = f"expected a finite number{' ' + expected if expected else ''}, got {text!r}"
            raise argparse.ArgumentTypeError(msg)
        return value

    return parse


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
        type=real_type(0.0, MAX_RANGE_M),
        metavar="M",
        help="drop returns closer than this (robot self-hits; range images: default the "
        "file's limit, else 0.1)",
    )
    group.add_argument(
        "--max-height",
        type=real_type(),
        metavar="M",
        help="drop points higher than this above the map origin (ceilings, canopies)",
    )
