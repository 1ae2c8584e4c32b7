"""Rule structure chosen from the data: MFs per axis and free peak positions, scored held-out.

The paper fixes the structure ((2k+1) × (k+1) MFs with the peaks of eq. 3) and leaves
"fuzzy identification with no predefined structure" to future work. :func:`search_structure`
chooses it from the training points, on the universe of a reference partition:

1. *Greedy refinement.* Start from a coarse uniform grid (3 × 2 MFs). At each step, for each axis,
   take the :data:`CANDIDATE_INTERVALS` intervals between neighbouring peaks with the largest
   residual energy (``Σ v r²`` of the points in the interval, ``r`` the residuals of the current
   fit, ``v`` the score weights) and propose a new peak at the interval's midpoint and, when it
   lies elsewhere, at its residual-energy centroid (kept at least a quarter of the interval from
   either end). Every proposal is fitted and scored; the best is kept if it lowers the score by at
   least :data:`MIN_GAIN` (relative); an interval whose proposals all failed is not proposed again.
   The refinement stops after :data:`MAX_FAILED_ROUNDS` failed rounds in a row, when the next
   insertion would exceed the parameter budget, or when the target RMSE is met.
2. *Sweeps* (without a target). Uniform grids with the largest MF counts in the budget (cells no
   more than 3 times more elongated than the box's) and, on a front or around box, the paper's
   eq. 3 family with the largest ``k`` in the budget and the expansion ratios :data:`R_SWEEP`;
   the reference partition itself when it fits the budget.

The score is the exact leave-one-out mean squared error of the candidate's least-squares fit
(:mod:`~fuzzyterrain.fuzzy._structure_fit`), never the training error: an insertion that only
fits noise raises it, and so do rules that rest on a handful of points. Without a target the
chosen structure is the candidate with the lowest score in the budget; with ``target_rmse_m`` it
is the smallest candidate whose ``sqrt(score)`` meets the target (the lowest score if none does,
with a :class:`~fuzzyterrain.errors.FitWarning`).
Parameters are counted as the paper does (:attr:`UnevenPartition.n_parameters
<fuzzyterrain.fuzzy.partition.UnevenPartition.n_parameters>`: ``n_x n_y + n_x + n_y``, 143 for
15 × 8). Every candidate is an SFP on the same universe, with strictly increasing peaks.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from fuzzyterrain._checks import integer, real
from fuzzyterrain._limits import (
    DEFAULT_RIDGE,
    MAX_STRUCTURE_PARAMETERS,
    MIN_STRUCTURE_PARAMETERS,
)
from fuzzyterrain.errors import FitWarning, TrainingError
from fuzzyterrain.fuzzy._structure_fit import one_blas_thread
from fuzzyterrain.fuzzy._structure_steps import (
    CANDIDATE_INTERVALS,
    MAX_FAILED_ROUNDS,
    MIN_GAIN,
    POINTS_PER_SHARE_CELL,
    R_SWEEP,
    Scorer,
    StructureCandidate,
    greedy,
    sample_shares,
    sweeps,
)
from fuzzyterrain.fuzzy.design import point_weights
from fuzzyterrain.fuzzy.partition import UnevenPartition, checked_partition
from fuzzyterrain.fuzzy.training import validate_points

__all__ = [
    "CANDIDATE_INTERVALS",
    "MAX_FAILED_ROUNDS",
    "MAX_STRUCTURE_PARAMETERS",
    "MIN_GAIN",
    "MIN_STRUCTURE_PARAMETERS",
    "POINTS_PER_SHARE_CELL",
    "R_SWEEP",
    "StructureCandidate",
    "StructureSearch",
    "sample_shares",
    "search_structure",
]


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
        return min(fits, key=lambda c: c.score_m2)

    @property
    def _smallest(self) -> int:
        return min(c.parameters for c in self.candidates)

    def summary(self) -> dict[str, Any]:
        """JSON-ready record of the search (``summary.json``'s ``structure_search``)."""
        return {
            "criterion": "leave-one-out",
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
        "score_m2": c.score_m2,
        "rmse_estimate_m": c.rmse_estimate_m,
        "x_peaks_m": list(c.x_peaks_m),
        "y_peaks_m": list(c.y_peaks_m),
    }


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
        Stop refining once ``sqrt(score)`` is at most this (finite, > 0); choose the smallest
        candidate that meets it.
    weights : (n,) array_like of float, optional
        Finite weights ``>= 0`` of the points (e.g. a robust fit's, 0 on obstacles); default 1.
    score_weights : (n,) array_like of float, optional
        Finite weights ``>= 0`` of the points in the score and the residual energy only (e.g.
        :func:`sample_shares`, so the score estimates the RMSE over all raw returns); default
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
    checked_partition(reference, "reference")
    pts = validate_points(points_m)
    budget = _budget(reference, max_parameters, target_rmse_m)
    target = (
        None
        if target_rmse_m is None
        else real("target_rmse_m", target_rmse_m, lo=0.0, lo_open=True)
    )
    ridge = real("ridge", ridge, lo=0.0, lo_open=True)
    w = (
        np.ones(pts.shape[0])
        if weights is None
        else point_weights("weights", weights, pts.shape[0])
    )
    inside = reference.contains(pts[:, 0], pts[:, 1]) & (w > 0)
    if not inside.any():
        msg = "no training point with a weight > 0 lies inside the universe."
        raise TrainingError(msg)
    x, y, z = (np.ascontiguousarray(c) for c in pts[inside].T)
    v = None
    if score_weights is not None:
        v = point_weights("score_weights", score_weights, w.size)
        v = np.ascontiguousarray(v[inside])
        if not v.sum() > 0:
            msg = "score_weights must be > 0 for some training point in the universe."
            raise TrainingError(msg)
    s = Scorer(x, y, z, np.ascontiguousarray(w[inside]), v, ridge)
    with one_blas_thread():
        path, reason = greedy(s, reference.bounds_m, budget, target)
        if target is None:
            sweeps(s, reference, budget)
        elif reference.n_parameters <= budget:
            s.peaks(reference.x.peaks_m, reference.y.peaks_m, "reference")
    met = [] if target is None else [c for c in s.candidates if c.rmse_estimate_m <= target]
    if met:
        chosen = min(met, key=lambda c: (c.parameters, c.score_m2))
    else:
        chosen = min(s.candidates, key=lambda c: c.score_m2)
        if target is not None:
            msg = (
                f"no structure within the budget of {budget} parameters reaches the target RMSE "
                f"{target:g} m: chose the lowest estimate, {chosen.rmse_estimate_m:.4g} m with "
                f"{chosen.parameters} parameters."
            )
            warnings.warn(msg, FitWarning, stacklevel=2)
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
