"""Steep faces: ground points on a surface too steep to be ground, and the ground fit without them.

The robust fit (:mod:`~fuzzyterrain.fuzzy.robust`) starts from the lower envelope and gives the
lowest returns full weight. Where the foot of a structure is hidden (a wall seen over bushes),
its lowest visible returns form a surface rising at 40–55° and the fit rests on it: ``H`` climbs
the wall, and the wall's returns are "ground". Ground is never that steep (40° is about the angle
of repose of gravel, the steepest loose ground): :func:`fit_off_faces` refits with the ground
points where ``H`` is steeper than the limit left out (weight 0, whatever their residual), so that
``H`` follows the ground around them (the smoothing prior) and labels them obstacles; it repeats
while a refit finds new ones (at most ``rounds`` refits). The slope is measured against the Z axis
of the points' frame. Where no cell of ``H`` is that steep anywhere (every simulated scene: 11.5° at
most) the fit is returned unchanged, at the cost of :func:`steepest_in_cells` on the
consequents; else :func:`point_slopes` finds the points (a few array operations on the located
points, no new location). When every ground point lies on such a face (a universe that holds
nothing but a slope, or a few points under a wild fit), there is no ground beside the face to
follow: the refits stop, the last fit is kept and a :class:`~fuzzyterrain.errors.FitWarning`
says so.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import real
from fuzzyterrain._constraints import Integer
from fuzzyterrain.errors import FitWarning
from fuzzyterrain.fuzzy.design import Design
from fuzzyterrain.fuzzy.normal_equations import DEFAULT_RIDGE, NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import GroundFit, RobustSettings, fit_ground
from fuzzyterrain.fuzzy.sugeno import SugenoSurface

__all__ = ["cell_slopes", "fit_off_faces", "point_slopes", "steepest_in_cells"]


def _consequents(
    partition: UnevenPartition, consequents: NDArray[np.float64]
) -> NDArray[np.float64]:
    a = np.asarray(consequents, dtype=np.float64)
    if a.shape != partition.shape:
        msg = f"consequents must have shape {partition.shape}, got {a.shape}."
        raise ValueError(msg)
    return a


def steepest_in_cells(
    partition: UnevenPartition, consequents: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The largest ``|∇H|`` within each cell of the partition.

    Within a cell ``∂H/∂x`` is linear in ``y`` alone and ``∂H/∂y`` in ``x`` alone, so ``|∇H|²``
    is a sum of convex functions of separate variables and its maximum lies at a corner: the
    largest of the four corner slopes, from the consequents alone (no point needed).

    Parameters
    ----------
    partition : UnevenPartition
    consequents : (n_x, n_y) float64

    Returns
    -------
    (n_x - 1, n_y - 1) float64
        ``max |∇H|`` over each cell (dimensionless).
    """
    a = _consequents(partition, consequents)
    gx = np.diff(a, axis=0) / np.diff(partition.x.peaks_m)[:, None]  # (n_x - 1, n_y)
    gy = np.diff(a, axis=1) / np.diff(partition.y.peaks_m)[None, :]  # (n_x, n_y - 1)
    nx, ny = gy.shape[0] - 1, gx.shape[1] - 1
    # at the corner (i + p, j + q) of cell (i, j): dH/dx = gx[i, j + q], dH/dy = gy[i + p, j]
    corners = [np.hypot(gx[:, q : q + ny], gy[p : p + nx, :]) for p in (0, 1) for q in (0, 1)]
    return np.asarray(np.maximum.reduce(corners))


def cell_slopes(surface: SugenoSurface, n_x: int, n_y: int) -> NDArray[np.float64]:
    """Mean slope of ``surface`` over each cell of an ``n_x × n_y`` grid tiling its universe.

    ``H`` is evaluated at the cells' corners as ``Mx A Myᵀ`` (``Mx``, ``My`` the 1-D memberships
    of the corners, ``A`` the consequents); the mean of each partial derivative over a cell is
    the mean of the differences along its two edges (exact for ``H`` bilinear within the cell).

    Parameters
    ----------
    surface : SugenoSurface
    n_x, n_y : int
        Cells along x and y (``>= 1``), of equal size (e.g. an occupancy grid's).

    Returns
    -------
    (n_x, n_y) float64
        ``hypot`` of the mean ``∂H/∂x`` and ``∂H/∂y`` of each cell (dimensionless).
    """
    nx, ny = (Integer(lo=1).check(name, n) for name, n in (("n_x", n_x), ("n_y", n_y)))
    part = surface.partition
    sx = (part.x.upper_m - part.x.lower_m) / nx
    sy = (part.y.upper_m - part.y.lower_m) / ny
    xs = np.minimum(part.x.lower_m + np.arange(nx + 1) * sx, part.x.upper_m)
    ys = np.minimum(part.y.lower_m + np.arange(ny + 1) * sy, part.y.upper_m)
    corners = part.x.memberships(xs) @ surface.consequents @ part.y.memberships(ys).T
    dx = (corners[1:, :-1] - corners[:-1, :-1] + corners[1:, 1:] - corners[:-1, 1:]) / (2 * sx)
    dy = (corners[:-1, 1:] - corners[:-1, :-1] + corners[1:, 1:] - corners[1:, :-1]) / (2 * sy)
    return np.asarray(np.hypot(dx, dy))


