"""The raw angular resolution of a point cloud, inferred from its directions.

Organized clouds: the median angle steps between grid neighbours; unorganized clouds: the
equal-density spacing of their k nearest directions (:func:`estimate_resolution_rad`).
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.subsample._directions import directions, wrap

__all__ = ["KNN_NEIGHBOURS", "estimate_resolution_rad"]

logger = logging.getLogger(__name__)

KNN_NEIGHBOURS = 16
"""Neighbours used to estimate the angular spacing of an unorganized cloud."""
_KNN_QUERIES = 20_000


def _median_steps(
    lat: NDArray[np.float64], lon: NDArray[np.float64], axis: int
) -> tuple[float, float] | None:
    """Median |Δλ| and |Δℓ| between valid neighbours along one grid axis (None if no pair)."""
    n = lat.shape[axis]
    if n < 2:
        return None
    later = (slice(1, None), slice(None)) if axis == 0 else (slice(None), slice(1, None))
    earlier = (slice(None, -1), slice(None)) if axis == 0 else (slice(None), slice(None, -1))
    a, b = lat[later], lat[earlier]
    la, lb = lon[later], lon[earlier]
    ok = np.isfinite(a) & np.isfinite(b)
    dlat = np.abs(a - b)[ok]
    dlon = np.abs(wrap(la - lb))[ok]
    moved = dlat + dlon * np.cos(a[ok]) > 1e-12
    if not moved.any():
        return None
    return float(np.median(dlat[moved])), float(np.median(dlon[moved]))


def _knn_spacing(lat: NDArray[np.float64], lon: NDArray[np.float64], source: str) -> float:
    """Square-grid spacing with the local solid angle per point of an unorganized cloud."""
    from scipy.spatial import cKDTree

    k = KNN_NEIGHBOURS
    if lat.size <= k:
        msg = (
            f"{source}: cannot estimate the angular resolution from {lat.size} points (need more "
            f"than {k}); give the resolution (resolution_rad)."
        )
        raise ValueError(msg)
    cl = np.cos(lat)
    d = np.stack([cl * np.cos(lon), cl * np.sin(lon), np.sin(lat)], axis=1)
    tree = cKDTree(d)
    step = max(1, lat.size // _KNN_QUERIES)
    chord, _ = tree.query(d[::step], k=k + 1)
    theta = 2.0 * np.arcsin(np.clip(chord[:, k] / 2.0, 0.0, 1.0))
    theta = theta[theta > 0.0]
    if not theta.size:
        msg = f"{source}: all points share one direction; give the resolution (resolution_rad)."
        raise ValueError(msg)
    return float(np.median(np.sqrt(math.pi * theta**2 / (k - 1))))


def estimate_resolution_rad(cloud: PointCloud) -> tuple[float, float]:
    """Raw angular resolutions ``(along the 2D scan, of the extra rotation)`` of a cloud.

    Organized clouds: along each grid axis, the median latitude step ``|Δλ|`` and longitude step
    ``|Δℓ|`` between valid neighbours; the axis where longitude changes most relative to latitude
    is the extra rotation (its resolution: median ``|Δℓ|``), the other the 2D scan (median
    ``|Δλ|``). This is insensitive to staggered rows (multi-beam lidars whose beams have azimuth
    offsets). Unorganized clouds, or grids with a single row or column: the spacing of a square
    grid with the same local solid angle per point, ``median sqrt(π θk² / (k − 1))`` over the
    angular distance ``θk`` to the k-th nearest direction (``k = 16``, a k-d tree over up to 20,000
    query points), for both entries; anisotropic scanners should pass ``resolution_rad``.
    Exactly equal points of an unorganized cloud count once.

    Returns
    -------
    (float, float)
        Radians.
    """
    return _estimate(cloud, *directions(cloud))


def _estimate(
    cloud: PointCloud, index: NDArray[np.intp], lat: NDArray[np.float64], lon: NDArray[np.float64]
) -> tuple[float, float]:
    """:func:`estimate_resolution_rad` from directions already computed (flat index, latitude and
    longitude of :func:`fuzzyterrain.subsample._directions.directions`), which
    :func:`fuzzyterrain.subsample.cloud.spherical_subsample_cloud` reuses."""
    if cloud.grid_shape is not None:
        glat = np.full(cloud.n_points, np.nan)
        glon = np.full(cloud.n_points, np.nan)
        glat[index], glon[index] = lat, lon
        glat, glon = glat.reshape(cloud.grid_shape), glon.reshape(cloud.grid_shape)
        rows, cols = _median_steps(glat, glon, 0), _median_steps(glat, glon, 1)
        if rows is not None and cols is not None:
            # the grid axis whose steps turn most about the axis is the extra rotation
            turn = [(s[1] + 1e-12) / (s[0] + 1e-12) for s in (rows, cols)]
            scan, rotation = (cols, rows) if turn[0] > turn[1] else (rows, cols)
            res = (scan[0], rotation[1])
            if min(res) > 0.0:
                return res
        logger.info("%s: grid steps inconclusive, estimating resolution by k-NN.", cloud.source)
    spacing = _knn_spacing(lat, lon, cloud.source)
    return (spacing, spacing)
