"""Least-squares identification of zero-order Sugeno consequents (ANFIS's LSE step, exact).

With fixed premises (the SFP peaks) the model is linear in its consequents, so the ANFIS
least-squares estimate is one linear solve. Each point fires at most four rules, so the normal
matrix ``G = AᵀA`` (rules × rules) is accumulated from per-cell moments with a handful of
``bincount`` calls — no dense ``N × R`` matrix is ever formed.

Objective, for points ``(x_n, y_n, z_n)`` in the universe (points outside it are ignored)::

    ‖A a − z‖²  +  ridge · ‖a − z̄‖²  +  smoothing · (N / M) · ‖L a‖²

``ridge`` (default 1e-6) is the regularisation implied by MATLAB's recursive LSE in ``anfis``
(initial covariance 1e6 · I); it keeps rules without data solvable. It pulls the consequents
toward the mean ``z̄`` of the targets used (the system is solved for ``z − z̄``), not toward 0, so
rules without data take the mean elevation and translating the points and peaks in x, y or z
translates the fitted surface (up to rounding); MATLAB's ridge toward 0 is not translation-
invariant.
``L`` stacks the discrete Laplacians along x and y of the consequent grid (second divided
differences scaled by the local spacings, so a plane has ``L a = 0`` and smoothing never bends
it); ``M`` is its number of rows, so ``smoothing`` weighs the mean squared Laplacian against the
mean squared residual and is independent of the number of points.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import real
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface

__all__ = [
    "DEFAULT_RIDGE",
    "fit_consequents",
    "fit_elevation",
    "laplacian_matrix",
    "normal_equations",
    "validate_points",
]

DEFAULT_RIDGE = 1e-6
"""Ridge of MATLAB ``anfis``'s recursive least squares (initial covariance 1e6 · I)."""


