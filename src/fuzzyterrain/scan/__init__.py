"""Scans: range images of a pitching 2D rangefinder and their file formats."""

from fuzzyterrain.scan.npz import read_scan, scan_from_arrays, write_scan
from fuzzyterrain.scan.range_scan import (
    DEFAULT_MAX_RANGE_M,
    DEFAULT_MIN_RANGE_M,
    RangeScan,
    beam_points,
    points_in_box,
)

__all__ = [
    "DEFAULT_MAX_RANGE_M",
    "DEFAULT_MIN_RANGE_M",
    "RangeScan",
    "beam_points",
    "points_in_box",
    "read_scan",
    "scan_from_arrays",
    "write_scan",
]
