"""Least-squares identification of zero-order Sugeno consequents (ANFIS's LSE step, exact).

With fixed premises (the SFP peaks) the model is linear in its consequents, so the ANFIS
least-squares estimate is one linear solve of the normal equations
(:class:`~fuzzyterrain.fuzzy.normal_equations.NormalEquations`, which accumulates them from
per-cell moments without a dense ``N × R`` matrix). Objective, for the points in the universe
(points outside it are ignored)::

    ‖A a − z‖²  +  ridge · ‖a − z̄‖²  +  smoothing · (N / M) · ‖L a‖²

``ridge`` (default :data:`DEFAULT_RIDGE` = 1e-6) is the regularisation implied by MATLAB's
recursive LSE in ``anfis`` (initial covariance 1e6 · I); it keeps rules without data solvable. It
pulls the consequents toward the mean ``z̄`` of the targets used, not toward 0, so rules without
data take the mean elevation and translating the points and peaks in x, y or z translates the
fitted surface (up to rounding); MATLAB's ridge toward 0 is not translation-invariant. ``L``
stacks the discrete Laplacians along x and y of the consequent grid
(:func:`~fuzzyterrain.fuzzy.laplacian.laplacian_matrix`; a plane has ``L a = 0``, so
smoothing never bends it); ``M`` is its number of rows, so ``smoothing`` weighs the mean squared
Laplacian against the mean squared residual and is independent of the number of points.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._coordinates import real_array
from fuzzyterrain._limits import MAX_COORDINATE_M
from fuzzyterrain.fuzzy.normal_equations import DEFAULT_RIDGE, NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition, checked_partition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface

__all__ = ["DEFAULT_RIDGE", "fit_elevation", "validate_points"]


def validate_points(points_m: ArrayLike, *, name: str = "points_m") -> NDArray[np.float64]:
    """Convert to a finite ``(n, 3)`` float64 array, or raise saying why: ``TypeError`` for
    values that are not real numbers, ``ValueError`` for a wrong shape, NaN or infinities.

    Coordinates must be finite and at most ``MAX_COORDINATE_M`` (1e9 m) in magnitude: beyond, no
    point lies on a planet, and squares of errors overflow.
    """
    pts = real_array(name, points_m, "numbers (x, y, z in metres)", points=True)
    if pts.ndim != 2 or pts.shape[1] != 3:
        msg = f"{name} must have shape (n, 3) (rows x, y, z in metres), got {pts.shape}."
        raise ValueError(msg)
    if pts.size and not (pts.min() >= -MAX_COORDINATE_M and pts.max() <= MAX_COORDINATE_M):
        # no temporary array; NaN compares False
        bad = int(np.count_nonzero(~(np.abs(pts) <= MAX_COORDINATE_M).all(axis=1)))
        msg = (
            f"{name} must be finite and within ±{MAX_COORDINATE_M:g} m; {bad} of {len(pts)} rows "
            "hold NaN, inf or larger values."
        )
        raise ValueError(msg)
    return pts


def fit_elevation(
    points_m: ArrayLike,
    partition: UnevenPartition,
    *,
    ridge: float = DEFAULT_RIDGE,
    smoothing: float = 0.0,
) -> SugenoSurface:
    """Fit the fuzzy elevation surface ``z = H(x, y)`` to points by exact least squares.

    Parameters
    ----------
    points_m : (n, 3) array_like of float
        Training points (x right, y forward, z up; metres); points outside the universe are
        ignored.
    partition : UnevenPartition
        Rule structure (fixed premises).
    ridge : float, default 1e-6
        Ridge weight (MATLAB ``anfis`` LSE), toward the mean elevation of the points in the
        universe; 0 for the plain least-squares solution.
    smoothing : float, default 0
        Weight of the Laplacian smoothness penalty on the consequent grid.

    Returns
    -------
    SugenoSurface
        Translating the points and the partition's peaks together in x, y or z translates the
        surface (equal up to rounding); rules without data take the mean elevation.

    Raises
    ------
    TrainingError
        When no point lies in the universe, or the system is singular (see
        :meth:`~fuzzyterrain.fuzzy.normal_equations.NormalEquations.solve`).
    """
    checked_partition(partition)
    pts = validate_points(points_m)
    equations = NormalEquations.from_points(
        partition, pts[:, 0], pts[:, 1], pts[:, 2], keep_design=False
    )
    return SugenoSurface(partition, equations.solve(ridge=ridge, smoothing=smoothing))
