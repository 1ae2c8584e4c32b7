"""Is a cloud's scanner origin usable? An error when directions from it cannot be resolved, a
warning when it lies far outside the data (typically a georeferenced cloud read without its
scanner position).

Both compare the distance ``d`` from ``origin_m`` to the axis-aligned bounding box of the finite
points (0 inside it) with the box's diagonal ``D``, taken as at least 1 m so that a single point
has a scale: ``d > D`` is suspicious, ``d > 1e6 D`` is refused (the points then span less than a
microradian as seen from the origin, and spherical sub-sampling would need more cells than
integers can count).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from fuzzyterrain.errors import InputWarning, ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud

__all__ = ["MAX_ORIGIN_DISTANCE_RATIO", "check_origin", "origin_distance_m"]

MAX_ORIGIN_DISTANCE_RATIO = 1e6
"""Largest accepted distance of the origin from the points' bounding box, in box diagonals."""
_MIN_SCALE_M = 1.0  # the diagonal used for a cloud smaller than this (a single point: 0)


def origin_distance_m(cloud: PointCloud) -> tuple[float, float]:
    """Distance of the scanner origin from the points' bounding box, and the box's diagonal.

    Parameters
    ----------
    cloud : PointCloud

    Returns
    -------
    distance_m, diagonal_m : float
        Metres; ``distance_m`` is 0 when the origin lies inside the box, ``inf`` if it is too
        large to compute.
    """
    pts = cloud.xyz_m[cloud.valid]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    with np.errstate(over="ignore"):
        gap = np.maximum(np.maximum(lo - cloud.origin_m, cloud.origin_m - hi), 0.0)
        size = hi - lo
    return math.hypot(*gap.tolist()), math.hypot(*size.tolist())


def check_origin(cloud: PointCloud, *, warn: bool = False) -> None:
    """Refuse an origin too far from the points to resolve their directions; optionally warn
    when it lies farther from them than their bounding box's diagonal.

    Parameters
    ----------
    cloud : PointCloud
    warn : bool
        Also issue an :class:`InputWarning` when the origin is farther from the bounding box than
        its diagonal (at least 1 m).

    Raises
    ------
    ScanFormatError
        If the origin lies more than :data:`MAX_ORIGIN_DISTANCE_RATIO` diagonals (at least 1 m
        each) from the bounding box.
    """
    dist, diag = origin_distance_m(cloud)
    scale = max(diag, _MIN_SCALE_M)
    origin = cloud.origin_m.tolist()
    if dist > MAX_ORIGIN_DISTANCE_RATIO * scale:
        msg = (
            f"{cloud.source}: the scanner origin (origin_m, PCD VIEWPOINT) must lie within "
            f"{MAX_ORIGIN_DISTANCE_RATIO:g} x max(diagonal, 1 m) = "
            f"{MAX_ORIGIN_DISTANCE_RATIO * scale:.3g} m of the points' bounding box (diagonal "
            f"{diag:.3g} m), got {origin}, {dist:.3g} m away."
        )
        raise ScanFormatError(msg)
    if warn and dist > scale:
        where = "in the file's coordinates" if not any(origin) else "about that origin"
        msg = (
            f"{cloud.source}: the scanner origin {origin} lies {dist:.3g} m from the points' "
            f"bounding box, farther than its diagonal ({diag:.3g} m), so it is no scanner "
            f"position: a map uses all points, on their extent, {where}. To sub-sample the scan "
            "as its scanner saw it, give the scanner position in the file's coordinates "
            "(origin_m)."
        )
        warnings.warn(msg, InputWarning, stacklevel=3)
