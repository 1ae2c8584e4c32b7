"""Gaussian first-order Sugeno inference and its premise gradient (the model of [23]).

Memberships ``μ_i(x) = exp(−(x − c_i)² / (2 σ_i²))`` on x and ``ν_j(y)`` on y, product t-norm,
normalised firing strengths ``w̄_ij = μ̄_i(x) ν̄_j(y)`` with ``μ̄_i = μ_i / Σ_k μ_k``, first-order
consequents ``g_ij = a_ij + b_ij x + c_ij y``; output ``f = Σ_ij w̄_ij g_ij``. With
``h_i = Σ_j ν̄_j g_ij`` (and ``k_j = Σ_i μ̄_i g_ij``), ``∂f/∂μ_i · μ_i = μ̄_i (h_i − f)``, so::

    ∂E/∂c_i = Σ_n −2 e_n μ̄_i (h_i − f) (x − c_i)/σ_i²,
    ∂E/∂σ_i = Σ_n −2 e_n μ̄_i (h_i − f) (x − c_i)²/σ_i³,   e = z − f,  E = Σ_n e_n²,

and likewise for the y MFs.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.training import validate_points

__all__ = ["Premise", "initial_sigmas", "normalised_gaussians", "squared_error_gradient"]

_FWHM_PER_SIGMA = 2.0 * math.sqrt(2.0 * math.log(2.0))
_MU_FLOOR = 1e-30
_CHUNK_ROWS = 16384  # rows of the design matrix formed at once in the normal equations

Premise = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
"""``(c_x, σ_x, c_y, σ_y)``: centres and widths of the x and y MFs, metres."""


def initial_sigmas(centres_m: ArrayLike) -> NDArray[np.float64]:
    """Widths ``σ_i = max neighbour gap / (2 √(2 ln 2))`` of Gaussians on sorted centres.

    Parameters
    ----------
    centres_m : (n,) array_like of float
        Strictly increasing centres, ``n >= 2``.

    Returns
    -------
    (n,) float64
    """
    c = np.asarray(centres_m, dtype=np.float64)
    if c.ndim != 1 or c.size < 2 or not np.all(np.diff(c) > 0):
        msg = f"centres_m must be 1-D, strictly increasing, n >= 2, got {c.tolist()}."
        raise ValueError(msg)
    gap = np.diff(c)
    wider = np.maximum(np.r_[gap[0], gap], np.r_[gap, gap[-1]])
    return np.asarray(wider / _FWHM_PER_SIGMA)


def normalised_gaussians(
    u: NDArray[np.float64], centres_m: NDArray[np.float64], sigmas_m: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Normalised memberships ``μ_i(u) / Σ_k μ_k(u)``, shape ``(n, n_mf)``.

    Computed with the exponent shifted by its minimum, so they never underflow to 0/0; values
    below 1e-30 are set to 0 (a relative change < 1e-30 that keeps the normal equations free of
    subnormal numbers, on which BLAS is 10–100× slower).
    """
    q = ((u[:, None] - centres_m[None, :]) / sigmas_m[None, :]) ** 2 * 0.5
    q -= q.min(axis=1, keepdims=True)
    m = np.exp(-q)
    m /= m.sum(axis=1, keepdims=True)
    m[m < _MU_FLOOR] = 0.0
    return m


