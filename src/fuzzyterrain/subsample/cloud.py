"""Spherical sub-sampling of point clouds from any rotating scanner (paper eq. 1, generalised).

Each point's direction ``d`` from the scanner origin is expressed about the scanner's rotation axis
``a``: latitude ``λ = asin(d·a)`` (cos-factor ``sqrt(1 − (d·a)²)``) and longitude ``ℓ`` around
``a``. With ``Δθs = max(raw resolutions) / p`` the sphere is cut into bands of latitude ``Δθs``
wide centred on ``λ_b = b Δθs`` (``b`` integer; a point belongs to the nearest centre), and each
band into cells ``Δθs / |cos λ_b|`` of longitude long, so every cell spans about the same solid
angle. Each cell keeps the point nearest its centre (ties: the greater latitude, then the greater
longitude, then the lowest index). The work is O(N): dense cell ids, ``np.minimum.at`` and
``np.bincount``, no sort of the points (except when the cells outnumber the points many times
over, see :func:`spherical_subsample_cloud`); it depends on directions only, not on ranges.
Exactly equal points of an unorganized cloud count once (the first of them; found by one
``np.lexsort``, O(N log N)), so repeating points changes neither the inferred resolution nor the
selected coordinates.

Two layouts of the cells, chosen from the data:

- *Partial rotation* (the scan planes ``ℓ mod π`` leave a gap wider than ``2 Δθs``: a pitching or
  nodding 2D scanner). As in the range-image method, a scan line is continued over the pole: the
  longitude is kept within ``±90°`` of the centre of the scanned sector and the latitude runs over
  ``(−180°, 180°]`` (beams behind the pole have ``|λ| > 90°``). Band centres lie inside the
  latitude extent; in each band the cell centres are ``Δθs / |cos λ_b|`` apart and centred in the
  longitude extent (one cell at a pole), as the range-image method centres its targets in the
  pitch range. The extents are those of the points, or of the whole grid for an organized cloud
  whose angles are linear in its rows and columns (a range image).
  For a pitching 2D scanner (axis X) the latitude is the in-plane angle φ and the longitude the
  pitch ψ, so a range image written as an organized cloud gets the targets of
  :func:`fuzzyterrain.subsample.spherical.spherical_targets` and the same beams, except where a
  target lies exactly midway between two beams: the range-image method then picks one by
  floating-point rounding.
- *Full rotation* (spinning lidars, scanners turning 180° or more): each band is a ring of
  ``round(2π |cos λ_b| / Δθs)`` equal cells starting at ``ℓ = −180°``.

Organized clouds follow the range-image method's rule that a target whose nearest beam has no
return gives no point: a cell's winner more than half a raw step from the centre (in latitude or
in longitude) is dropped when a grid neighbour of it has no return or lies off the grid, since that
beam would have been nearer. Unorganized clouds keep any non-empty cell.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import real
from fuzzyterrain.scan.cloud import RESOLUTION_RAD, PointCloud
from fuzzyterrain.scan.origin import check_origin
from fuzzyterrain.subsample.result import Subsample

__all__ = [
    "KNN_NEIGHBOURS",
    "MIN_CELL_RAD",
    "estimate_resolution_rad",
    "spherical_subsample_cloud",
]

MIN_CELL_RAD = 1e-6
"""Finest sub-sampling cell accepted, radians (0.2″; the finest laser scanners step ≈ 9e-6 rad)."""

logger = logging.getLogger(__name__)

KNN_NEIGHBOURS = 16
"""Neighbours used to estimate the angular spacing of an unorganized cloud."""
_KNN_QUERIES = 20_000
_DENSE_CELLS_PER_POINT = 8
_GAP_BINS_PER_STEP = 4  # scan-plane histogram bins per Δθs (detection of a partial rotation)
_MAX_GAP_BINS = 1 << 16
_TIE_SHIFT = 1e-9  # of Δθs: cell centres are moved by this toward +λ, +ℓ to break ties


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


def _directions(
    cloud: PointCloud,
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64]]:
    """Flat index, latitude and longitude (radians) of every point with a direction; of an
    unorganized cloud's exactly equal points only the first counts."""
    check_origin(cloud)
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


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles in ``[−π, π)``."""
    return np.asarray((angle + math.pi) % (2.0 * math.pi) - math.pi)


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
    Exactly equal points of an unorganized cloud count once.

    Returns
    -------
    (float, float)
        Radians.
    """
    return _estimate(cloud, *_directions(cloud))


