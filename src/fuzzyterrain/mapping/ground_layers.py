"""The layers a robust ground fit adds to a map: the elevation's uncertainty and the obstacles.

``elevation_std_m``
    The standard deviation of the ground about ``H``: ``sqrt(s² + σ²)`` with ``s`` the posterior
    standard deviation of ``H`` (:func:`~fuzzyterrain.fuzzy.smoothing_path.posterior_std`) of
    the robust fit's final weighted equations at its smoothing weight and ``σ`` the robust scale
    of the ground residuals (:attr:`~fuzzyterrain.fuzzy.robust.GroundFit.scale_m`), used as the
    noise of the posterior too. ``σ`` carries the roughness the rules cannot follow: on the
    simulated scenes (seeds 0–4, p = 0.5 and 0.1) 59–67 % of the true-ground errors at reliable
    nodes off obstacles lie within ±1 std and 89–95 % within ±2 std; ``s`` alone covers 8–16 %.
``obstacle_height_m``
    In each occupancy cell (the cells of the reliability mask), the largest height above ``H``
    of the training points the robust fit labelled obstacles; 0 in cells without one, NaN
    outside the universe.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import GroundFit
from fuzzyterrain.fuzzy.smoothing_path import SmoothingPath, posterior_std, smoothing_path
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.reliability import check_cell_m

__all__ = ["obstacle_heights", "with_ground_layers"]

_Grid = tuple[NDArray[np.float64], float, float]  # (n_cx, n_cy) heights, cell sizes x and y


def obstacle_heights(
    points_m: NDArray[np.float64], ground: GroundFit, partition: UnevenPartition, cell_m: float
) -> _Grid:
    """The per-cell obstacle heights of the module docstring.

    Parameters
    ----------
    points_m : (n, 3) float64
        The training points in the universe, in the order of ``ground``'s arrays.
    ground : GroundFit
    partition : UnevenPartition
    cell_m : float
        Occupancy cell, metres (the cells tile the universe: size ``span / round(span / cell)``).

    Returns
    -------
    heights_m : (n_cx, n_cy) float64
        Largest ``z − H`` of an obstacle point in the cell, 0 without one.
    sx_m, sy_m : float
        Cell sizes along x and y.
    """
    cell_m = check_cell_m(partition, cell_m)
    if points_m.shape != (ground.obstacle.size, 3):
        msg = (
            f"points_m must have shape ({ground.obstacle.size}, 3) (one row per point of the "
            f"fit), got {points_m.shape}."
        )
        raise ValueError(msg)
    x0, x1, y0, y1 = partition.bounds_m
    nx, ny = max(1, round((x1 - x0) / cell_m)), max(1, round((y1 - y0) / cell_m))
    sx, sy = (x1 - x0) / nx, (y1 - y0) / ny
    pts = points_m[ground.obstacle]
    cx = np.clip(((pts[:, 0] - x0) / sx).astype(np.intp), 0, nx - 1)
    cy = np.clip(((pts[:, 1] - y0) / sy).astype(np.intp), 0, ny - 1)
    heights = np.zeros(nx * ny)
    np.maximum.at(heights, cx * ny + cy, ground.residuals_m[ground.obstacle])
    return heights.reshape(nx, ny), sx, sy


def with_ground_layers(
    fuzzy_map: FuzzyElevationMap,
    points_m: NDArray[np.float64],
    ground: GroundFit,
    *,
    smoothing: float,
    ridge: float,
) -> FuzzyElevationMap:
    """``fuzzy_map`` with the layers ``elevation_std_m`` and ``obstacle_height_m``.

    Parameters
    ----------
    fuzzy_map : FuzzyElevationMap
        The map of the robust fit (its partition and occupancy cell).
    points_m : (n, 3) float64
        The training points of the fit, in its order.
    ground : GroundFit
    smoothing, ridge : float
        The weights of the fit.

    Returns
    -------
    FuzzyElevationMap
    """
    if not isinstance(ground, GroundFit):
        msg = f"ground must be a GroundFit, got {type(ground).__name__}."
        raise TypeError(msg)
    part = fuzzy_map.partition
    sigma2 = ground.scale_m**2

    @cache
    def path() -> SmoothingPath:  # factorised when the layer is first sampled
        return smoothing_path(ground.equations, ridge=ridge)

    def std(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        s = posterior_std(path(), x, y, smoothing=smoothing, sigma2=sigma2)
        return np.asarray(np.sqrt(s**2 + sigma2))

    heights, sx, sy = obstacle_heights(points_m, ground, part, fuzzy_map.cell_m)
    x0, _, y0, _ = part.bounds_m

    def obstacle(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        out = np.full(x.shape, np.nan)
        inside = part.contains(x, y)
        cx = np.minimum(((x[inside] - x0) / sx).astype(np.intp), heights.shape[0] - 1)
        cy = np.minimum(((y[inside] - y0) / sy).astype(np.intp), heights.shape[1] - 1)
        out[inside] = heights[cx, cy]
        return out

    out = fuzzy_map.with_layer(
        "elevation_std_m",
        std,
        unit="m",
        description="standard deviation of the ground about H (posterior and residual)",
    )
    return out.with_layer(
        "obstacle_height_m",
        obstacle,
        unit="m",
        description="largest height above H of an obstacle return in the cell, 0 without one",
    )
