"""Robust ground surface: an asymmetric M-estimator by iteratively reweighted least squares.

Model. Ground returns scatter symmetrically about the terrain (sensor noise, roughness); returns of
persons, trunks, bushes and walls lie *above* it. With residuals ``r = z − H(x, y)`` against the
current surface and a robust scale ``σ``, each point gets the weight ::

    w(r) = 1                                   for −c·σ ≤ r ≤ c·σ      (ground band, c = 2)
    w(r) = (1 − ((r − cσ) / (t·σ))²)²           for cσ < r < (c + t)·σ  (taper, t = 2)
    w(r) = 0                                   for r ≥ (c + t)·σ       (above ground: no pull)
    w(r) = c·σ / |r|                           for r < −c·σ            (Huber: below ground)

so ground points keep full weight inside the band, points high above the surface lose all pull,
and gross returns below it keep a bounded pull. ``σ`` is estimated from the points *below* the
surface only, which obstacles never reach: for a symmetric noise distribution the median of
``−r`` over ``r < 0`` is ``0.6745 σ`` (Gaussian), hence ``σ = median(−r | r < 0) / 0.6745``,
clipped to ``[min_scale_m, max_scale_m]``. The upper bound (0.2 m, four times the largest
scale on any file of ``../shared/data``, 0.045 m on an airborne survey) is a prior on ground
noise and roughness: without it a scan whose returns are mostly crowns and façades (the rotating
SICK's ``cloud00000.xyz``: ground near the scanner only) settled at ``σ = 4.05 m`` with ``H``
through the trees and no obstacle; with it the iterations find the ground and ``σ`` falls to
6 mm, so the bound shapes the path, not the final scale. The weighted normal equations are
re-solved with the same located points
(:meth:`~fuzzyterrain.fuzzy.normal_equations.NormalEquations.reweighted`) until no consequent
moves by more than ``tol_m`` or ``max_iterations`` is reached. A point is labelled an *obstacle*
when ``r > (c + t)·σ`` at the end (zero weight).

Acceleration. One reweighted solve is a map ``a ↦ g(a)`` whose fixed point is the fit; the
iterations extrapolate it (:func:`~fuzzyterrain.fuzzy._anderson.fixed_point`: type-II Anderson
acceleration, ``depth`` = 2, only once the moves are below 1 cm and shrinking — the first steps
from a start are erratic on real scans, moves of 0.1–0.5 m that grow and shrink, and an
extrapolation of them wandered for 30 iterations where the plain ones settled — with a
safeguard that falls back to the plain step). The fixed point is the same (1e-6 m asserted in
the tests, 1e-10 m measured); the iterations drop from 12 to 4–6 on the simulated scans (with
the start below), and the fit lies within 0.31 mm (0.35 mm on the real scan002) of the fit
iterated to 1e-9 m (``tol_m`` = 5e-4: a stop at a 1 mm move left up to 1.5 mm). ``depth = 0``
gives the plain iterations.

Start. The weights redescend, so the iterations find the ground only from a start near it. Plain
least squares is pulled up by a dense wall or a near person: the wall's foot then lies inside the
band, ``σ`` (from the ground points now below the surface) grows and the band keeps the wall. The
start is instead the *lower envelope*: a Huber fit (``w = min(1, cσ/|r|)``, ``σ`` as above) to one
low point per sub-cell (:meth:`~fuzzyterrain.fuzzy._reweighting.Reweighting.lows`: the
``quantile`` of ``z`` among the points of each of ``subcells × subcells`` parts of every cell).
Obstacles lie above those low points; the Huber fit bounds the pull of sub-cells without ground
(it is iterated to 5 mm or 30 solves only: a start). The envelope lies low by construction (≈ 2 cm
on the simulated scans: the 5 % quantile, and the low side of each sub-cell's terrain), which left
about half the points above the band in the first iterations. It is therefore *lifted* by the
location ``t`` of the ground above it: the same asymmetric estimator for one constant,
``t ← t + Σ w u / Σ w`` with ``u = r − t`` and the weights and ``σ`` of ``u`` as above, on every
``n // 4096``-th residual.
Started at ``t = 0`` (below the walls) with weights that redescend, the lift stays with the ground
even where a wall holds most points, unlike a median of all residuals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import checked_field, validate_fields
from fuzzyterrain._constraints import Integer, Real
from fuzzyterrain._coordinates import real_array
from fuzzyterrain.fuzzy._anderson import fixed_point
from fuzzyterrain.fuzzy._reweighting import Reweighting
from fuzzyterrain.fuzzy._threads import one_blas_thread
from fuzzyterrain.fuzzy.normal_equations import DEFAULT_RIDGE, NormalEquations

__all__ = ["GroundFit", "RobustSettings", "fit_ground"]

_MAD_GAUSS = 0.6744897501960817  # median of |N(0, 1)|
_START_TOL_M = 5e-3  # the start needs no more precision
_START_ITERATIONS = (
    30  # nor more solves (run on to 5 mm, a simulated rock's start led the fit onto its top)
)
_LIFT_SAMPLE = 4096  # residuals the lift of the start is estimated from


@dataclass(frozen=True, slots=True, kw_only=True)
class RobustSettings:
    """Constants of the asymmetric weight function (see the module docstring).

    Parameters
    ----------
    band : float, default 2
        Half-width ``c`` of the full-weight band, in units of ``σ``.
    taper : float, default 2
        Width ``t`` of the taper above the band, in units of ``σ``; obstacles lie above ``c + t``.
    max_iterations : int, default 200
        Reweighted solves at most. Real scans need up to 112 (an airborne survey whose rules
        hold roofs: the fit peels them slowly); a cap of 30 left masked maps 0.1–0.49 m from
        the converged fit on 4 of the 13 shared files (3–5 cm on 4 more).
        :attr:`GroundFit.converged` tells.
    tol_m : float, default 5e-4
        Convergence: largest change of a consequent between iterations, metres.
    subcells : int, default 2
        The lower-envelope start divides each partition cell into ``subcells × subcells`` (finer
        sub-cells far from the scanner often hold only walls or a ceiling).
    quantile : float, default 0.05
        The start fits the ``quantile`` of ``z`` in each sub-cell (a low point, below walls and
        persons, yet not a single multipath return).
    min_scale_m : float, default 1e-3
        Lower bound of ``σ`` (a noise-free scan would otherwise give ``σ = 0``).
    max_scale_m : float, default 0.2
        Upper bound of ``σ`` (module docstring); at least ``min_scale_m``.
    depth : int, default 2
        Anderson acceleration of the iterations: extrapolate from the last ``depth`` steps
        (module docstring); 0 gives the plain iterations.
    """

    band: float = checked_field(2.0, Real(lo=0.5, hi=10.0))
    taper: float = checked_field(2.0, Real(lo=0.5, hi=20.0))
    max_iterations: int = checked_field(200, Integer(lo=1, hi=10_000))
    tol_m: float = checked_field(5e-4, Real(lo=0.0, lo_open=True))
    subcells: int = checked_field(2, Integer(lo=1, hi=1000))
    quantile: float = checked_field(0.05, Real(lo=0.0, hi=1.0))
    min_scale_m: float = checked_field(1e-3, Real(lo=0.0, lo_open=True))
    max_scale_m: float = checked_field(0.2, Real(lo=0.0, lo_open=True))
    depth: int = checked_field(2, Integer(lo=0, hi=20))

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.max_scale_m < self.min_scale_m:
            msg = (
                f"max_scale_m must be at least min_scale_m = {self.min_scale_m:g} m, got "
                f"{self.max_scale_m:g} m (its default is 0.2 m: raise it with min_scale_m)."
            )
            raise ValueError(msg)


@dataclass(frozen=True, slots=True, eq=False)
class GroundFit:
    """Result of :func:`fit_ground`.

    Attributes
    ----------
    consequents : (n_x, n_y) float64
        Ground surface consequents, metres.
    weights : (n,) float64
        Final weight of each point inside the universe (order of the equations' design).
    residuals_m : (n,) float64
        ``z − H`` of each point against the final surface.
    obstacle : (n,) bool
        Points more than ``(band + taper)·σ`` above the surface.
    scale_m : float
        Robust scale ``σ`` of the ground residuals.
    iterations : int
        Reweighted solves done.
    converged : bool
        Whether the consequents moved by less than ``tol_m`` in the last iteration.
    equations : NormalEquations
        The final weighted equations (for smoothing searches and the posterior variance).
    excluded : (n,) bool or None
        The points given as ``excluded`` (weight 0 whatever their residual); None: none.
    """

    consequents: NDArray[np.float64]
    weights: NDArray[np.float64]
    residuals_m: NDArray[np.float64]
    obstacle: NDArray[np.bool_]
    scale_m: float
    iterations: int
    converged: bool
    equations: NormalEquations
    excluded: NDArray[np.bool_] | None = None


def _scale(r: NDArray[np.float64], s: RobustSettings) -> float:
    k = int(np.count_nonzero(r < 0))  # the negative residuals are the k smallest
    if k == 0:
        return s.min_scale_m
    h = k // 2  # the median of r[r < 0], as np.median computes it (one partition: fast)
    part = np.partition(r, h)
    median = float(part[h] if k % 2 else (part[:h].max() + part[h]) / 2)
    return min(max(-median / _MAD_GAUSS, s.min_scale_m), s.max_scale_m)  # median(−r | r < 0)


def _weights(
    r: NDArray[np.float64], sigma: float, s: RobustSettings
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """The weights of the module docstring, and the indices of those off the band (``≠ 1``)."""
    c, t = s.band * sigma, s.taper * sigma
    off = np.flatnonzero(np.abs(r) > c)
    r_off = r[off]
    u = np.clip((r_off - c) / t, 0.0, 1.0)  # 0 below the band (Huber there), 1 above the taper
    w_off = 1.0 - u * u
    w_off *= w_off
    low = r_off < -c
    w_off[low] = c / -r_off[low]
    w = np.ones_like(r)
    w[off] = w_off
    return w, off


def _envelope(
    points: Reweighting, ridge: float, smoothing: float, s: RobustSettings
) -> NDArray[np.float64]:
    """The lower-envelope start: a Huber fit to the low point of each sub-cell."""
    lows = points.lows(s.subcells, s.quantile)
    low = Reweighting(points.partition, lows, points.shift_m)
    a = low.equations(np.ones(lows.z_m.size), np.empty(0, np.intp)).solve(
        ridge=ridge, smoothing=smoothing
    )

    def huber(a: NDArray[np.float64]) -> tuple[NDArray[np.float64], NormalEquations]:
        r = low.residuals(a)
        c = s.band * _scale(r, s)
        off = np.flatnonzero(np.abs(r) > c)
        w = np.ones_like(r)
        w[off] = c / np.abs(r[off])
        eq = low.equations(w, off)
        return eq.solve(ridge=ridge, smoothing=smoothing), eq

    a = fixed_point(huber, a, max(s.tol_m, _START_TOL_M), _START_ITERATIONS, s.depth)[0]
    return a + _lift(points.residuals(a), s)


def _lift(r: NDArray[np.float64], s: RobustSettings) -> float:
    """The location ``t`` of the ground above the envelope: the module docstring's estimator of
    one constant (``t ← t + Σ w u / Σ w``, ``u = r − t``) on a strided sample of the residuals."""
    u = r[:: max(1, r.size // _LIFT_SAMPLE)]
    t = 0.0
    for _ in range(_START_ITERATIONS):
        w, _ = _weights(u - t, _scale(u - t, s), s)
        total = float(w.sum())
        if total <= 0:  # every sampled point far above: nothing to lift to
            break
        step = float(w @ (u - t)) / total
        t += step
        if abs(step) < s.tol_m:
            break
    return t


def fit_ground(
    equations: NormalEquations,
    *,
    ridge: float = DEFAULT_RIDGE,
    smoothing: float = 0.0,
    settings: RobustSettings | None = None,
    start_m: NDArray[np.float64] | None = None,
    excluded: NDArray[np.bool_] | None = None,
) -> GroundFit:
    """Fit the ground surface of the module docstring to the points of ``equations``.

    Parameters
    ----------
    equations : NormalEquations
        Unweighted equations of the training points, built with ``keep_design=True``.
    ridge, smoothing : float
        As for :meth:`NormalEquations.solve`.
    settings : RobustSettings, optional
    start_m : (n_x, n_y) float64, optional
        Consequents to start the iterations from (e.g. a fit at a nearby smoothing weight);
        default the lower envelope of the module docstring.
    excluded : (n,) bool, optional
        Points (in the order of the equations' design) that are no ground whatever their
        residual: weight 0 in every reweighted solve, left out of ``σ`` (e.g. the points on a
        surface too steep to be ground; give ``start_m`` too: the lower envelope is built from
        all points). They are labelled obstacles if they lie above the band like others.

    Returns
    -------
    GroundFit

    Raises
    ------
    TrainingError
        As :meth:`NormalEquations.solve`.
    """
    if not isinstance(equations, NormalEquations):
        msg = f"equations must be NormalEquations, got {type(equations).__name__}."
        raise TypeError(msg)
    if equations.design is None:
        msg = "equations must keep their design (NormalEquations.from_points(keep_design=True))."
        raise ValueError(msg)
    s = RobustSettings() if settings is None else settings
    if not isinstance(s, RobustSettings):
        msg = f"settings must be RobustSettings, got {type(s).__name__}."
        raise TypeError(msg)
    design, part = equations.design, equations.partition
    if start_m is not None:
        a = real_array("start_m", start_m, "elevations in metres")
        if a.shape != part.shape or not np.all(np.isfinite(a)):
            msg = f"start_m must be finite with shape {part.shape}, got shape {a.shape}."
            raise ValueError(msg)
    points = Reweighting(part, design, equations.shift_m, equations._unit_sums)  # cell order
    ex = None if excluded is None else np.array(excluded)  # a copy: GroundFit keeps it
    if ex is not None and (ex.dtype != np.bool_ or ex.shape != (design.cell.size,)):
        msg = (
            f"excluded must be a bool array of shape ({design.cell.size},) (one per point), "
            f"got {ex.dtype} of shape {ex.shape}."
        )
        raise ValueError(msg)
    out = np.zeros(0, dtype=np.intp) if ex is None else np.flatnonzero(ex[design._order])
    keep = np.ones(design.cell.size, dtype=bool)  # cell order
    keep[out] = False

    def scale(r: NDArray[np.float64]) -> float:  # σ of the points not excluded
        return _scale(r[keep] if out.size else r, s)

    def weights(
        r: NDArray[np.float64], sigma: float
    ) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
        w, off = _weights(r, sigma, s)
        if not out.size:
            return w, off
        w[out] = 0.0
        return w, np.union1d(off, out)

    def irls(a: NDArray[np.float64]) -> tuple[NDArray[np.float64], NormalEquations]:
        r = points.residuals(a)
        eq = points.equations(*weights(r, scale(r)))
        return eq.solve(ridge=ridge, smoothing=smoothing), eq

    with one_blas_thread():  # once for all solves (each would limit BLAS again)
        if start_m is None:
            a = _envelope(points, ridge, smoothing, s)
        a, eq, iterations, converged = fixed_point(irls, a, s.tol_m, s.max_iterations, s.depth)
    r = points.residuals(a)
    sigma = scale(r)
    w, _ = weights(r, sigma)
    r, w = points.in_design_order(r), points.in_design_order(w)
    obstacle = r > (s.band + s.taper) * sigma
    return GroundFit(a, w, r, obstacle, sigma, iterations, converged, eq, ex)
