"""Spherical sub-sampling of point clouds from any rotating scanner (paper eq. 1, generalised).

Each point's direction ``d`` from the scanner origin is expressed about the scanner's rotation axis
``a``: latitude ``λ = asin(d·a)`` (cos-factor ``sqrt(1 − (d·a)²)``) and longitude ``ℓ`` around
``a``. With ``Δθs = max(raw resolutions) / p`` the sphere is cut into bands of latitude ``Δθs``
wide, centred on ``λ = k Δθs`` as in the range-image method, and each band into
``round(2π cos λc / Δθs)`` equal cells, so a cell is about ``Δθs / cos λc`` of longitude long and
every cell spans about the same solid angle. Each non-empty cell keeps the point nearest its
centre (ties: the lowest index). The work is O(N): ``np.minimum.at`` over dense cell ids, no
sort; it depends on directions only, not on ranges.

Organized clouds follow the range-image method's rule that a target whose nearest beam has no
return gives no point: a cell whose nearest point is farther from its centre than half the raw
grid's diagonal stays empty. Unorganized clouds keep any non-empty cell.

For a pitching 2D scanner (axis X) the latitude is the in-plane angle φ and the longitude the
pitch ψ, which is the range-image method of :mod:`fuzzyterrain.subsample.spherical`.
"""

from __future__ import annotations

import logging
import math
import numbers

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.subsample.result import Subsample

__all__ = ["KNN_NEIGHBOURS", "estimate_resolution_rad", "spherical_subsample_cloud"]

logger = logging.getLogger(__name__)

KNN_NEIGHBOURS = 16
"""Neighbours used to estimate the angular spacing of an unorganized cloud."""
_KNN_QUERIES = 20_000
_DENSE_CELLS_PER_POINT = 8


