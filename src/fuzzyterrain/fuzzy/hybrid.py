"""Hybrid learning of the zero-order model: LSE consequents + gradient steps on the SFP peaks.

The optional alternative to the default exact least squares with fixed peaks (``--train hybrid``).
Each epoch, as MATLAB's ``anfis``: (1) the consequents by least squares on the current partition
(:class:`~fuzzyterrain.fuzzy.normal_equations.NormalEquations`, as
:func:`~fuzzyterrain.fuzzy.training.fit_elevation`), (2) the training RMSE, (3) one step of
Euclidean length ``step`` against the gradient of the squared error ``E = Σ (z − H)²`` with
respect to the *interior* peaks of both partitions, (4) the step-size rules of
:mod:`fuzzyterrain.fuzzy.step_rule`. The ends of each universe stay
fixed and the peaks are projected back (Euclidean projection, pool-adjacent-violators) onto
``f_{i+1} − f_i ≥ min_gap``, so the partition stays a standard fuzzy partition of the same
universe. The surface of the epoch with the lowest training RMSE is returned; epoch 0 is the
fixed-peak least-squares fit, so hybrid learning never returns a worse training RMSE. The LSE step
centres the elevations (ridge toward their mean) and the gradient depends on differences of
consequents and peaks only, so translating points and peaks translates the result.

Gradient (points in interval ``[f_k, f_{k+1}]`` of x with weight ``w = (x − f_k) / Δ``, and
``h_i = Σ_j ν_j(y) a_ij``)::

    ∂H/∂f_k = (h_{k+1} − h_k)(w − 1)/Δ,    ∂H/∂f_{k+1} = −(h_{k+1} − h_k) w/Δ,

and likewise for the y peaks. The smoothing penalty of the LSE step (if any) is not part of ``E``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._constraints import Integer, Real
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.normal_equations import DEFAULT_RIDGE, NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition, checked_partition
from fuzzyterrain.fuzzy.step_rule import (
    DEFAULT_DECREASE_RATE,
    DEFAULT_INCREASE_RATE,
    DEFAULT_INITIAL_STEP,
    StepState,
    TrainingHistory,
    check_step_rates,
    update_step,
)
from fuzzyterrain.fuzzy.sugeno import SugenoSurface, activations, combine
from fuzzyterrain.fuzzy.training import validate_points

__all__ = ["HybridFit", "fit_elevation_hybrid", "peak_gradient", "project_peaks"]


@dataclass(frozen=True, slots=True, eq=False)
class HybridFit:
    """Result of :func:`fit_elevation_hybrid`.

    Parameters
    ----------
    surface : SugenoSurface
        The surface (moved peaks and their LSE consequents) of the best epoch.
    history : TrainingHistory
        RMSE and step per epoch, best epoch, training time.
    """

    surface: SugenoSurface
    history: TrainingHistory


def _pava(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """Least-squares non-decreasing fit (pool adjacent violators, equal weights)."""
    means: list[float] = []
    sizes: list[int] = []
    for v in values.tolist():
        means.append(v)
        sizes.append(1)
        while len(means) > 1 and means[-2] > means[-1]:
            m2, s2 = means.pop(), sizes.pop()
            m1, s1 = means.pop(), sizes.pop()
            means.append((m1 * s1 + m2 * s2) / (s1 + s2))
            sizes.append(s1 + s2)
    return np.repeat(np.array(means), sizes)


def project_peaks(peaks_m: ArrayLike, min_gap_m: float) -> NDArray[np.float64]:
    """Nearest peaks (Euclidean) with the same ends and every gap ``>= min_gap_m``.

    Parameters
    ----------
    peaks_m : (n,) array_like of float
        Candidate peaks, ``n >= 2``; the first and last are kept as they are.
    min_gap_m : float
        Minimum gap, ``0 < min_gap_m <= (peaks[-1] - peaks[0]) / (n - 1)``.

    Returns
    -------
    (n,) float64
        Strictly increasing peaks (each gap at least ``min_gap_m``, up to rounding).
    """
    p = np.asarray(peaks_m, dtype=np.float64)
    if p.ndim != 1 or p.size < 2 or not np.all(np.isfinite(p)):
        msg = f"peaks_m must be 1-D, finite, with n >= 2, got shape {p.shape}."
        raise ValueError(msg)
    n = p.size
    span = float(p[-1] - p[0])
    if not span > 0:
        msg = f"peaks_m must end above where they start (the ends are kept), got {p.tolist()}."
        raise ValueError(msg)
    min_gap_m = Real(lo=0.0, lo_open=True).check("min_gap_m", min_gap_m)
    if not (n - 1) * min_gap_m <= span:
        msg = (
            f"min_gap_m must be in (0, {span / (n - 1):g}] for these {n} peaks, got {min_gap_m!r}."
        )
        raise ValueError(msg)
    if n == 2:
        return p.copy()
    shift = np.arange(n) * float(min_gap_m)
    v = p - shift  # the gaps constraint becomes v non-decreasing between the fixed ends
    inner = np.clip(_pava(v[1:-1]), v[0], v[-1])
    return np.concatenate([p[:1], inner + shift[1:-1], p[-1:]])


def peak_gradient(
    surface: SugenoSurface, points_m: ArrayLike
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Squared error of a surface on points and its gradient w.r.t. all peaks.

    Parameters
    ----------
    surface : SugenoSurface
    points_m : (n, 3) array_like of float
        Points outside the universe are ignored.

    Returns
    -------
    sse : float
        ``E = Σ (z − H)²``, m².
    grad_x : (n_x,) float64
        ``∂E/∂f`` for the x peaks (ends included), m.
    grad_y : (n_y,) float64
        ``∂E/∂g`` for the y peaks, m.
    """
    if not isinstance(surface, SugenoSurface):
        msg = f"surface must be a SugenoSurface, got {type(surface).__name__}."
        raise TypeError(msg)
    pts = validate_points(points_m)
    part = surface.partition
    pts = pts[part.contains(pts[:, 0], pts[:, 1])]
    act = activations(part, pts[:, 0], pts[:, 1])
    err = pts[:, 2] - combine(act, surface.consequents)
    a = surface.consequents
    ix, iy, wx, wy = act.ix, act.iy, act.wx, act.wy
    # h: x-direction rule outputs at the point's y; k: y-direction ones at its x.
    h_lo = (1 - wy) * a[ix, iy] + wy * a[ix, iy + 1]
    h_hi = (1 - wy) * a[ix + 1, iy] + wy * a[ix + 1, iy + 1]
    k_lo = (1 - wx) * a[ix, iy] + wx * a[ix + 1, iy]
    k_hi = (1 - wx) * a[ix, iy + 1] + wx * a[ix + 1, iy + 1]
    grads: list[NDArray[np.float64]] = []
    for peaks, idx, w, lo, hi in (
        (part.x.peaks_m, ix, wx, h_lo, h_hi),
        (part.y.peaks_m, iy, wy, k_lo, k_hi),
    ):
        g_dh = -2.0 * err * (hi - lo) / (peaks[idx + 1] - peaks[idx])
        g = np.bincount(idx, weights=g_dh * (w - 1.0), minlength=peaks.size)
        g += np.bincount(idx + 1, weights=-g_dh * w, minlength=peaks.size)
        grads.append(np.asarray(g, dtype=np.float64))
    return float(err @ err), grads[0], grads[1]