def point_slopes(
    design: Design, partition: UnevenPartition, consequents: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``|∇H|`` at each located point of ``design``, for ``H`` with ``consequents``.

    Parameters
    ----------
    design : Design
        Points located on ``partition`` (their cell and memberships).
    partition : UnevenPartition
    consequents : (n_x, n_y) float64

    Returns
    -------
    (n,) float64
        The slope (dimensionless, ``tan`` of the angle) at each point, in design order; within a
        cell ``H`` is bilinear, so this is ``SugenoSurface.gradient`` at the point.
    """
    a = _consequents(partition, consequents)
    ix, iy = np.divmod(design.cell, partition.shape[1] - 1)
    a00, a01, a10, a11 = a[ix, iy], a[ix, iy + 1], a[ix + 1, iy], a[ix + 1, iy + 1]
    wx, wy = design.wx, design.wy
    dx = np.diff(partition.x.peaks_m)[ix]
    dy = np.diff(partition.y.peaks_m)[iy]
    gx = ((a10 - a00) * (1.0 - wy) + (a11 - a01) * wy) / dx
    gy = ((a01 - a00) * (1.0 - wx) + (a11 - a10) * wx) / dy
    return np.asarray(np.hypot(gx, gy))


def fit_off_faces(
    equations: NormalEquations,
    ground: GroundFit,
    *,
    max_slope_deg: float,
    ridge: float = DEFAULT_RIDGE,
    smoothing: float = 0.0,
    settings: RobustSettings | None = None,
    rounds: int = 5,
) -> GroundFit:
    """The robust fit without the ground points on steep faces (module docstring).

    Parameters
    ----------
    equations : NormalEquations
        The unweighted equations ``ground`` was fitted to (``keep_design=True``).
    ground : GroundFit
        Their robust fit (:func:`~fuzzyterrain.fuzzy.robust.fit_ground`).
    max_slope_deg : float
        Steepest ground, degrees in ``(0, 90]`` (90: ``ground`` is returned unchanged).
    ridge, smoothing : float
        As for :func:`~fuzzyterrain.fuzzy.robust.fit_ground` (those of ``ground``).
    settings : RobustSettings, optional
    rounds : int, default 5
        Most refits (``>= 1``).

    Returns
    -------
    GroundFit
        ``ground`` itself if no ground point lies on ``H`` steeper than the limit; else the last
        refit, whose weights are 0 on every point left out (the fit before the refit that would
        leave out every ground point, with a ``FitWarning``).
    """
    limit = real("max_slope_deg", max_slope_deg, lo=0.0, lo_open=True, hi=90.0)
    n_rounds = Integer(lo=1).check("rounds", rounds)
    if not isinstance(ground, GroundFit):
        msg = f"ground must be a GroundFit, got {type(ground).__name__}."
        raise TypeError(msg)
    design = equations.design
    if design is None or ground.weights.shape != (design.cell.size,):
        msg = "ground must be the robust fit of equations (which keep their design)."
        raise ValueError(msg)
    if limit == 90.0:
        return ground
    tan = float(np.tan(np.radians(limit)))
    steep = np.zeros(design.cell.size, dtype=bool)
    for _ in range(n_rounds):
        if steepest_in_cells(equations.partition, ground.consequents).max() <= tan:
            break  # no point can be steeper (all simulated scenes: the only cost of the rule)
        slopes = point_slopes(design, equations.partition, ground.consequents)
        new = (ground.weights > 0) & (slopes > tan) & ~steep
        if not new.any():
            break
        if not np.any((ground.weights > 0) & ~new):  # nothing but faces: no ground beside them
            msg = (
                f"every ground point lies on H steeper than {limit:g} deg: there is no ground "
                "beside the faces to follow, so none is left out of the ground fit."
            )
            warnings.warn(msg, FitWarning, stacklevel=2)
            break
        steep |= new
        ground = fit_ground(
            equations,
            ridge=ridge,
            smoothing=smoothing,
            settings=settings,
            start_m=ground.consequents,
            excluded=steep,
        )
    return ground
