"""The layers a robust ground fit adds to a map: the elevation's uncertainty and the obstacles.

``elevation_std_m``
    The standard deviation of the ground about ``H``, ``σ(x, y) · sqrt(1 + q(x, y))``: the
    prediction error of a new ground return at ``(x, y)``. The model is the robust fit's,
    ``z = H(x, y) + ε`` with the ground points' errors (sensor noise and the roughness the
    rules cannot follow) independent, of mean 0 and of a *local* variance ``σ²(x, y)``; then
    ``q σ²`` is the posterior variance of ``H`` (``q = φᵀ (S + λP)⁻¹ φ``,
    :func:`~fuzzyterrain.fuzzy.smoothing_path.posterior_std` at unit noise, scaled by the local
    ``σ²``) and ``σ²`` the error of the ground about ``H`` that no fit removes.
    ``σ²`` (:func:`local_residual_variance`) is a zero-order Sugeno surface on the fit's partition
    whose consequent ``j`` is the local mean of the squared *leave-one-out* residuals of the
    ground points, weighted with the rule's strengths, ::

        σⱼ² = Σᵢ φⱼ(xᵢ) wᵢ (rᵢ / (1 − hᵢ))² / Σᵢ φⱼ(xᵢ) wᵢ,    hᵢ = wᵢ qᵢ

    (``w`` the robust weights, so obstacles, of weight 0, add nothing; ``hᵢ`` the leverage of point
    ``i``; points of ``hᵢ > 0.99``, which the fit all but interpolates, are left out: their left-out
    error is numerically unknown; ``rᵢ / (1 − hᵢ)`` is the error of the fit without point ``i`` at
    point ``i``, exactly for fixed weights). A new ground return is such a left-out point: where the
    rules cannot follow the terrain between sparse scan lines, the fit passes near the few points
    and their in-sample residuals hide that misfit, the left-out ones do not. With in-sample
    residuals over residual degrees of freedom (``Σ φⱼ w r² / Σ φⱼ w (1 − h)``, unbiased for the
    noise alone) the layer was too narrow at p = 0.1: seed 2 had 84.9–86.5 % of the true-ground
    errors within ±2 std on every scene. For a model without misfit the leave-one-out mean exceeds
    the noise variance by the factor ``1 / (1 − h)`` on average (below 1 % at p = 0.5, where ``h`` ≈
    0.004). A rough patch raises ``σ`` in the rules around it only; rules without weighted support
    take the harmonic extension of their neighbours
    (:func:`~fuzzyterrain.fuzzy.extension.follow_neighbours`, within their range). ``σⱼ`` is at
    least the robust fit's floor of its scale, ``RobustSettings.min_scale_m`` (1 mm): a noise-free
    scan would otherwise give a layer of 0 that no error of the fit lies within. Against the true
    ground, which holds no sensor noise, the layer is too large by the vertical sensor noise (a few
    millimetres at grazing incidence beside centimetres of roughness; the residuals cannot tell the
    two apart). Measured (``tools/measure_calibration.py``: the simulated scenes, seeds 0–4,
    reliable nodes 0.3 m off obstacles): at p = 0.5 63.6–66.0 % of the true-ground errors lie within
    ±1 std and 92.9–94.3 % within ±2 std; at p = 0.1 (10 points a rule) 65.5–76.8 % and 90.9–97.0 %:
    in the targets 55–80 % and 88–99 % on all 40 maps.
``obstacle_height_m``
    In each occupancy cell (the cells of the reliability mask), the largest height above ``H``
    of the training points the robust fit labelled obstacles; 0 in cells without one, NaN
    outside the universe.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import real
from fuzzyterrain.fuzzy.design import corner_rules
from fuzzyterrain.fuzzy.extension import follow_neighbours
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import GroundFit, RobustSettings
from fuzzyterrain.fuzzy.smoothing_path import SmoothingPath, posterior_std, smoothing_path
from fuzzyterrain.fuzzy.sugeno import activations, combine
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.reliability import check_cell_m

__all__ = ["local_residual_variance", "obstacle_heights", "with_ground_layers"]

_Grid = tuple[NDArray[np.float64], float, float]  # (n_cx, n_cy) heights, cell sizes x and y
_MAX_LEVERAGE = 0.99  # above: the fit all but interpolates the point, r → 0, its left-out error
# r / (1 − h) is numerically unknown; such points count for no rule (rules follow neighbours)


def _check_points(points_m: NDArray[np.float64], ground: GroundFit) -> None:
    if not isinstance(ground, GroundFit):
        msg = f"ground must be a GroundFit, got {type(ground).__name__}."
        raise TypeError(msg)
    if not isinstance(points_m, np.ndarray):
        msg = f"points_m must be a numpy array, got {type(points_m).__name__}."
        raise TypeError(msg)
    if points_m.shape != (ground.obstacle.size, 3):
        msg = (
            f"points_m must have shape ({ground.obstacle.size}, 3) (one row per point of the "
            f"fit), got {points_m.shape}."
        )
        raise ValueError(msg)


def local_residual_variance(
    ground: GroundFit, path: SmoothingPath, *, smoothing: float
) -> NDArray[np.float64]:
    """The consequents ``σⱼ²`` of the local residual variance of the module docstring.

    Parameters
    ----------
    ground : GroundFit
    path : SmoothingPath
        The factorisation of ``ground.equations``.
    smoothing : float
        The smoothing weight of the fit.

    Returns
    -------
    (n_x, n_y) float64
        m²; all NaN when the residuals have less than one degree of freedom in all.
    """
    if not isinstance(ground, GroundFit):
        msg = f"ground must be a GroundFit, got {type(ground).__name__}."
        raise TypeError(msg)
    if not isinstance(path, SmoothingPath):
        msg = f"path must be a SmoothingPath, got {type(path).__name__}."
        raise TypeError(msg)
    if path.equations is not ground.equations:
        msg = "path must factorise ground.equations, got the SmoothingPath of other equations."
        raise ValueError(msg)
    design, part = ground.equations.design, ground.equations.partition
    if design is None:
        msg = "ground.equations must keep their design (as fit_ground's do)."
        raise ValueError(msg)
    n_cells = (part.shape[0] - 1) * (part.shape[1] - 1)
    cell_corners = corner_rules(part, np.arange(n_cells))  # (4, n_cells), as phi's rows below
    cell = design.cell
    ux, uy = 1.0 - design.wx, 1.0 - design.wy
    phi = np.stack([ux * uy, ux * design.wy, design.wx * uy, design.wx * design.wy])
    cov = path.covariance(smoothing, sigma2=1.0)
    q = np.zeros(cell.size)  # φᵀ (S + λP)⁻¹ φ of every point, from each cell's 4 × 4 block
    for a in range(4):
        for b in range(a, 4):
            block = cov[cell_corners[a], cell_corners[b]] * (1.0 + (a != b))
            q += phi[a] * phi[b] * block[cell]
    w = ground.weights
    h = np.minimum(w * q, 1.0)
    if float(w @ (1.0 - h)) < 1:  # as SmoothingPath.noise_variance: under one degree of freedom
        return np.full(part.shape, np.nan)
    w = np.where(h <= _MAX_LEVERAGE, w, 0.0)  # a point the fit interpolates tells no error
    press_terms = w * (ground.residuals_m / (1.0 - np.minimum(h, _MAX_LEVERAGE))) ** 2
    press, support = np.zeros(part.n_rules), np.zeros(part.n_rules)
    for corner, strength in zip(cell_corners, phi, strict=True):  # per cell, then per rule
        press[corner] += np.bincount(cell, strength * press_terms, minlength=n_cells)
        support[corner] += np.bincount(cell, strength * w, minlength=n_cells)
    supported = support > 0
    var = np.divide(press, support, out=np.zeros_like(press), where=supported)
    var = follow_neighbours(part, var.reshape(part.shape), supported.reshape(part.shape))
    return np.maximum(var, RobustSettings().min_scale_m ** 2)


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
    _check_points(points_m, ground)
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
    _check_points(points_m, ground)
    part = fuzzy_map.partition
    smoothing = real("smoothing", smoothing, lo=0.0)

    @cache
    def fitted() -> tuple[SmoothingPath, NDArray[np.float64]]:  # when the layer is sampled
        path = smoothing_path(ground.equations, ridge=ridge)
        return path, local_residual_variance(ground, path, smoothing=smoothing)

    def std(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        path, var = fitted()
        q = posterior_std(path, x, y, smoothing=smoothing, sigma2=1.0) ** 2  # NaN outside
        sigma2 = combine(activations(part, x, y), var).reshape(q.shape)
        return np.asarray(np.sqrt(sigma2 * (1.0 + q)))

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
        description="standard deviation of the ground about H (posterior and local residual)",
    )
    return out.with_layer(
        "obstacle_height_m",
        obstacle,
        unit="m",
        description="largest height above H of an obstacle return in the cell, 0 without one",
    )
