"""Rule structure chosen from the data: MFs per axis and free peak positions, scored by GCV.

The paper fixes the structure ((2k+1) × (k+1) MFs with the peaks of eq. 3) and leaves
"fuzzy identification with no predefined structure" to future work. :func:`search_structure`
chooses it from the training points, on the universe of a reference partition:

1. *Greedy refinement.* Start from a coarse uniform grid (3 × 2 MFs). At each step, for each axis,
   take the :data:`CANDIDATE_INTERVALS` intervals between neighbouring peaks with the largest
   residual energy (``Σ w r²`` of the points in the interval, ``r`` the residuals of the current
   fit) and propose a new peak at the interval's midpoint and at its residual-energy centroid
   (kept at least a quarter of the interval from either end). Every proposal is fitted and
   scored; the best is kept if it lowers the score by at least :data:`MIN_GAIN` (relative).
   The search stops when no insertion helps that much, when the next one would exceed the
   parameter budget, or when the target RMSE is met.
2. *Sweeps.* Uniform grids with the largest MF counts in the budget (cells no more than 3 times
   more elongated than the box's) and, on a front or around box, the paper's eq. 3 family with
   the largest ``k`` in the budget and the expansion ratios :data:`R_SWEEP`; the reference
   partition itself when it fits the budget.

The score is the generalised cross-validation (GCV) estimate of the weighted mean squared
prediction error of the least-squares fit (:mod:`~fuzzyterrain.fuzzy._structure_fit`), never the
training error: an insertion that only fits noise raises it. Without a target the chosen
structure is the candidate with the lowest score in the budget; with ``target_rmse_m`` it is the
smallest candidate whose ``sqrt(GCV)`` meets the target (the lowest score if none does).
Parameters are counted as the paper does (:attr:`UnevenPartition.n_parameters
<fuzzyterrain.fuzzy.partition.UnevenPartition.n_parameters>`: ``n_x n_y + n_x + n_y``, 143 for
15 × 8). Every candidate is an SFP on the same universe, with strictly increasing peaks.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import integer, real
from fuzzyterrain._limits import (
    DEFAULT_RIDGE,
    MAX_STRUCTURE_PARAMETERS,
    MIN_STRUCTURE_PARAMETERS,
)
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy._structure_fit import (
    AxisLocation,
    fit_candidate,
    locate_axis,
    one_blas_thread,
)
from fuzzyterrain.fuzzy.partition import UnevenPartition, uneven_peaks
from fuzzyterrain.fuzzy.training import validate_points

__all__ = [
    "CANDIDATE_INTERVALS",
    "MAX_STRUCTURE_PARAMETERS",
    "MIN_GAIN",
    "MIN_STRUCTURE_PARAMETERS",
    "R_SWEEP",
    "StructureCandidate",
    "StructureSearch",
    "raw_shares",
    "search_structure",
]

CANDIDATE_INTERVALS = 2
"""Intervals per axis, by residual energy, that get a proposed peak at each step."""
MIN_GAIN = 1e-3
"""Least relative decrease of the score for which an insertion is kept."""
R_SWEEP = (1.1, 1.2, 1.3, 1.45, 1.6, 2.0)
"""Expansion ratios of the eq. 3 sweep."""
_START = (3, 2)


def n_parameters(nx: int, ny: int) -> int:
    """Parameters of an ``nx × ny`` structure as the paper counts them."""
    return nx * ny + nx + ny


@dataclass(frozen=True, slots=True)
class StructureCandidate:
    """One structure the search scored.

    Attributes
    ----------
    x_peaks_m, y_peaks_m : tuple of float
        Strictly increasing peaks.
    parameters : int
    gcv_m2 : float
        GCV score (weighted mean squared prediction error), m².
    source : str
        ``"start"``, ``"insert x 1.23"`` (greedy step), ``"uniform 9x5"``, ``"eq3 k=7 r=1.3"``
        or ``"reference"``.
    """

    x_peaks_m: tuple[float, ...]
    y_peaks_m: tuple[float, ...]
    parameters: int
    gcv_m2: float
    source: str

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_x, n_y)`` MFs."""
        return (len(self.x_peaks_m), len(self.y_peaks_m))

    @property
    def rmse_estimate_m(self) -> float:
        """``sqrt(GCV)``: the predicted RMSE at new points, metres."""
        return math.sqrt(self.gcv_m2)

    def partition(self) -> UnevenPartition:
        """The rule structure."""
        return UnevenPartition.from_peaks(self.x_peaks_m, self.y_peaks_m)


