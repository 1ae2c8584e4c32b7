"""The fit of one candidate rule structure and its held-out score (helper of ``structure``).

A candidate is a pair of peak lists. Its weighted least-squares fit (smoothing 0, ridge toward the
weighted mean, as :meth:`~fuzzyterrain.fuzzy.normal_equations.NormalEquations.solve`) is scored by
exact leave-one-out cross-validation: for a linear smoother the residual of point ``i`` fitted
without it is ``r_i / (1 − h_i)`` with the leverage ``h_i = w_i φ_iᵀ (G + ridge·I)⁻¹ φ_i``, so ::

    score = Σ v_i (r_i / (1 − h_i))² / Σ v_i

(``v`` the score weights, default the fit weights ``w``) is the mean squared error at points the
fit did not see, without refitting. A point that alone determines its rules (``h → 1``) gets a
huge held-out residual, so structures with rules resting on a handful of points score badly
(generalised cross-validation, which averages the leverages, misses exactly those). The normal
equations are accumulated straight from the per-axis locations of the points (ten ``bincount``
calls of the corner-strength products), which a search reuses for the axis a candidate keeps.
"""

from __future__ import annotations

from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import lapack

from fuzzyterrain.fuzzy.partition import TriangularPartition

_MIN_LEAVE_OUT = 1e-9  # least 1 - h of a point (h -> 1: the point alone sets its rules)

__all__ = ["AxisLocation", "CandidateFit", "fit_candidate", "locate_axis", "one_blas_thread"]


def one_blas_thread() -> AbstractContextManager[Any]:
    """Limit BLAS to one thread while it lasts, if threadpoolctl is installed.

    The candidate systems are small (``R <= 2000``): threaded BLAS only adds synchronisation,
    which on a busy 2-core machine made a 143-parameter search take 24 s instead of 0.7 s.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return nullcontext()
    limit: AbstractContextManager[Any] = threadpool_limits(limits=1, user_api="blas")
    return limit


@dataclass(frozen=True, slots=True, eq=False)
class AxisLocation:
    """Points located on the peaks of one axis.

    Attributes
    ----------
    peaks_m : (n,) float64
    index : (N,) intp
        Interval ``i`` of each point, ``peaks[i] <= u <= peaks[i+1]``.
    weight : (N,) float64
        Membership of the upper peak of the interval.
    """

    peaks_m: NDArray[np.float64]
    index: NDArray[np.intp]
    weight: NDArray[np.float64]


def locate_axis(peaks_m: NDArray[np.float64], u_m: NDArray[np.float64]) -> AxisLocation:
    """Locate ``u_m`` (all inside ``[peaks[0], peaks[-1]]``) on strictly increasing peaks."""
    index, weight, _ = TriangularPartition(peaks_m).locate(u_m)
    return AxisLocation(np.asarray(peaks_m, dtype=np.float64), index, weight)


@dataclass(frozen=True, slots=True, eq=False)
class CandidateFit:
    """The fit of one structure: consequents ``(n_x, n_y)``, residuals ``(N,)``, the
    leave-one-out score (m²) and the trace of the hat matrix."""

    consequents: NDArray[np.float64]
    residuals_m: NDArray[np.float64]
    loo_m2: float
    effective_parameters: float


def fit_candidate(
    x: AxisLocation,
    y: AxisLocation,
    z_m: NDArray[np.float64],
    weights: NDArray[np.float64],
    *,
    ridge: float,
    score_weights: NDArray[np.float64] | None = None,
) -> CandidateFit:
    """Weighted least-squares fit of the structure ``x.peaks × y.peaks`` and its held-out score.

    ``z_m`` and ``weights`` are ``(N,)`` (weights ``>= 0`` with a positive sum); ``ridge > 0``.
    """
    nx, ny = x.peaks_m.size, y.peaks_m.size
    n_rules = nx * ny
    base = x.index * ny + y.index
    rules = (base, base + 1, base + ny, base + ny + 1)
    ux, uy = 1.0 - x.weight, 1.0 - y.weight
    strength = (ux * uy, ux * y.weight, x.weight * uy, x.weight * y.weight)
    w_sum = float(weights.sum())
    mean = float(weights @ z_m) / w_sum
    zc = weights * (z_m - mean)
    rhs = sum(
        np.bincount(r, s * zc, minlength=n_rules) for s, r in zip(strength, rules, strict=True)
    )
    # the 10 corner pairs (k <= m): flat G index and strength product of every point, (10, N)
    pairs = [(k, m) for k in range(4) for m in range(k, 4)]
    flat = np.stack([rules[k] * n_rules + rules[m] for k, m in pairs])
    product = np.stack([strength[k] * strength[m] for k, m in pairs])
    off = np.array([k != m for k, m in pairs])
    upper = np.bincount(flat[off].ravel(), (product[off] * weights).ravel(), n_rules * n_rules)
    diag = np.bincount(flat[~off].ravel(), (product[~off] * weights).ravel(), n_rules * n_rules)
    upper = upper.reshape(n_rules, n_rules)
    system = np.asarray(diag.reshape(n_rules, n_rules) + upper + upper.T, dtype=np.float64)
    system[np.diag_indices(n_rules)] += ridge
    factor, info = lapack.dpotrf(system, lower=True)
    if info != 0:  # cannot happen for ridge > 0 and finite data; kept for a clear failure
        msg = f"the least-squares system of a {nx} x {ny} candidate is not positive definite."
        raise ArithmeticError(msg)
    a, _ = lapack.dpotrs(factor, rhs, lower=True)
    inverse, _ = lapack.dpotri(factor, lower=True)
    inverse = np.tril(inverse) + np.tril(inverse, -1).T
    trace = n_rules - ridge * float(np.trace(inverse))
    a = np.asarray(a) + mean
    fitted = sum(s * a[r] for s, r in zip(strength, rules, strict=True))
    residuals = np.asarray(z_m - fitted, dtype=np.float64)
    leverage = np.einsum("p,pn->n", np.where(off, 2.0, 1.0), product * inverse.take(flat))
    leverage *= weights
    loo = residuals / np.maximum(1.0 - leverage, _MIN_LEAVE_OUT)
    v = weights if score_weights is None else score_weights
    score = float(v @ (loo * loo)) / float(v.sum())
    return CandidateFit(a.reshape(nx, ny), residuals, score, trace)
