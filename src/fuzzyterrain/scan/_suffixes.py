"""File suffixes of ROS bags, apart from the readers so that naming a file's kind loads none."""

from __future__ import annotations

__all__ = ["BAG_SUFFIXES"]

BAG_SUFFIXES = (".bag", ".db3", ".mcap")
"""ROS 1 bag files and ROS 2 storage files (a ROS 2 bag directory is accepted too)."""
