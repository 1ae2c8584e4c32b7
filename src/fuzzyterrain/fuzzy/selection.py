"""Data-driven choice of the smoothing weight by generalised cross-validation (GCV).

The fit ``a(λ) = (S + λP)⁻¹ b`` is linear in the targets, so its GCV score
``W · RSS(λ) / (W − tr H(λ))²`` (Craven & Wahba 1979) estimates the leave-one-out prediction
error without refitting. :class:`~fuzzyterrain.fuzzy.smoothing_path.SmoothingPath` evaluates it
for any ``λ`` after one generalised eigendecomposition; :func:`choose_smoothing` scans a
logarithmic grid and refines the best grid point by golden-section search in ``log λ``.
``λ = 0`` (no smoothing) is always a candidate.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import integer, real
from fuzzyterrain.fuzzy.normal_equations import DEFAULT_RIDGE, NormalEquations
from fuzzyterrain.fuzzy.smoothing_path import SmoothingPath, smoothing_path

__all__ = ["CRITERIA", "SMOOTHING_GRID", "SmoothingChoice", "choose_smoothing"]

SMOOTHING_GRID = tuple(float(v) for v in np.logspace(-9, 2, 23))
"""Candidate weights of the scan (half-decade steps from 1e-9 to 100), besides 0."""
CRITERIA = ("gcv", "reml")
"""Scores of :func:`choose_smoothing`: generalised cross-validation or restricted likelihood."""
_GOLDEN = (math.sqrt(5) - 1) / 2


@dataclass(frozen=True, slots=True, eq=False)
class SmoothingChoice:
    """Result of :func:`choose_smoothing`.

    Attributes
    ----------
    smoothing : float
        The chosen weight (0 when no smoothing scores best).
    gcv : float
        Its GCV score (weighted mean squared prediction error, m²).
    effective_parameters : float
        Trace of the hat matrix at the chosen weight.
    candidates : (c,) float64
        Weights scored on the grid (0 first).
    scores : (c,) float64
        Their GCV scores.
    path : SmoothingPath
        The factorisation, for the solution and the posterior covariance at the chosen weight.
    """

    smoothing: float
    gcv: float
    effective_parameters: float
    candidates: NDArray[np.float64]
    scores: NDArray[np.float64]
    path: SmoothingPath


def choose_smoothing(
    equations: NormalEquations,
    *,
    ridge: float = DEFAULT_RIDGE,
    criterion: str = "gcv",
    refine_steps: int = 12,
) -> SmoothingChoice:
    """Choose the Laplacian smoothing weight that minimises the GCV score.

    Parameters
    ----------
    equations : NormalEquations
    ridge : float, default 1e-6
    refine_steps : int, default 12
        Golden-section steps in ``log λ`` around the best grid weight (0 for the grid only).

    Returns
    -------
    SmoothingChoice

    Raises
    ------
    TrainingError
        When the equations hold no data (see :meth:`NormalEquations.solve`).
    """
    if not isinstance(equations, NormalEquations):
        msg = f"equations must be NormalEquations, got {type(equations).__name__}."
        raise TypeError(msg)
    ridge = real("ridge", ridge, lo=0.0)
    refine_steps = integer("refine_steps", refine_steps, lo=0)
    if criterion not in CRITERIA:
        msg = f"criterion must be one of {list(CRITERIA)}, got {criterion!r}."
        raise ValueError(msg)
    path = smoothing_path(equations, ridge=ridge)
    score_of = path.gcv if criterion == "gcv" else path.reml
    candidates = np.array([0.0, *SMOOTHING_GRID])
    scores = np.array([score_of(lam) for lam in candidates])
    best = int(np.argmin(scores))
    lam, score = float(candidates[best]), float(scores[best])
    if 0 < best < candidates.size - 1 and refine_steps > 0:
        lo, hi = (
            math.log(candidates[best - 1] or SMOOTHING_GRID[0] / 10),
            math.log(candidates[best + 1]),
        )
        lam, score = _golden(score_of, lo, hi, refine_steps, lam, score)
    return SmoothingChoice(lam, score, path.effective_parameters(lam), candidates, scores, path)


def _golden(
    score_of: Callable[[float], float], lo: float, hi: float, steps: int, lam: float, score: float
) -> tuple[float, float]:
    """Golden-section search of ``gcv(exp(t))`` on ``[lo, hi]``; keeps the best seen."""
    a, b = lo, hi
    c, d = b - _GOLDEN * (b - a), a + _GOLDEN * (b - a)
    fc, fd = score_of(math.exp(c)), score_of(math.exp(d))
    for _ in range(steps):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - _GOLDEN * (b - a)
            fc = score_of(math.exp(c))
        else:
            a, c, fc = c, d, fd
            d = a + _GOLDEN * (b - a)
            fd = score_of(math.exp(d))
    for t, f in ((c, fc), (d, fd)):
        if f < score:
            lam, score = math.exp(t), f
    return lam, score