def _rule_outputs(
    mx: NDArray[np.float64],
    my: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    abc: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Output ``f`` and the partial sums ``h_i = Σ_j ν̄_j g_ij`` and ``k_j = Σ_i μ̄_i g_ij``."""
    a, b, c = abc
    h = my @ a.T + x[:, None] * (my @ b.T) + y[:, None] * (my @ c.T)  # (n, n_x)
    f = np.einsum("ni,ni->n", mx, h)
    k = mx @ a + x[:, None] * (mx @ b) + y[:, None] * (mx @ c)  # (n, n_y)
    return f, h, k


def _mf_gradient(
    u: NDArray[np.float64],
    m: NDArray[np.float64],
    partial: NDArray[np.float64],
    f: NDArray[np.float64],
    err: NDArray[np.float64],
    centres: NDArray[np.float64],
    sigmas: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    # ∂f/∂μ_k · μ_k = μ̄_k (h_k − f); ∂μ_k/∂c_k = μ_k (u − c_k)/σ_k², ∂μ_k/∂σ_k = μ_k (u − c_k)²/σ_k³
    d = u[:, None] - centres[None, :]
    g = (-2.0 * err)[:, None] * m * (partial - f[:, None])
    return (g * d).sum(axis=0) / sigmas**2, (g * d**2).sum(axis=0) / sigmas**3


def _error_gradient(
    premise: Premise,
    abc: NDArray[np.float64],
    pts: NDArray[np.float64],
    mx: NDArray[np.float64],
    my: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Residuals ``z − f`` and ``∂E/∂(c_x, σ_x, c_y, σ_y)`` given the normalised memberships."""
    cx, sx, cy, sy = premise
    x, y, z = pts[:, 0], pts[:, 1], pts[:, 2]
    f, h, k = _rule_outputs(mx, my, x, y, abc)
    err = z - f
    gcx, gsx = _mf_gradient(x, mx, h, f, err, cx, sx)
    gcy, gsy = _mf_gradient(y, my, k, f, err, cy, sy)
    return err, np.concatenate([gcx, gsx, gcy, gsy])


def squared_error_gradient(
    premise: tuple[ArrayLike, ArrayLike, ArrayLike, ArrayLike],
    consequents: ArrayLike,
    points_m: ArrayLike,
) -> tuple[float, NDArray[np.float64]]:
    """Squared error ``E = Σ (z − f)²`` and its analytic gradient w.r.t. the premise.

    Parameters
    ----------
    premise : (c_x (n_x,), σ_x (n_x,), c_y (n_y,), σ_y (n_y,)) array_like of float
        Centres and widths (> 0) of the MFs, metres.
    consequents : (3, n_x, n_y) array_like of float
        ``(a, b, c)`` of every rule.
    points_m : (n, 3) array_like of float
        Points (all are used, also outside any universe).

    Returns
    -------
    sse : float
        ``E`` in m².
    gradient : (2 n_x + 2 n_y,) float64
        ``∂E/∂(c_x, σ_x, c_y, σ_y)`` in that order, m.
    """
    cx, sx, cy, sy = (np.asarray(v, dtype=np.float64) for v in premise)
    abc = np.asarray(consequents, dtype=np.float64)
    if cx.ndim != 1 or sx.shape != cx.shape or cy.ndim != 1 or sy.shape != cy.shape:
        msg = (
            "premise must be (c_x, σ_x, c_y, σ_y) with matching 1-D shapes, got "
            f"{cx.shape}, {sx.shape}, {cy.shape}, {sy.shape}."
        )
        raise ValueError(msg)
    if np.any(sx <= 0) or np.any(sy <= 0):
        msg = "premise widths σ_x and σ_y must be > 0."
        raise ValueError(msg)
    if abc.shape != (3, cx.size, cy.size):
        msg = (
            f"consequents must have shape (3, n_x, n_y) = {(3, cx.size, cy.size)}, got {abc.shape}."
        )
        raise ValueError(msg)
    pts = validate_points(points_m)
    mx = normalised_gaussians(pts[:, 0], cx, sx)
    my = normalised_gaussians(pts[:, 1], cy, sy)
    err, grad = _error_gradient((cx, sx, cy, sy), abc, pts, mx, my)
    return float(err @ err), grad


def _first_order_consequents(
    mx: NDArray[np.float64],
    my: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    z: NDArray[np.float64],
    ridge: float,
) -> NDArray[np.float64]:
    """Least-squares ``(3, n_x, n_y)`` consequents ``(a, b, c)`` from normalised memberships.

    ``mx`` ``(n, n_x)`` and ``my`` ``(n, n_y)`` are the normalised memberships of the points
    ``x``, ``y`` ``(n,)`` with targets ``z``; ``ridge`` > 0 is added to the Gram diagonal.
    The design rows ``[W, xW, yW]`` are formed :data:`_CHUNK_ROWS` at a time.
    """
    n_rules = mx.shape[1] * my.shape[1]
    gram = np.zeros((3 * n_rules, 3 * n_rules))
    rhs = np.zeros(3 * n_rules)
    phi = np.empty((min(_CHUNK_ROWS, x.size), 3 * n_rules))  # design rows [W, xW, yW]
    for s in range(0, x.size, _CHUNK_ROWS):
        sl = slice(s, s + _CHUNK_ROWS)
        rows = phi[: x[sl].size]
        w = rows[:, :n_rules].reshape(-1, mx.shape[1], my.shape[1])
        np.multiply(mx[sl, :, None], my[sl, None, :], out=w)
        np.multiply(rows[:, :n_rules], x[sl, None], out=rows[:, n_rules : 2 * n_rules])
        np.multiply(rows[:, :n_rules], y[sl, None], out=rows[:, 2 * n_rules :])
        gram += rows.T @ rows
        rhs += rows.T @ z[sl]
    gram[np.diag_indices_from(gram)] += ridge
    try:
        theta = scipy.linalg.cho_solve(
            scipy.linalg.cho_factor(gram, check_finite=False), rhs.ravel(), check_finite=False
        )
    except np.linalg.LinAlgError as exc:
        msg = "the first-order least-squares system is singular; use ridge > 0."
        raise TrainingError(msg) from exc
    return np.asarray(theta.reshape(3, mx.shape[1], my.shape[1]))
