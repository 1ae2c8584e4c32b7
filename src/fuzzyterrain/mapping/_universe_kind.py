"""The kind of universe box (front, around, extent), chosen from statistics of the returns.

The rules are those of :mod:`fuzzyterrain.mapping.universe`; this module measures the returns
(:class:`UniverseStatistics`) and applies them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["KINDS", "Kind", "UniverseStatistics", "auto_kind", "statistics"]

Kind = Literal["front", "around", "extent"]
KINDS = ("auto", "front", "around", "extent")
"""Accepted values of ``kind`` (and of the CLI's ``--universe``)."""
AROUND_MIN_COVERAGE_DEG = 300.0
FRONT_MIN_AHEAD = 0.7
AIRBORNE_MAX_ELEVATION_DEG = -60.0
RANGE_QUANTILE = 0.8
_BIN_DEG = 5
_BIN_MIN_SHARE = 0.01  # of the mean count per bin


@dataclass(frozen=True, slots=True)
class UniverseStatistics:
    """What :func:`~fuzzyterrain.mapping.universe.choose_universe` measured (map frame, metres and
    degrees)."""

    n_points: int
    azimuth_coverage_deg: float
    """Azimuth covered by the returns about the vertical through the origin (5° bins)."""
    ahead_share: float
    """Share of the returns whose ``y`` exceeds the origin's."""
    median_elevation_deg: float
    """Median elevation angle of the returns seen from the origin (−90° = straight down)."""
    range_q80_m: float
    """80th percentile of the horizontal range from the origin."""
    origin_xy_distance_m: float
    """Distance of the origin's XY from the points' XY bounding box (0 inside)."""
    xy_diagonal_m: float
    """Diagonal of the points' XY bounding box."""
    bounds_m: tuple[float, ...]
    """``(x_min, x_max, y_min, y_max, z_min, z_max)`` of the points."""


def statistics(pts: NDArray[np.float64], origin: NDArray[np.float64]) -> UniverseStatistics:
    """What :func:`fuzzyterrain.mapping.universe.choose_universe` measures, O(n)."""
    d = pts - origin
    rh = np.hypot(d[:, 0], d[:, 1])
    az = np.degrees(np.arctan2(d[:, 0], d[:, 1]))  # 0 = +Y, 90 = +X
    n_bins = 360 // _BIN_DEG
    bins = np.floor((az + 180.0) / _BIN_DEG).astype(np.intp) % n_bins
    counts = np.bincount(bins, minlength=n_bins)
    covered = counts >= max(1.0, _BIN_MIN_SHARE * pts.shape[0] / n_bins)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    gap = np.maximum(np.maximum(lo[:2] - origin[:2], origin[:2] - hi[:2]), 0.0)
    slope = float(np.median(d[:, 2] / np.maximum(rh, 1e-12)))  # tan of the median elevation
    return UniverseStatistics(
        n_points=int(pts.shape[0]),
        azimuth_coverage_deg=float(np.count_nonzero(covered) * _BIN_DEG),
        ahead_share=float(np.count_nonzero(d[:, 1] > 0) / pts.shape[0]),
        median_elevation_deg=math.degrees(math.atan(slope)),
        range_q80_m=float(np.quantile(rh, RANGE_QUANTILE)),
        origin_xy_distance_m=math.hypot(*gap.tolist()),
        xy_diagonal_m=math.hypot(*(hi[:2] - lo[:2]).tolist()),
        bounds_m=tuple(np.stack([lo, hi], axis=1).ravel().tolist()),
    )


def auto_kind(s: UniverseStatistics) -> tuple[Kind, str]:
    """The kind the rules give, and why (one clause with the numbers)."""
    if s.origin_xy_distance_m > max(s.xy_diagonal_m, 1.0):
        return "extent", (
            f"the origin lies {s.origin_xy_distance_m:.4g} m from the points' XY bounding box, "
            f"farther than its diagonal ({s.xy_diagonal_m:.4g} m): a georeferenced cloud"
        )
    if s.median_elevation_deg < AIRBORNE_MAX_ELEVATION_DEG:
        return "extent", (
            f"the median return lies {-s.median_elevation_deg:.1f}° below the origin's horizon "
            f"(steeper than {-AIRBORNE_MAX_ELEVATION_DEG:g}°): an airborne-like cloud"
        )
    cover = f"the returns cover {s.azimuth_coverage_deg:g}° of azimuth"
    if s.azimuth_coverage_deg >= AROUND_MIN_COVERAGE_DEG:
        return "around", f"{cover} (>= {AROUND_MIN_COVERAGE_DEG:g}°): a 360° scanner"
    ahead = f"{s.ahead_share:.0%} lie ahead (+Y)"
    if s.ahead_share >= FRONT_MIN_AHEAD:
        return "front", (
            f"{cover} (< {AROUND_MIN_COVERAGE_DEG:g}°) and {ahead} (>= {FRONT_MIN_AHEAD:.0%}): a "
            "forward-looking scanner"
        )
    return "extent", (
        f"{cover} (< {AROUND_MIN_COVERAGE_DEG:g}°) but only {ahead} (< {FRONT_MIN_AHEAD:.0%}): "
        "a partial view away from +Y"
    )