def _basis(axis: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors completing ``axis`` to a right-handed frame (e1 from the least aligned
    coordinate axis: Y for axis X, X for axis Z)."""
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(axis)))] = 1.0
    e1 = helper - float(helper @ axis) * axis
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _directions(
    cloud: PointCloud,
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64]]:
    """Flat index, latitude and longitude (radians) of every point with a direction."""
    vec = cloud.xyz_m - cloud.origin_m
    norm = np.linalg.norm(vec, axis=1)
    with np.errstate(invalid="ignore"):
        ok = norm > 0.0
    index = np.flatnonzero(ok)
    d = vec[index] / norm[index, None]
    e1, e2 = _basis(cloud.rotation_axis)
    lat = np.arcsin(np.clip(d @ cloud.rotation_axis, -1.0, 1.0))
    lon = np.arctan2(d @ e2, d @ e1)
    return index, lat, lon


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray((angle + math.pi) % (2.0 * math.pi) - math.pi)


def _median_steps(
    lat: NDArray[np.float64], lon: NDArray[np.float64], axis: int
) -> tuple[float, float] | None:
    """Median |Δλ| and |Δℓ| between valid neighbours along one grid axis (None if no pair)."""
    n = lat.shape[axis]
    if n < 2:
        return None
    a, b = np.take(lat, range(1, n), axis), np.take(lat, range(n - 1), axis)
    la, lb = np.take(lon, range(1, n), axis), np.take(lon, range(n - 1), axis)
    ok = np.isfinite(a) & np.isfinite(b)
    dlat = np.abs(a - b)[ok]
    dlon = np.abs(_wrap(la - lb))[ok]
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
            f"than {k}); pass resolution_rad."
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
        msg = f"{source}: all points share one direction; pass resolution_rad."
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

    Returns
    -------
    (float, float)
        Radians.
    """
    index, lat, lon = _directions(cloud)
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


def spherical_subsample_cloud(
    cloud: PointCloud, p: float, *, resolution_rad: tuple[float, float] | None = None
) -> Subsample:
    """Keep one point per equal-solid-angle cell of directions around the scanner.

    Parameters
    ----------
    cloud : PointCloud
        Points, scanner origin and rotation axis in the map frame.
    p : float
        Equalisation factor, ``0 < p <= 1``: ``Δθs = max(resolution) / p``.
    resolution_rad : (float, float), optional
        Raw angular resolutions; default ``cloud.resolution_rad``, else
        :func:`estimate_resolution_rad`.

    Returns
    -------
    Subsample
        ``index`` (ascending) into the cloud's rows (row-major for organized clouds),
        ``source_shape`` the cloud's ``grid_shape`` or ``(n_points,)``, ``method`` "spherical".

    Raises
    ------
    TypeError
        If ``p`` is not a real number.
    ValueError
        If ``p`` is outside ``(0, 1]`` or a resolution is not positive.
    """
    if isinstance(p, bool) or not isinstance(p, numbers.Real):
        msg = f"p (equalisation factor) must be a number in (0, 1], got {p!r}."
        raise TypeError(msg)
    if not (math.isfinite(p) and 0.0 < p <= 1.0):
        msg = f"p (equalisation factor) must be in (0, 1], got {p!r}."
        raise ValueError(msg)
    given = resolution_rad or cloud.resolution_rad or estimate_resolution_rad(cloud)
    res = tuple(float(r) for r in np.asarray(given, dtype=np.float64).reshape(-1))
    if len(res) != 2 or not all(math.isfinite(r) and r > 0.0 for r in res):
        msg = f"resolution_rad must be two positive angles in radians, got {given!r}."
        raise ValueError(msg)
    delta = min(max(res) / float(p), math.pi)
    index, lat, lon = _directions(cloud)
    n_half = math.floor(math.pi / 2.0 / delta + 0.5)  # bands centred on λ = k Δθs, |k| <= n_half
    k = np.clip(np.floor(lat / delta + 0.5).astype(np.intp), -n_half, n_half)
    k0 = int(k.min())
    band = k - k0  # only the bands that hold points get cells
    centre = np.arange(k0, int(k.max()) + 1) * delta
    lo = np.maximum(centre - 0.5 * delta, -math.pi / 2.0)
    hi = np.minimum(centre + 0.5 * delta, math.pi / 2.0)
    lat_c = 0.5 * (lo + hi)
    cells = np.maximum(1, np.round(2.0 * math.pi * np.cos(lat_c) / delta)).astype(np.intp)
    length = 2.0 * math.pi / cells
    col = np.minimum(((lon + math.pi) / length[band]).astype(np.intp), cells[band] - 1)
    offset = np.concatenate([[0], np.cumsum(cells)])
    cell = offset[band] + col
    n_cells = int(offset[-1])
    if n_cells > _DENSE_CELLS_PER_POINT * max(cell.size, 1) + (1 << 20):
        used, cell = np.unique(cell, return_inverse=True)  # sparse: rare, very fine cells
        n_cells = used.size
    dlat = lat - lat_c[band]
    dlon = _wrap(lon - (-math.pi + (col + 0.5) * length[band])) * np.cos(lat_c[band])
    dist = dlat**2 + dlon**2
    best = np.full(n_cells, np.inf)
    np.minimum.at(best, cell, dist)
    winner = dist == best[cell]
    if cloud.grid_shape is not None:  # a target whose nearest beam has no return stays empty
        winner &= dist <= 0.25 * (res[0] ** 2 + res[1] ** 2)
    first = np.full(n_cells, cell.size, dtype=np.intp)
    np.minimum.at(first, cell[winner], np.flatnonzero(winner))
    keep = np.zeros(cell.size, dtype=bool)
    keep[first[first < cell.size]] = True
    chosen = index[keep]
    shape = cloud.grid_shape if cloud.grid_shape is not None else (cloud.n_points,)
    logger.debug(
        "%s: Δθs = %.4g rad, %d of %d points kept.", cloud.source, delta, chosen.size, index.size
    )
    return Subsample(
        index=chosen, source_shape=shape, points_m=cloud.xyz_m[chosen], method="spherical"
    )