def _estimate(
    cloud: PointCloud, index: NDArray[np.intp], lat: NDArray[np.float64], lon: NDArray[np.float64]
) -> tuple[float, float]:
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


def _sector_centre(lon: NDArray[np.float64], delta: float) -> float | None:
    """Longitude at the centre of the scanned sector of a partial rotation, or None.

    The scan plane of a direction is ``ℓ mod π``. If the planes of all points leave a gap wider
    than ``2 Δθs`` (histogram of ``Δθs / 4`` bins, O(N + bins)), the scanner turned less than
    180°: return the centre of the occupied arc, on the side of the axis holding most points.
    """
    n_bins = int(min(max(64, math.ceil(_GAP_BINS_PER_STEP * math.pi / delta)), _MAX_GAP_BINS))
    width = math.pi / n_bins
    plane = np.minimum((np.mod(lon, math.pi) / width).astype(np.intp), n_bins - 1)
    occupied = np.flatnonzero(np.bincount(plane, minlength=n_bins))
    gaps = np.diff(np.append(occupied, occupied[0] + n_bins)) - 1
    widest = int(np.argmax(gaps))
    if gaps[widest] * width <= 2.0 * delta:
        return None
    start = occupied[(widest + 1) % occupied.size]
    stop = occupied[widest] + 1 + (n_bins if occupied[widest] < start else 0)
    centre = 0.5 * (start + stop) * width
    front = np.count_nonzero(np.abs(_wrap(lon - centre)) < 0.5 * math.pi)
    return float(centre if 2 * front >= lon.size else centre - math.pi)


