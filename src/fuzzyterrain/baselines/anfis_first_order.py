"""The earlier fuzzy elevation model [23]: first-order Sugeno with Gaussian MFs, hybrid ANFIS.

Structure (15 × 8 rules by default): Gaussian MFs ``μ_i(x) = exp(−(x − c_i)² / (2 σ_i²))`` on x
and ``ν_j(y)`` on y, centred on the peaks of the uneven partition (eq. 3), product t-norm,
normalised firing strengths and first-order consequents (eq. 4)::

    z = Σ_ij w̄_ij(x, y) (a_ij + b_ij x + c_ij y),   w̄_ij = μ̄_i(x) ν̄_j(y),   μ̄_i = μ_i / Σ_k μ_k.

The initial width of each MF makes its half maximum fall half-way to its farther neighbour::

    σ_i = max(c_i − c_{i−1}, c_{i+1} − c_i) / (2 √(2 ln 2))    (one neighbour at the ends),

so the full width at half maximum equals the larger neighbour gap and neighbours cross at ≥ 0.5.
Parameters: 2 per MF (centre, σ) plus 3 per rule: 46 + 360 = 406 for 15 × 8.

Training is MATLAB ``anfis``'s hybrid learning (batch): each epoch (1) the consequents by least
squares with ridge 1e-6 (the limit of ``anfis``'s recursive LSE with initial covariance 1e6 · I),
(2) the training RMSE with those consequents, (3) one gradient step of Euclidean length ``step``
on all premise parameters, (4) the step-size rules of :mod:`fuzzyterrain.fuzzy.step_rule`. The
returned model holds the premises and consequents of the epoch with the lowest training RMSE.
Widths are kept ≥ 1 µm so a step can never produce a degenerate MF.

With ``tol`` set, training runs to convergence
(:func:`~fuzzyterrain.fuzzy.step_rule.has_converged`): it stops after the first epoch at which the
lowest training RMSE so far improved by less than ``tol`` (relative) over the last ``window``
epochs, or after ``epochs`` epochs (the cap), whichever comes first. With held-out
``validation_m`` points (MATLAB's checking data), their RMSE replaces the training RMSE in the
rule and picks the epoch kept: early stopping against over-fitting.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import integer
from fuzzyterrain.baselines.gaussian_sugeno import (
    _error_gradient,
    _first_order_consequents,
    _rule_outputs,
    initial_sigmas,
    normalised_gaussians,
    squared_error_gradient,
)
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.step_rule import (
    DEFAULT_DECREASE_RATE,
    DEFAULT_INCREASE_RATE,
    DEFAULT_INITIAL_STEP,
    StepState,
    TrainingHistory,
    check_step_rates,
    has_converged,
    update_step,
)
from fuzzyterrain.fuzzy.training import DEFAULT_RIDGE, validate_points

__all__ = [
    "FirstOrderAnfis",
    "fit_first_order_anfis",
    "initial_sigmas",
    "normalised_gaussians",
    "squared_error_gradient",
]

logger = logging.getLogger(__name__)

_SIGMA_MIN_M = 1e-6


@dataclass(frozen=True, slots=True, eq=False)
class FirstOrderAnfis:
    """A fitted first-order Sugeno model with Gaussian MFs (the method of [23]).

    Parameters
    ----------
    centres_x_m, sigmas_x_m : (n_x,) float64
        Centres and widths of the x MFs, metres.
    centres_y_m, sigmas_y_m : (n_y,) float64
        Centres and widths of the y MFs, metres.
    consequents : (3, n_x, n_y) float64
        ``a`` (m), ``b`` and ``c`` (m/m) of rule ``(i, j)``.
    bounds_m : (x_min, x_max, y_min, y_max)
        Universe; the model is NaN outside it.
    history : TrainingHistory
        RMSE and step size per epoch (the learning curve), best epoch, training time.
    converged : bool, default False
        Whether training stopped by the convergence rule
        (:func:`~fuzzyterrain.fuzzy.step_rule.has_converged`) before the cap.
    validation_rmse_m : (n_epochs,) float64 or None, default None
        RMSE on the held-out points of each epoch; when set, ``history.best_epoch`` is the epoch
        with the lowest of these (not the lowest training RMSE).
    """

    centres_x_m: NDArray[np.float64]
    sigmas_x_m: NDArray[np.float64]
    centres_y_m: NDArray[np.float64]
    sigmas_y_m: NDArray[np.float64]
    consequents: NDArray[np.float64]
    bounds_m: tuple[float, float, float, float]
    history: TrainingHistory
    converged: bool = False
    validation_rmse_m: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        names = ("centres_x_m", "sigmas_x_m", "centres_y_m", "sigmas_y_m", "consequents")
        arrays = {n: np.array(getattr(self, n), dtype=np.float64) for n in names}
        n_x, n_y = arrays["centres_x_m"].size, arrays["centres_y_m"].size
        expected = {
            "centres_x_m": (n_x,),
            "sigmas_x_m": (n_x,),
            "centres_y_m": (n_y,),
            "sigmas_y_m": (n_y,),
            "consequents": (3, n_x, n_y),
        }
        for name, arr in arrays.items():
            if arr.shape != expected[name] or not np.all(np.isfinite(arr)):
                msg = f"{name} must be finite with shape {expected[name]}, got {arr.shape}."
                raise ValueError(msg)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if self.validation_rmse_m is not None:
            val = np.array(self.validation_rmse_m, dtype=np.float64)
            val.setflags(write=False)
            object.__setattr__(self, "validation_rmse_m", val)
        if np.any(arrays["sigmas_x_m"] <= 0) or np.any(arrays["sigmas_y_m"] <= 0):
            msg = "sigmas_x_m and sigmas_y_m must be > 0."
            raise ValueError(msg)

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_x, n_y)`` MFs."""
        return (self.centres_x_m.size, self.centres_y_m.size)

    @property
    def n_rules(self) -> int:
        """Number of rules ``n_x · n_y``."""
        return self.centres_x_m.size * self.centres_y_m.size

    @property
    def n_parameters(self) -> int:
        """2 per MF (centre, σ) plus 3 per rule (406 for 15 × 8)."""
        return 2 * (self.centres_x_m.size + self.centres_y_m.size) + 3 * self.n_rules

    def __call__(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Evaluate the surface.

        Parameters
        ----------
        x, y : array_like of float, broadcastable
            Metres.

        Returns
        -------
        ndarray of float64, broadcast shape
            ``z`` in metres; NaN outside the universe (and for non-finite inputs).
        """
        xx, yy = np.broadcast_arrays(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        )
        xf, yf = xx.ravel(), yy.ravel()
        x0, x1, y0, y1 = self.bounds_m
        inside = (xf >= x0) & (xf <= x1) & (yf >= y0) & (yf <= y1)
        out = np.full(xf.size, np.nan)
        xi, yi = xf[inside], yf[inside]
        mx = normalised_gaussians(xi, self.centres_x_m, self.sigmas_x_m)
        my = normalised_gaussians(yi, self.centres_y_m, self.sigmas_y_m)
        out[inside] = _rule_outputs(mx, my, xi, yi, self.consequents)[0]
        return out.reshape(xx.shape)


def fit_first_order_anfis(
    points_m: ArrayLike,
    partition: UnevenPartition | None = None,
    *,
    epochs: int = 10,
    initial_step: float = DEFAULT_INITIAL_STEP,
    increase_rate: float = DEFAULT_INCREASE_RATE,
    decrease_rate: float = DEFAULT_DECREASE_RATE,
    ridge: float = DEFAULT_RIDGE,
    tol: float | None = None,
    window: int = 10,
    validation_m: ArrayLike | None = None,
) -> FirstOrderAnfis:
    """Train the first-order Gaussian model of [23] by hybrid ANFIS learning.

    Parameters
    ----------
    points_m : (n, 3) array_like of float
        Training points (the grid-max sub-sample in [23]); points outside the universe are ignored.
    partition : UnevenPartition, optional
        Gives the MF centres (its peaks) and the universe; default the paper's 15 × 8.
    epochs : int, default 10
        Number of epochs (>= 1); with ``tol``, the most epochs (the cap).
    initial_step, increase_rate, decrease_rate : float
        Step-size rules (MATLAB defaults 0.01, 1.1, 0.9).
    ridge : float, default 1e-6
        Ridge of the least-squares step (> 0).
    tol : float or None, default None
        Stop at convergence (:func:`has_converged` with ``tol`` and ``window``); ``None``: run
        all ``epochs``.
    window : int, default 10
        Epochs of the convergence rule.
    validation_m : (v, 3) array_like of float, optional
        Held-out points (MATLAB's checking data): the epoch kept and the convergence rule use
        their RMSE instead of the training RMSE (points outside the universe are ignored).

    Returns
    -------
    FirstOrderAnfis
        The parameters of the epoch with the lowest training RMSE (validation RMSE with
        ``validation_m``).

    Raises
    ------
    TrainingError
        If no point lies in the universe.
    """
    t_start = time.perf_counter()
    part = UnevenPartition.geometric() if partition is None else partition
    if not isinstance(part, UnevenPartition):
        msg = f"partition must be an UnevenPartition or None, got {type(part).__name__}."
        raise TypeError(msg)
    if isinstance(epochs, bool) or not isinstance(epochs, int | np.integer) or epochs < 1:
        msg = f"epochs must be an integer >= 1, got {epochs!r}."
        raise ValueError(msg)
    check_step_rates(initial_step, increase_rate, decrease_rate)
    if isinstance(ridge, bool) or not (isinstance(ridge, int | float) and math.isfinite(ridge)):
        msg = f"ridge must be a finite number > 0, got {ridge!r}."
        raise ValueError(msg)
    if ridge <= 0:
        msg = f"ridge must be a finite number > 0, got {ridge!r}."
        raise ValueError(msg)
    pts = validate_points(points_m)
    pts = pts[part.contains(pts[:, 0], pts[:, 1])]
    if pts.shape[0] == 0:
        msg = f"no training point inside the universe {part.bounds_m} (x0, x1, y0, y1) m."
        raise TrainingError(msg)
    x, y, z = pts[:, 0], pts[:, 1], pts[:, 2]
    n_x, n_y = part.shape
    cx, cy = part.x.peaks_m.copy(), part.y.peaks_m.copy()
    sx, sy = initial_sigmas(cx), initial_sigmas(cy)
    window = integer("window", window, lo=1)
    if tol is not None:
        has_converged([], tol=tol, window=window)  # validates tol
    val = None if validation_m is None else validate_points(validation_m, name="validation_m")
    if val is not None:
        val = val[part.contains(val[:, 0], val[:, 1])]
        if val.shape[0] == 0:
            msg = f"no validation point inside the universe {part.bounds_m} (x0, x1, y0, y1) m."
            raise TrainingError(msg)
    state = StepState(float(initial_step))
    rmse, steps, val_rmse = np.empty(epochs), np.empty(epochs), np.empty(epochs)
    crit = rmse if val is None else val_rmse  # what picks the epoch kept and stops
    best: tuple[NDArray[np.float64], ...] = ()
    best_epoch, converged, n_run = 0, False, epochs
    for i in range(epochs):
        mx, my = normalised_gaussians(x, cx, sx), normalised_gaussians(y, cy, sy)
        abc = _first_order_consequents(mx, my, x, y, z, float(ridge))
        err, grad = _error_gradient((cx, sx, cy, sy), abc, pts, mx, my)
        rmse[i] = math.sqrt(float(err @ err) / err.size)
        if val is not None:
            vx, vy = val[:, 0], val[:, 1]
            mvx, mvy = normalised_gaussians(vx, cx, sx), normalised_gaussians(vy, cy, sy)
            f_val = _rule_outputs(mvx, mvy, vx, vy, abc)[0]
            val_rmse[i] = math.sqrt(float(np.mean((val[:, 2] - f_val) ** 2)))
        if i == 0 or crit[i] < crit[best_epoch]:  # the first epoch on ties
            best, best_epoch = (cx.copy(), sx.copy(), cy.copy(), sy.copy(), abc), i
        steps[i] = state.step
        if tol is not None and has_converged(crit[: i + 1], tol=tol, window=window):
            converged, n_run = True, i + 1
            break
        norm = float(np.linalg.norm(grad))
        if norm > 0:
            delta = -state.step * grad / norm
            cx += delta[:n_x]
            sx = np.maximum(sx + delta[n_x : 2 * n_x], _SIGMA_MIN_M)
            cy += delta[2 * n_x : 2 * n_x + n_y]
            sy = np.maximum(sy + delta[2 * n_x + n_y :], _SIGMA_MIN_M)
        state = update_step(
            rmse[: i + 1], state, increase_rate=increase_rate, decrease_rate=decrease_rate
        )
    history = TrainingHistory(
        rmse_m=rmse[:n_run],
        step=steps[:n_run],
        best_epoch=best_epoch,
        fit_time_s=time.perf_counter() - t_start,
    )
    logger.debug("first-order ANFIS: RMSE per epoch %s", np.round(rmse[:n_run], 5).tolist())
    return FirstOrderAnfis(
        centres_x_m=best[0],
        sigmas_x_m=best[1],
        centres_y_m=best[2],
        sigmas_y_m=best[3],
        consequents=best[4],
        bounds_m=part.bounds_m,
        history=history,
        converged=converged,
        validation_rmse_m=None if val is None else val_rmse[:n_run],
    )
