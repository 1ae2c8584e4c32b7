"""Grid-max sub-sampling: the highest point of each XY cell (the earlier method [23]).

The universe ``[x0, x1] × [y0, y1]`` is cut into square cells of side ``cell_m`` (the last row and
column are clipped to the universe, so every cell lies inside it) and the point with the largest
``z`` is kept in each cell that holds any. Ties in ``z`` go to the point with the smallest flat
index, so the result is deterministic. The cost is linear in the number of points (two unbuffered
``ufunc.at`` reductions, no sort of the points). Points outside the universe and rows that are not
finite (beams without return) are skipped.

This is also the preprocessing of the QSlim baseline (section 3.3 of the paper).
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import ArrayLike

from fuzzyterrain._checks import rectangle
from fuzzyterrain._constraints import Real
from fuzzyterrain.subsample.result import Subsample

__all__ = ["DEFAULT_BOUNDS_M", "MAX_GRID_CELLS", "grid_cell_counts", "grid_max_subsample"]

logger = logging.getLogger(__name__)

DEFAULT_BOUNDS_M: tuple[float, float, float, float] = (-10.0, 10.0, 0.0, 10.0)
"""The paper's universe ``(x_min, x_max, y_min, y_max)``: 20 m × 10 m ahead of the sensor."""

MAX_GRID_CELLS = 5e7
"""Most grid-max cells accepted (their top elevations alone take 400 MB)."""
_CELL = Real(lo=0.0, lo_open=True)
_CELL_ROUNDING = 1e-9  # a span within this fraction of a whole number of cells is that number


def grid_cell_counts(
    cell_m: float, bounds_m: tuple[float, float, float, float] = DEFAULT_BOUNDS_M
) -> tuple[int, int]:
    """Number of cells ``(n_x, n_y)`` of the grid over the universe.

    Parameters
    ----------
    cell_m : float
        Cell side, metres (> 0).
    bounds_m : (x_min, x_max, y_min, y_max)
        Universe, metres.

    Returns
    -------
    (int, int)
        ``ceil(span / cell_m)`` per axis, where a span within 1e-9 cells of a whole number counts
        as that number (so 20 m / 0.1 m gives 200, not 201).
    """
    cell = _CELL.check("cell_m", cell_m)
    x0, x1, y0, y1 = rectangle("bounds_m", bounds_m)
    counts: list[float] = []
    for span in (x1 - x0, y1 - y0):
        q = span / cell  # inf for a denormal cell
        whole = q - _CELL_ROUNDING * max(1.0, q)
        counts.append(max(1, math.ceil(whole)) if math.isfinite(q) else math.inf)
    n_x, n_y = counts
    n = n_x * n_y
    if n > MAX_GRID_CELLS:
        shown = f"{n:,}" if n < 1e12 else f"{float(n):.3g}"
        msg = (
            f"cell_m = {cell:g} m gives {shown} grid-max cells over the universe; at most "
            f"{MAX_GRID_CELLS:,.0f} are supported (use a larger value)."
        )
        raise ValueError(msg)
    return int(n_x), int(n_y)


def grid_max_subsample(
    points_m: ArrayLike,
    *,
    cell_m: float = 0.1,
    bounds_m: tuple[float, float, float, float] = DEFAULT_BOUNDS_M,
) -> Subsample:
    """Keep the highest point of every occupied XY grid cell of the universe.

    Parameters
    ----------
    points_m : (..., 3) array_like of float
        Points (x right, y forward, z up; metres): ``(n, 3)`` for an unorganised cloud or
        ``(n_psi, n_phi, 3)`` for an organised one. Non-finite rows are skipped.
    cell_m : float, default 0.1
        Cell side δ, metres.
    bounds_m : (x_min, x_max, y_min, y_max), default (-10, 10, 0, 10)
        Universe, metres; points outside the closed rectangle are skipped.

    Returns
    -------
    Subsample
        One point per occupied cell, ordered by cell (x-major: cell ``(i, j)`` before ``(i, j+1)``),
        ``method="grid-max"``; ``index`` is the flat index into ``points_m.shape[:-1]``.

    Raises
    ------
    TypeError
        If ``cell_m`` is not a number or ``bounds_m`` not a sequence of 4 numbers.
    ValueError
        If ``points_m`` does not end in an axis of 3, or ``cell_m`` / ``bounds_m`` are invalid.
    """
    cell = _CELL.check("cell_m", cell_m)
    x0, x1, y0, y1 = rectangle("bounds_m", bounds_m)
    n_x, n_y = grid_cell_counts(cell, (x0, x1, y0, y1))
    pts = np.asarray(points_m, dtype=np.float64)
    if pts.ndim < 2 or pts.shape[-1] != 3:
        msg = f"points_m must have shape (..., 3) (rows x, y, z in metres), got {pts.shape}."
        raise ValueError(msg)
    source_shape = tuple(int(s) for s in pts.shape[:-1])
    flat = pts.reshape(-1, 3)
    x, y, z = flat[:, 0], flat[:, 1], flat[:, 2]
    with np.errstate(invalid="ignore"):
        keep = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1) & np.isfinite(z)
    index = np.flatnonzero(keep)
    n_skipped = flat.shape[0] - index.size
    if n_skipped:
        logger.debug(
            "grid-max: skipped %d of %d points (outside or not finite)", n_skipped, len(flat)
        )
    ix = np.minimum(((x[index] - x0) / cell).astype(np.intp), n_x - 1)
    iy = np.minimum(((y[index] - y0) / cell).astype(np.intp), n_y - 1)
    cell_id = ix * n_y + iy
    zk = z[index]
    z_top = np.full(n_x * n_y, -np.inf)
    np.maximum.at(z_top, cell_id, zk)
    is_top = zk == z_top[cell_id]
    first = np.full(n_x * n_y, np.iinfo(np.intp).max, dtype=np.intp)
    np.minimum.at(first, cell_id[is_top], index[is_top])  # smallest index among ties
    chosen = first[first != np.iinfo(np.intp).max]
    return Subsample(
        index=chosen, source_shape=source_shape, points_m=flat[chosen], method="grid-max"
    )