def fit_elevation_hybrid(
    points_m: ArrayLike,
    partition: UnevenPartition,
    *,
    epochs: int = 10,
    ridge: float = DEFAULT_RIDGE,
    smoothing: float = 0.0,
    initial_step: float = DEFAULT_INITIAL_STEP,
    increase_rate: float = DEFAULT_INCREASE_RATE,
    decrease_rate: float = DEFAULT_DECREASE_RATE,
    min_gap_fraction: float = 0.1,
) -> HybridFit:
    """Fit the zero-order surface with hybrid learning of the interior peaks.

    Parameters
    ----------
    points_m : (n, 3) array_like of float
        Training points; points outside the universe are ignored.
    partition : UnevenPartition
        Initial rule structure; its universe (end peaks) stays fixed.
    epochs : int, default 10
        Number of epochs (>= 1); ``epochs=1`` is :func:`~fuzzyterrain.fuzzy.training.fit_elevation`.
    ridge, smoothing : float
        Of the least-squares step in every epoch (:meth:`NormalEquations.solve`).
    initial_step, increase_rate, decrease_rate : float
        Step-size rules (MATLAB defaults 0.01 m, 1.1, 0.9).
    min_gap_fraction : float, default 0.1
        Minimum gap between neighbouring peaks, as a fraction of the smallest initial gap of
        that variable (in (0, 1]).

    Returns
    -------
    HybridFit

    Raises
    ------
    TrainingError
        If no point lies in the universe.
    """
    t_start = time.perf_counter()
    checked_partition(partition)
    epochs = Integer(lo=1).check("epochs", epochs)
    check_step_rates(initial_step, increase_rate, decrease_rate)
    min_gap_fraction = Real(lo=0.0, lo_open=True, hi=1.0).check(
        "min_gap_fraction", min_gap_fraction
    )
    pts = validate_points(points_m)
    pts = pts[partition.contains(pts[:, 0], pts[:, 1])]
    if pts.shape[0] == 0:
        msg = f"no training point inside the universe {partition.bounds_m} (x0, x1, y0, y1) m."
        raise TrainingError(msg)
    x, y, z = (np.ascontiguousarray(c) for c in pts.T)
    px, py = partition.x.peaks_m.copy(), partition.y.peaks_m.copy()
    gap_x = min_gap_fraction * float(np.diff(px).min())
    gap_y = min_gap_fraction * float(np.diff(py).min())
    state = StepState(float(initial_step))
    rmse, steps = np.empty(epochs), np.empty(epochs)
    surfaces: list[SugenoSurface] = []
    for i in range(epochs):
        part = UnevenPartition.from_peaks(px, py)
        equations = NormalEquations.from_points(part, x, y, z, keep_design=False)
        surface = SugenoSurface(part, equations.solve(ridge=ridge, smoothing=smoothing))
        sse, gx, gy = peak_gradient(surface, pts)
        rmse[i] = math.sqrt(sse / pts.shape[0])
        surfaces.append(surface)
        grad = np.concatenate([gx[1:-1], gy[1:-1]])
        steps[i] = state.step
        norm = float(np.linalg.norm(grad))
        if norm > 0:
            delta = -state.step * grad / norm
            nx_inner = px.size - 2
            px = project_peaks(np.r_[px[0], px[1:-1] + delta[:nx_inner], px[-1]], gap_x)
            py = project_peaks(np.r_[py[0], py[1:-1] + delta[nx_inner:], py[-1]], gap_y)
        state = update_step(
            rmse[: i + 1], state, increase_rate=increase_rate, decrease_rate=decrease_rate
        )
    best = int(np.argmin(rmse))  # the first epoch on ties
    history = TrainingHistory(
        rmse_m=rmse, step=steps, best_epoch=best, fit_time_s=time.perf_counter() - t_start
    )
    return HybridFit(surface=surfaces[best], history=history)
