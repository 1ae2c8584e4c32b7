"""File suffixes of ROS bags, apart from the readers so that naming a file's kind loads none."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["BAG_SUFFIXES", "is_bag"]

BAG_SUFFIXES = (".bag", ".db3", ".mcap")
"""ROS 1 bag files and ROS 2 storage files (a ROS 2 bag directory is accepted too)."""


def is_bag(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is read as a ROS bag: a suffix of :data:`BAG_SUFFIXES` or a folder."""
    p = Path(path)
    return p.is_dir() or p.suffix.lower() in BAG_SUFFIXES