def _unfold(
    lat: NDArray[np.float64], lon: NDArray[np.float64], centre: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Latitude continued over the pole, ``(−π, π]``, and longitude from ``centre``,
    ``[−π/2, π/2)``: beams more than 90° of longitude from the centre are behind the pole."""
    rel = _wrap(lon - centre)
    behind = np.abs(rel) >= 0.5 * math.pi
    rel = np.where(behind, _wrap(rel + math.pi), rel)
    rel = np.minimum(rel, np.nextafter(0.5 * math.pi, 0.0))  # [−π/2, π/2) after rounding
    lat = np.where(behind, np.where(lat >= 0.0, math.pi - lat, -math.pi - lat), lat)
    return lat, rel


def _sector_extent(
    cloud: PointCloud,
    index: NDArray[np.intp],
    lat: NDArray[np.float64],
    lon: NDArray[np.float64],
    res: tuple[float, float],
) -> tuple[float, float, float, float]:
    """Latitude and longitude extent ``(lat_lo, lat_hi, lon_lo, lon_hi)`` of a partial rotation.

    That of the points; for an organized cloud whose angles are linear in the row and column
    (within a quarter of a raw step: a range image), that of the whole grid, so no-return rows
    and columns at its edges count as in the range-image method. Least squares, O(N).
    """
    lo = [float(lat.min()), float(lon.min())]
    hi = [float(lat.max()), float(lon.max())]
    if cloud.grid_shape is None or index.size < 3:
        return lo[0], hi[0], lo[1], hi[1]
    n_rows, n_cols = cloud.grid_shape
    has = np.zeros(cloud.n_points, dtype=bool)
    has[index] = True
    has = has.reshape(cloud.grid_shape)
    if has[0].any() and has[-1].any() and has[:, 0].any() and has[:, -1].any():
        return lo[0], hi[0], lo[1], hi[1]  # the points reach every edge of the grid
    rows = index // n_cols
    r = rows - 0.5 * n_rows  # centred: a well-conditioned 3 x 3 system
    c = index - rows * n_cols - 0.5 * n_cols
    gram = np.array(
        [
            [index.size, r.sum(), c.sum()],
            [r.sum(), r @ r, r @ c],
            [c.sum(), r @ c, c @ c],
        ]
    )
    if np.linalg.cond(gram) > 1e12:  # a single row or column
        return lo[0], hi[0], lo[1], hi[1]
    corner_r = np.array([-0.5 * n_rows, 0.5 * n_rows - 1.0])
    corner_c = np.array([-0.5 * n_cols, 0.5 * n_cols - 1.0])
    for i, angle in enumerate((lat, lon)):
        a0, ar, ac = np.linalg.solve(gram, [angle.sum(), r @ angle, c @ angle])
        resid = ar * r
        resid += ac * c
        resid += a0 - angle
        if np.abs(resid).max() > 0.25 * min(res):
            return lo[0], hi[0], lo[1], hi[1]
        fitted = a0 + ar * corner_r[:, None] + ac * corner_c[None, :]
        lo[i], hi[i] = min(lo[i], float(fitted.min())), max(hi[i], float(fitted.max()))
    return lo[0], hi[0], lo[1], hi[1]


def _sector_cells(
    lat: NDArray[np.float64],
    lon: NDArray[np.float64],
    delta: float,
    extent: tuple[float, float, float, float],
) -> tuple[NDArray[np.intp], int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Cells of a partial rotation: band centres inside the latitude extent (the range-image
    method's bands lie in its field), in band ``b`` targets ``Δθs / |cos λ_b|`` apart, centred in
    the longitude extent (one target at a pole).

    Returns each point's cell id, the number of cells, the point's latitude and longitude offsets
    from its cell centre and the cell's cos-factor.
    """
    lat_lo, lat_hi, lo, hi = extent
    k0, k1 = math.ceil(lat_lo / delta - 1e-9), math.floor(lat_hi / delta + 1e-9)
    if k0 > k1:  # no centre inside: one band
        k0 = k1 = math.floor(0.5 * (lat_lo + lat_hi) / delta + 0.5)
    band = np.clip(np.floor(lat / delta + 0.5).astype(np.intp), k0, k1) - k0
    centre = np.arange(k0, k1 + 1) * delta
    cos_c = np.sqrt(np.maximum(0.0, 1.0 - np.sin(centre) ** 2))  # as spherical_targets has it
    pole = cos_c <= 1e-12
    step = delta / np.where(pole, 1.0, cos_c)
    span = hi - lo
    count = np.where(pole, 0, np.floor(span / step + 1e-9).astype(np.intp)) + 1
    first = lo + 0.5 * (span - (count - 1) * step)
    t = np.floor((lon - first[band]) / step[band] + 0.5)
    t = np.clip(t, 0, count[band] - 1).astype(np.intp)
    start = np.concatenate([[0], np.cumsum(count)])
    dlon = lon - (first[band] + t * step[band])
    return start[band] + t, int(start[-1]), lat - centre[band], dlon, cos_c[band]


def _ring_cells(
    lat: NDArray[np.float64], lon: NDArray[np.float64], delta: float
) -> tuple[NDArray[np.intp], int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Cells of a full rotation (rings of equal cells); same returns as :func:`_sector_cells`."""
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
    start = np.concatenate([[0], np.cumsum(cells)])
    dlon = _wrap(lon - (-math.pi + (col + 0.5) * length[band]))
    return start[band] + col, int(start[-1]), lat - lat_c[band], dlon, np.cos(lat_c[band])


def _next_to_no_return(grid_shape: tuple[int, int], valid: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """``(rows * cols,)`` bool: a 4-connected grid neighbour has no return or is off the grid."""
    hole = ~valid.reshape(grid_shape)
    near = np.ones(grid_shape, dtype=bool)
    near[1:-1, 1:-1] = False
    near[1:, :] |= hole[:-1, :]
    near[:-1, :] |= hole[1:, :]
    near[:, 1:] |= hole[:, :-1]
    near[:, :-1] |= hole[:, 1:]
    return near.reshape(-1)


def spherical_subsample_cloud(
    cloud: PointCloud, p: float, *, resolution_rad: ArrayLike | None = None
) -> Subsample:
    """Keep one point per equal-solid-angle cell of directions around the scanner.

    Parameters
    ----------
    cloud : PointCloud
        Points, scanner origin and rotation axis in the map frame.
    p : float
        Equalisation factor, ``0 < p <= 1``: ``Δθs = max(resolution) / p``.
    resolution_rad : (2,) array_like of float, optional
        Raw angular resolutions ``(along the 2D scan, of the extra rotation)``, radians; default
        ``cloud.resolution_rad``, else :func:`estimate_resolution_rad`.

    Returns
    -------
    Subsample
        ``index`` (ascending) into the cloud's rows (row-major for organized clouds),
        ``source_shape`` the cloud's ``grid_shape`` or ``(n_points,)``, ``method`` "spherical".

    Raises
    ------
    TypeError
        If ``p`` is not a real number or ``resolution_rad`` not a sequence of numbers.
    ValueError
        If ``p`` is outside ``(0, 1]`` or ``resolution_rad`` is not two angles in ``(0, pi]``.
    ScanFormatError
        If the scanner origin lies too far from the points to resolve their directions
        (:func:`fuzzyterrain.scan.origin.check_origin`).
    """
    p = real("p (equalisation factor)", p, lo=0.0, hi=1.0, lo_open=True)
    if not isinstance(cloud, PointCloud):
        msg = f"cloud must be a PointCloud, got {type(cloud).__name__}."
        raise TypeError(msg)
    index, lat, lon = _directions(cloud)
    if resolution_rad is not None:
        res = RESOLUTION_RAD.check("resolution_rad", resolution_rad)
    elif cloud.resolution_rad is not None:
        res = cloud.resolution_rad
    else:
        res = _estimate(cloud, index, lat, lon)
    shape = cloud.grid_shape if cloud.grid_shape is not None else (cloud.n_points,)
    if not index.size:  # every point at the scanner origin: no direction
        return Subsample(np.zeros(0, np.intp), shape, np.zeros((0, 3)), "spherical")
    delta = min(max(res) / p, math.pi)
    if delta < MIN_CELL_RAD:
        msg = (
            f"{cloud.source}: the sub-sampling cells max(resolution_rad) / p = {delta:.3g} rad are "
            f"finer than {MIN_CELL_RAD:g} rad, which no scanner resolves (resolution_rad {res}, "
            f"p {p:g}); give the scanner's real angular resolution."
        )
        raise ValueError(msg)
    sector = _sector_centre(lon, delta)
    if sector is None:
        cell, n_cells, dlat, dlon, cos_c = _ring_cells(lat, lon, delta)
    else:
        lat, lon = _unfold(lat, lon, sector)
        extent = _sector_extent(cloud, index, lat, lon, res)
        cell, n_cells, dlat, dlon, cos_c = _sector_cells(lat, lon, delta, extent)
    if n_cells > _DENSE_CELLS_PER_POINT * max(cell.size, 1) + (1 << 20):
        # Far more cells than points (a resolution much finer than the points' spacing): number
        # the occupied cells by sorting rather than allocating a table of mostly empty cells.
        used, cell = np.unique(cell, return_inverse=True)
        n_cells = used.size
    # ties (a centre midway between two beams) go to the greater latitude and longitude, as the
    # range-image method's index rounding does
    dlat -= _TIE_SHIFT * delta
    dlon -= _TIE_SHIFT * delta
    dist = dlat**2 + (cos_c * dlon) ** 2
    best = np.full(n_cells, np.inf)
    np.minimum.at(best, cell, dist)
    winner = dist == best[cell]
    first = np.full(n_cells, cell.size, dtype=np.intp)
    np.minimum.at(first, cell[winner], np.flatnonzero(winner))
    keep = np.zeros(cell.size, dtype=bool)
    keep[first[first < cell.size]] = True
    if cloud.grid_shape is not None:  # a target whose nearest beam has no return stays empty
        far = (np.abs(dlat) > 0.5 * res[0]) | (np.abs(dlon) > 0.5 * res[1])
        has_direction = np.zeros(cloud.n_points, dtype=bool)
        has_direction[index] = True
        keep &= ~(far & _next_to_no_return(cloud.grid_shape, has_direction)[index])
    chosen = index[keep]
    logger.debug(
        "%s: Δθs = %.4g rad (%s), %d of %d points kept.",
        cloud.source,
        delta,
        "full rotation" if sector is None else "partial rotation",
        chosen.size,
        index.size,
    )
    return Subsample(
        index=chosen, source_shape=shape, points_m=cloud.xyz_m[chosen], method="spherical"
    )