def validate_points(points_m: ArrayLike, *, name: str = "points_m") -> NDArray[np.float64]:
    """Convert to a finite ``(n, 3)`` float64 array or raise ``ValueError`` saying why."""
    pts = np.asarray(points_m, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        msg = f"{name} must have shape (n, 3) (rows x, y, z in metres), got {pts.shape}."
        raise ValueError(msg)
    if not np.isfinite(pts.sum()):  # one fast pass; look at the rows only if it fails
        bad = int(np.count_nonzero(~np.isfinite(pts).all(axis=1)))
        if bad:
            msg = f"{name} must be finite; {bad} of {len(pts)} rows hold NaN or inf."
            raise ValueError(msg)
    return pts


def _check_weight(name: str, value: float) -> float:
    return real(name, value, lo=0.0)


def normal_equations(
    partition: UnevenPartition,
    x_m: NDArray[np.float64],
    y_m: NDArray[np.float64],
    target: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
    """Normal matrix ``AᵀA`` and right-hand side ``Aᵀz`` of the zero-order model.

    Parameters
    ----------
    partition : UnevenPartition
    x_m, y_m, target : (n,) float64
        Inputs and target values; points outside the universe are ignored.

    Returns
    -------
    G : (R, R) float64
        ``AᵀA`` with ``R = n_x * n_y`` rules, flat rule index ``i * n_y + j``.
    b : (R,) float64
        ``Aᵀz``.
    n_used : int
        Number of points inside the universe.
    """
    nx, ny = partition.shape
    ix, wx, in_x = partition.x.locate(x_m)
    iy, wy, in_y = partition.y.locate(y_m)
    inside = in_x & in_y
    if not inside.all():
        ix, wx, iy, wy, target = ix[inside], wx[inside], iy[inside], wy[inside], target[inside]
    n_cells = (nx - 1) * (ny - 1)
    cell = ix * (ny - 1) + iy
    ux, uy = 1.0 - wx, 1.0 - wy
    xs = (ux * ux, ux * wx, wx * wx)  # products X_a X_c for (a, c) = (0,0), (0,1), (1,1)
    ys = (uy * uy, uy * wy, wy * wy)
    moments = np.empty((3, 3, n_cells))
    for p, xp in enumerate(xs):
        for q, yq in enumerate(ys):
            moments[p, q] = np.bincount(cell, weights=xp * yq, minlength=n_cells)
    zx = (ux * target, wx * target)
    rhs_cells = np.empty((2, 2, n_cells))
    for a, xa in enumerate(zx):
        rhs_cells[a, 0] = np.bincount(cell, weights=xa * uy, minlength=n_cells)
        rhs_cells[a, 1] = np.bincount(cell, weights=xa * wy, minlength=n_cells)
    # Scatter cell moments to rule pairs: corner (a, b) of cell (i, j) is rule (i + a, j + b).
    ci, cj = np.divmod(np.arange(n_cells), ny - 1)
    pair = np.array([[0, 1], [1, 2]])  # index of X_a X_c in xs (and of Y_b Y_d in ys)
    rows_, cols_, vals = [], [], []
    rhs_rows, rhs_vals = [], []
    for a in (0, 1):
        for b in (0, 1):
            ra = (ci + a) * ny + (cj + b)
            rhs_rows.append(ra)
            rhs_vals.append(rhs_cells[a, b])
            for c in (0, 1):
                for d in (0, 1):
                    rows_.append(ra)
                    cols_.append((ci + c) * ny + (cj + d))
                    vals.append(moments[pair[a, c], pair[b, d]])
    n_rules = nx * ny
    flat = np.concatenate(rows_) * n_rules + np.concatenate(cols_)
    G_flat = np.bincount(flat, weights=np.concatenate(vals), minlength=n_rules * n_rules)
    b_vec = np.bincount(
        np.concatenate(rhs_rows), weights=np.concatenate(rhs_vals), minlength=n_rules
    )
    G = np.asarray(G_flat, dtype=np.float64).reshape(n_rules, n_rules)
    return G, np.asarray(b_vec, dtype=np.float64), int(cell.size)


def _second_difference(peaks: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n-2, n) scaled second divided differences; zero on linear sequences, [1 -2 1] if uniform."""
    n = peaks.size
    out = np.zeros((max(n - 2, 0), n))
    for r in range(n - 2):
        h_lo, h_hi = peaks[r + 1] - peaks[r], peaks[r + 2] - peaks[r + 1]
        s = 2.0 / (h_lo + h_hi)
        out[r, r] = s * h_hi
        out[r, r + 1] = -s * (h_lo + h_hi)
        out[r, r + 2] = s * h_lo
    return out


def laplacian_matrix(partition: UnevenPartition) -> NDArray[np.float64]:
    """Discrete Laplacian ``L`` of the consequent grid: ``(M, R)``, rows for x then y."""
    nx, ny = partition.shape
    dx = np.kron(_second_difference(partition.x.peaks_m), np.eye(ny))
    dy = np.kron(np.eye(nx), _second_difference(partition.y.peaks_m))
    return np.vstack([dx, dy])


def fit_consequents(
    partition: UnevenPartition,
    x_m: NDArray[np.float64],
    y_m: NDArray[np.float64],
    target: NDArray[np.float64],
    *,
    ridge: float = DEFAULT_RIDGE,
    smoothing: float = 0.0,
) -> tuple[NDArray[np.float64], int]:
    """Solve the regularised least-squares problem for the ``(n_x, n_y)`` consequents.

    Returns the consequents and the number of points used; raises :class:`TrainingError` when no
    point lies in the universe or the system is singular (``ridge = 0`` with data-less rules).
    The ridge pulls toward the mean target of the points used (see the module docstring).
    """
    ridge = _check_weight("ridge", ridge)
    smoothing = _check_weight("smoothing", smoothing)
    inside = partition.contains(x_m, y_m)
    mean = float(target[inside].mean()) if inside.any() else 0.0
    G, b, n_used = normal_equations(partition, x_m, y_m, target - mean)
    if n_used == 0:
        x0, x1, y0, y1 = partition.bounds_m
        msg = (
            f"no training point inside the universe x in [{x0:g}, {x1:g}] m, "
            f"y in [{y0:g}, {y1:g}] m (got {x_m.size} points outside it)."
        )
        raise TrainingError(msg)
    G[np.diag_indices_from(G)] += ridge
    if smoothing > 0:
        L = laplacian_matrix(partition)
        G += smoothing * (n_used / L.shape[0]) * (L.T @ L)
    try:
        factor = scipy.linalg.cho_factor(G, check_finite=False)
    except np.linalg.LinAlgError as exc:
        empty = int(np.count_nonzero(np.diag(G) <= 0))
        msg = (
            f"the least-squares system is singular ({empty} rules without data); "
            "use ridge > 0 or smoothing > 0."
        )
        raise TrainingError(msg) from exc
    a = scipy.linalg.cho_solve(factor, b, check_finite=False) + mean
    return a.reshape(partition.shape), n_used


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
    """
    if not isinstance(partition, UnevenPartition):
        msg = f"partition must be an UnevenPartition, got {type(partition).__name__}."
        raise TypeError(msg)
    pts = validate_points(points_m)
    a, _ = fit_consequents(
        partition, pts[:, 0], pts[:, 1], pts[:, 2], ridge=ridge, smoothing=smoothing
    )
    return SugenoSurface(partition, a)
