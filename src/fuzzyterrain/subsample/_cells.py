"""The cells of the spherical sub-sampling of clouds: their two layouts, chosen from the data.

A *partial rotation* (:func:`sector_centre` finds a gap in the scan planes) is unfolded over the
pole (:func:`unfold`) and cut into bands and longitude targets centred in its extent
(:func:`sector_extent`, :func:`sector_cells`); a *full rotation* into rings of equal cells
(:func:`ring_cells`). See :mod:`fuzzyterrain.subsample.cloud` for the method.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.subsample._directions import wrap

__all__ = [
    "next_to_no_return",
    "ring_cells",
    "sector_cells",
    "sector_centre",
    "sector_extent",
    "unfold",
]

_GAP_BINS_PER_STEP = 4  # scan-plane histogram bins per Δθs (detection of a partial rotation)
_MAX_GAP_BINS = 1 << 16


def sector_centre(lon: NDArray[np.float64], delta: float) -> float | None:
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
    front = np.count_nonzero(np.abs(wrap(lon - centre)) < 0.5 * math.pi)
    return float(centre if 2 * front >= lon.size else centre - math.pi)


def unfold(
    lat: NDArray[np.float64], lon: NDArray[np.float64], centre: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Latitude continued over the pole, ``(−π, π]``, and longitude from ``centre``,
    ``[−π/2, π/2)``: beams more than 90° of longitude from the centre are behind the pole."""
    rel = wrap(lon - centre)
    behind = np.abs(rel) >= 0.5 * math.pi
    rel = np.where(behind, wrap(rel + math.pi), rel)
    rel = np.minimum(rel, np.nextafter(0.5 * math.pi, 0.0))  # [−π/2, π/2) after rounding
    lat = np.where(behind, np.where(lat >= 0.0, math.pi - lat, -math.pi - lat), lat)
    return lat, rel


def sector_extent(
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


def sector_cells(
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


def ring_cells(
    lat: NDArray[np.float64], lon: NDArray[np.float64], delta: float
) -> tuple[NDArray[np.intp], int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Cells of a full rotation (rings of equal cells); same returns as :func:`sector_cells`."""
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
    dlon = wrap(lon - (-math.pi + (col + 0.5) * length[band]))
    return start[band] + col, int(start[-1]), lat - lat_c[band], dlon, np.cos(lat_c[band])


def next_to_no_return(grid_shape: tuple[int, int], valid: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """``(rows * cols,)`` bool: a 4-connected grid neighbour has no return or is off the grid."""
    hole = ~valid.reshape(grid_shape)
    near = np.ones(grid_shape, dtype=bool)
    near[1:-1, 1:-1] = False
    near[1:, :] |= hole[:-1, :]
    near[:-1, :] |= hole[1:, :]
    near[:, 1:] |= hole[:, :-1]
    near[:, :-1] |= hole[:, 1:]
    return near.reshape(-1)
