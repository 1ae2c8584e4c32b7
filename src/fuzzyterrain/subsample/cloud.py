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
from numpy.typing import ArrayLike

from fuzzyterrain._checks import real
from fuzzyterrain.scan.cloud import RESOLUTION_RAD, PointCloud
from fuzzyterrain.subsample._cells import (
    next_to_no_return,
    ring_cells,
    sector_cells,
    sector_centre,
    sector_extent,
    unfold,
)
from fuzzyterrain.subsample._directions import directions

# KNN_NEIGHBOURS and estimate_resolution_rad, documented here before resolution.py, stay importable
from fuzzyterrain.subsample.resolution import KNN_NEIGHBOURS as KNN_NEIGHBOURS
from fuzzyterrain.subsample.resolution import _estimate
from fuzzyterrain.subsample.resolution import estimate_resolution_rad as estimate_resolution_rad
from fuzzyterrain.subsample.result import Subsample

__all__ = ["MIN_CELL_RAD", "spherical_subsample_cloud"]

MIN_CELL_RAD = 1e-6
"""Finest sub-sampling cell accepted, radians (0.2″; the finest laser scanners step ≈ 9e-6 rad)."""

logger = logging.getLogger(__name__)

_DENSE_CELLS_PER_POINT = 8
_TIE_SHIFT = 1e-9  # of Δθs: cell centres are moved by this toward +λ, +ℓ to break ties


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
        ``cloud.resolution_rad``, else
        :func:`fuzzyterrain.subsample.resolution.estimate_resolution_rad`.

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
    index, lat, lon = directions(cloud)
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
    sector = sector_centre(lon, delta)
    if sector is None:
        cell, n_cells, dlat, dlon, cos_c = ring_cells(lat, lon, delta)
    else:
        lat, lon = unfold(lat, lon, sector)
        extent = sector_extent(cloud, index, lat, lon, res)
        cell, n_cells, dlat, dlon, cos_c = sector_cells(lat, lon, delta, extent)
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
        keep &= ~(far & next_to_no_return(cloud.grid_shape, has_direction)[index])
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
