"""Argument groups shared by the subcommands that read scans (``map`` and ``reproduce``)."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_filter_arguments", "add_pose_arguments"]


def add_pose_arguments(group: argparse._ArgumentGroup, *, frame_default: str | None) -> None:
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
        default=frame_default,
        help="robot frame convention: paper (X right, Y forward) or rep103 (x forward, "
        "y left); default paper",
    )


def add_filter_arguments(group: argparse._ArgumentGroup) -> None:
    """``--min-range M`` and ``--max-height M``."""
    group.add_argument(
        "--min-range",
        type=float,
        metavar="M",
        help="drop returns closer than this (robot self-hits; range images: default the "
        "file's limit, else 0.1)",
    )
    group.add_argument(
        "--max-height",
        type=float,
        metavar="M",
        help="drop points higher than this above the map origin (ceilings, canopies)",
    )