@dataclass(frozen=True, slots=True, eq=False)
class StructureSearch:
    """Result of :func:`search_structure`.

    Attributes
    ----------
    partition : UnevenPartition
        The chosen structure.
    chosen : StructureCandidate
    candidates : tuple of StructureCandidate
        Everything scored, in order (greedy proposals, then the sweeps).
    path : tuple of int
        Indices into ``candidates`` of the start and the kept insertions.
    stop_reason : str
        Why the greedy refinement stopped.
    max_parameters : int
    target_rmse_m : float or None
    time_s : float
        Wall time of the search.
    """

    partition: UnevenPartition
    chosen: StructureCandidate
    candidates: tuple[StructureCandidate, ...]
    path: tuple[int, ...]
    stop_reason: str
    max_parameters: int
    target_rmse_m: float | None
    time_s: float

    def best_within(self, max_parameters: int) -> StructureCandidate:
        """The lowest-scoring candidate with at most ``max_parameters`` (the refinement of a
        larger budget passes through the smaller structures first)."""
        limit = integer("max_parameters", max_parameters, lo=MIN_STRUCTURE_PARAMETERS)
        fits = [c for c in self.candidates if c.parameters <= limit]
        if not fits:
            msg = f"no candidate has at most {limit} parameters (smallest: {self._smallest})."
            raise ValueError(msg)
        return min(fits, key=lambda c: c.gcv_m2)

    @property
    def _smallest(self) -> int:
        return min(c.parameters for c in self.candidates)

    def summary(self) -> dict[str, Any]:
        """JSON-ready record of the search (``summary.json``'s ``structure_search``)."""
        return {
            "criterion": "gcv",
            "max_parameters": self.max_parameters,
            "target_rmse_m": self.target_rmse_m,
            "chosen": _record(self.chosen),
            "stop_reason": self.stop_reason,
            "path": [self.candidates[i].source for i in self.path],
            "candidates_tried": len(self.candidates),
            "candidates": [
                {k: v for k, v in _record(c).items() if not k.endswith("peaks_m")}
                for c in self.candidates
            ],
            "search_time_s": self.time_s,
        }


def _record(c: StructureCandidate) -> dict[str, Any]:
    return {
        "source": c.source,
        "rule_grid": f"{c.shape[0]}x{c.shape[1]}",
        "parameters": c.parameters,
        "gcv_m2": c.gcv_m2,
        "rmse_estimate_m": c.rmse_estimate_m,
        "x_peaks_m": list(c.x_peaks_m),
        "y_peaks_m": list(c.y_peaks_m),
    }


class _Scorer:
    """Fits and records candidates on fixed training data."""

    def __init__(
        self,
        x: NDArray[np.float64],
        y: NDArray[np.float64],
        z: NDArray[np.float64],
        w: NDArray[np.float64],
        v: NDArray[np.float64] | None,
        ridge: float,
    ) -> None:
        self.x, self.y, self.z, self.w, self.v, self.ridge = x, y, z, w, v, ridge
        self.candidates: list[StructureCandidate] = []

    def score(
        self, xl: AxisLocation, yl: AxisLocation, source: str
    ) -> tuple[StructureCandidate, NDArray[np.float64]]:
        fit = fit_candidate(xl, yl, self.z, self.w, ridge=self.ridge, score_weights=self.v)
        px, py = xl.peaks_m, yl.peaks_m
        cand = StructureCandidate(
            tuple(px.tolist()),
            tuple(py.tolist()),
            n_parameters(px.size, py.size),
            fit.gcv_m2,
            source,
        )
        self.candidates.append(cand)
        return cand, fit.residuals_m

    def peaks(self, px: NDArray[np.float64], py: NDArray[np.float64], source: str) -> None:
        self.score(locate_axis(px, self.x), locate_axis(py, self.y), source)


def _proposals(
    loc: AxisLocation, energy_w: NDArray[np.float64], u: NDArray[np.float64]
) -> list[float]:
    """New peak positions in the intervals of largest residual energy (see the module doc)."""
    peaks = loc.peaks_m
    n_int = peaks.size - 1
    energy = np.bincount(loc.index, energy_w, minlength=n_int)
    moment = np.bincount(loc.index, energy_w * u, minlength=n_int)
    min_width = 1e-6 * float(peaks[-1] - peaks[0])
    out: list[float] = []
    for i in np.argsort(-energy, kind="stable")[:CANDIDATE_INTERVALS]:
        lo, hi = float(peaks[i]), float(peaks[i + 1])
        width = hi - lo
        if energy[i] <= 0 or width < 4 * min_width:
            continue
        mid = 0.5 * (lo + hi)
        centroid = min(max(float(moment[i] / energy[i]), lo + width / 4), hi - width / 4)
        out.append(mid)
        if abs(centroid - mid) > width / 8:
            out.append(centroid)
    return out


