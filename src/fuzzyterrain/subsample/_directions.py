"""Directions of a cloud's points about the scanner's rotation axis (latitude, longitude).

Shared by the resolution inference (:mod:`fuzzyterrain.subsample.resolution`) and the spherical
sub-sampling of clouds (:mod:`fuzzyterrain.subsample.cloud`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.scan.cloud import PointCloud, checked_cloud
from fuzzyterrain.scan.origin import check_origin

__all__ = ["directions", "wrap"]


def _basis(axis: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors completing ``axis`` to a right-handed frame (e1 from the least aligned
    coordinate axis: Y for axis X, X for axis Z)."""
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(axis)))] = 1.0
    e1 = helper - float(helper @ axis) * axis
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _first_copies(xyz: NDArray[np.float64]) -> NDArray[np.bool_]:
    """``(n,)`` bool: True at the first row of each set of exactly equal rows (O(N log N))."""
    order = np.lexsort(xyz.T[::-1])  # stable: equal rows keep their order
    rows = xyz[order]
    first = np.ones(xyz.shape[0], dtype=bool)
    first[order[1:]] = np.any(rows[1:] != rows[:-1], axis=1)
    return first


def directions(
    cloud: PointCloud,
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64]]:
    """Flat index, latitude and longitude (radians) of every point with a direction; of an
    unorganized cloud's exactly equal points only the first counts."""
    check_origin(checked_cloud(cloud))
    vec = cloud.xyz_m - cloud.origin_m
    norm = np.linalg.norm(vec, axis=1)
    with np.errstate(invalid="ignore"):
        ok = norm > 0.0
    if cloud.grid_shape is None:
        ok &= _first_copies(cloud.xyz_m)
    index = np.flatnonzero(ok)
    d = vec[index] / norm[index, None]
    e1, e2 = _basis(cloud.rotation_axis)
    c1, c2 = d @ e1, d @ e2
    lat = np.arctan2(d @ cloud.rotation_axis, np.hypot(c1, c2))  # accurate at the poles too
    lon = np.arctan2(c2, c1)
    return index, lat, lon


def wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles in ``[−π, π)``."""
    return np.asarray((angle + math.pi) % (2.0 * math.pi) - math.pi)