def _greedy(
    s: _Scorer, bounds: tuple[float, float, float, float], budget: int, target: float | None
) -> tuple[list[int], str]:
    x0, x1, y0, y1 = bounds
    shape = _START if n_parameters(*_START) <= budget else (2, 2)
    xl = locate_axis(np.linspace(x0, x1, shape[0]), s.x)
    yl = locate_axis(np.linspace(y0, y1, shape[1]), s.y)
    current, resid = s.score(xl, yl, "start")
    path = [len(s.candidates) - 1]
    while True:
        if target is not None and current.rmse_estimate_m <= target:
            return path, f"target met: sqrt(GCV) {current.rmse_estimate_m:.4g} m"
        nx, ny = xl.peaks_m.size, yl.peaks_m.size
        energy_w = (s.w if s.v is None else s.v) * resid * resid
        best: tuple[StructureCandidate, NDArray[np.float64], AxisLocation, AxisLocation] | None
        best = None
        for axis, loc, u in (("x", xl, s.x), ("y", yl, s.y)):
            if n_parameters(nx + (axis == "x"), ny + (axis == "y")) > budget:
                continue
            for pos in _proposals(loc, energy_w, u):
                new = locate_axis(np.sort(np.append(loc.peaks_m, pos)), u)
                pair = (new, yl) if axis == "x" else (xl, new)
                cand, r = s.score(*pair, f"insert {axis} {pos:.6g}")
                if best is None or cand.gcv_m2 < best[0].gcv_m2:
                    best = (cand, r, *pair)
        if best is None:
            return path, "parameter budget reached"
        if not best[0].gcv_m2 < (1 - MIN_GAIN) * current.gcv_m2:
            return path, f"no insertion lowers the score by {MIN_GAIN:g} or more"
        current, resid, xl, yl = best
        path.append(s.candidates.index(current))


def _sweeps(s: _Scorer, reference: UnevenPartition, budget: int) -> None:
    x0, x1, y0, y1 = reference.bounds_m
    aspect = (x1 - x0) / (y1 - y0)
    for nx in range(2, budget):
        ny = (budget - nx) // (nx + 1)
        if ny < 2:
            break
        if 1 / 3 <= ((ny - 1) * aspect) / (nx - 1) <= 3:
            s.peaks(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny), f"uniform {nx}x{ny}")
    front = math.isclose(x0, -x1) and y0 == 0 and math.isclose(x1, y1)
    around = math.isclose(x0, -x1) and math.isclose(y0, -y1) and math.isclose(x1, y1)
    if front or around:
        ky = 2 if around else 1
        k = max(
            (k for k in range(1, 1001) if n_parameters(2 * k + 1, ky * k + 1) <= budget), default=0
        )
        for r in R_SWEEP if k else ():
            if r ** max(k - 1, 1) > 1e9:
                continue
            px = uneven_peaks(k, r, x1, symmetric=True)
            s.peaks(
                px, px if around else uneven_peaks(k, r, x1, symmetric=False), f"eq3 k={k} r={r:g}"
            )
    if reference.n_parameters <= budget:
        s.peaks(reference.x.peaks_m, reference.y.peaks_m, "reference")


def search_structure(
    points_m: ArrayLike,
    reference: UnevenPartition,
    *,
    max_parameters: int | None = None,
    target_rmse_m: float | None = None,
    weights: ArrayLike | None = None,
    score_weights: ArrayLike | None = None,
    ridge: float = DEFAULT_RIDGE,
) -> StructureSearch:
    """Choose the rule structure of the module docstring from training points.

    Parameters
    ----------
    points_m : (n, 3) array_like of float
        Training points (x, y, z, metres); those outside the universe are ignored.
    reference : UnevenPartition
        Gives the universe (its bounds); also a candidate when it fits the budget.
    max_parameters : int, optional
        Budget, ``8 <= max_parameters <= 2000`` (paper's count); default the reference's
        parameters, or :data:`MAX_STRUCTURE_PARAMETERS` with a ``target_rmse_m``.
    target_rmse_m : float, optional
        Stop refining once ``sqrt(GCV)`` is at most this (finite, > 0); choose the smallest
        candidate that meets it.
    weights : (n,) array_like of float, optional
        Finite weights ``>= 0`` of the points (e.g. a robust fit's, 0 on obstacles); default 1.
    score_weights : (n,) array_like of float, optional
        Finite weights ``>= 0`` of the points in the score and the residual energy only (e.g.
        :func:`raw_shares`, so the score estimates the RMSE over all raw returns); default
        ``weights``.
    ridge : float, default 1e-6
        Ridge of every candidate fit, ``> 0``.

    Returns
    -------
    StructureSearch

    Raises
    ------
    TrainingError
        When no point with a positive weight lies in the universe.
    """
    t0 = time.perf_counter()
    if not isinstance(reference, UnevenPartition):
        msg = f"reference must be an UnevenPartition, got {type(reference).__name__}."
        raise TypeError(msg)
    pts = validate_points(points_m)
    budget = _budget(reference, max_parameters, target_rmse_m)
    target = (
        None
        if target_rmse_m is None
        else real("target_rmse_m", target_rmse_m, lo=0.0, lo_open=True)
    )
    ridge = real("ridge", ridge, lo=0.0, lo_open=True)
    w = np.ones(pts.shape[0]) if weights is None else np.asarray(weights, dtype=np.float64)
    if w.shape != (pts.shape[0],) or not (np.isfinite(w).all() and (w >= 0).all()):
        msg = f"weights must be {pts.shape[0]} finite values >= 0, got shape {w.shape}."
        raise ValueError(msg)
    inside = reference.contains(pts[:, 0], pts[:, 1]) & (w > 0)
    if not inside.any():
        msg = "no training point with a weight > 0 lies inside the universe."
        raise TrainingError(msg)
    x, y, z = (np.ascontiguousarray(c) for c in pts[inside].T)
    v = None
    if score_weights is not None:
        v = np.asarray(score_weights, dtype=np.float64)
        if v.shape != w.shape or not (np.isfinite(v).all() and (v >= 0).all()):
            msg = f"score_weights must be {w.size} finite values >= 0, got shape {v.shape}."
            raise ValueError(msg)
        v = np.ascontiguousarray(v[inside])
        if not v.sum() > 0:
            msg = "score_weights must be > 0 for some training point in the universe."
            raise TrainingError(msg)
    s = _Scorer(x, y, z, np.ascontiguousarray(w[inside]), v, ridge)
    with one_blas_thread():
        path, reason = _greedy(s, reference.bounds_m, budget, target)
        if target is None:
            _sweeps(s, reference, budget)
        elif reference.n_parameters <= budget:
            s.peaks(reference.x.peaks_m, reference.y.peaks_m, "reference")
    if target is None:
        chosen = min(s.candidates, key=lambda c: c.gcv_m2)
    else:
        met = [c for c in s.candidates if c.rmse_estimate_m <= target]
        pool = met or s.candidates
        chosen = min(pool, key=lambda c: (c.parameters, c.gcv_m2) if met else c.gcv_m2)
    return StructureSearch(
        chosen.partition(),
        chosen,
        tuple(s.candidates),
        tuple(path),
        reason,
        budget,
        target,
        time.perf_counter() - t0,
    )


def _budget(reference: UnevenPartition, max_parameters: int | None, target: float | None) -> int:
    if max_parameters is None:
        if target is None:
            return min(
                max(reference.n_parameters, MIN_STRUCTURE_PARAMETERS), MAX_STRUCTURE_PARAMETERS
            )
        return MAX_STRUCTURE_PARAMETERS
    return integer(
        "max_parameters", max_parameters, lo=MIN_STRUCTURE_PARAMETERS, hi=MAX_STRUCTURE_PARAMETERS
    )


def raw_shares(train_m: ArrayLike, raw_m: ArrayLike) -> NDArray[np.float64]:
    """How many of the raw returns lie nearer (in XY) to each training point than to any other.

    The paper's objective is the RMSE over all raw returns; a spherical sample under-represents
    where they are dense. These counts, as ``score_weights`` of :func:`search_structure`, make the
    score estimate that objective. Only the returns' positions are used, never their elevations.

    Parameters
    ----------
    train_m : (n, 2) or (n, 3) array_like of float
        Training points (``n >= 1``).
    raw_m : (m, 2) or (m, 3) array_like of float
        Raw returns.

    Returns
    -------
    (n,) float64
        Counts (they sum to ``m``).
    """
    from scipy.spatial import cKDTree

    t, r = (np.asarray(a, dtype=np.float64) for a in (train_m, raw_m))
    for name, a in (("train_m", t), ("raw_m", r)):
        if a.ndim != 2 or a.shape[1] not in (2, 3) or not np.isfinite(a[:, :2]).all():
            msg = f"{name} must be finite with shape (n, 2) or (n, 3), got shape {a.shape}."
            raise ValueError(msg)
    if t.shape[0] == 0:
        msg = "train_m must hold at least one point."
        raise ValueError(msg)
    _, nearest = cKDTree(t[:, :2]).query(r[:, :2])
    return np.bincount(np.asarray(nearest, dtype=np.intp), minlength=t.shape[0]).astype(np.float64)
