"""Step-size rules, history and convergence of hybrid (LSE + gradient) ANFIS learning, as ``anfis``.

Hybrid learning moves the premise parameters ``p`` once per epoch by a step of fixed Euclidean
length, ``p ← p − step · ∇E / ‖∇E‖`` (no move when ``∇E = 0``), and adapts ``step`` from the
sequence of training errors ``e_0, e_1, …`` (Jang's heuristic rules with MATLAB's bookkeeping):

* **decrease** (``step ×= decrease_rate``, default 0.9) after two consecutive up–down oscillations,
  ``e_{i-4} < e_{i-3} > e_{i-2} < e_{i-1} > e_i``;
* **increase** (``step ×= increase_rate``, default 1.1) after four consecutive reductions,
  ``e_{i-4} > e_{i-3} > e_{i-2} > e_{i-1} > e_i``.

After epoch ``i`` (0-based) a rule may fire only if at least four epochs have passed since it last
fired (``i − last ≥ 4``, with ``last = 0`` at the start, so the first possible change is after the
fifth epoch); the decrease rule is checked first and at most one rule fires per epoch. A rate of
exactly 1 disables its rule. The step used in epoch ``i`` is recorded before the update.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._constraints import Integer, Real

__all__ = [
    "DEFAULT_DECREASE_RATE",
    "DEFAULT_INCREASE_RATE",
    "DEFAULT_INITIAL_STEP",
    "StepState",
    "TrainingHistory",
    "check_step_rates",
    "has_converged",
    "step_schedule",
    "update_step",
]

_TOL = Real(lo=0.0, lo_open=True, hi=1.0, hi_open=True)  # of has_converged
DEFAULT_INITIAL_STEP = 0.01
"""MATLAB ``anfis`` initial step size."""
DEFAULT_INCREASE_RATE = 1.1
"""MATLAB ``anfis`` step-size increase rate."""
DEFAULT_DECREASE_RATE = 0.9
"""MATLAB ``anfis`` step-size decrease rate."""

_MIN_GAP = 4  # epochs between two changes by the same rule
_INITIAL_STEP = Real(lo=0.0, lo_open=True)
_INCREASE_RATE = Real(lo=1.0)
_DECREASE_RATE = Real(lo=0.0, lo_open=True, hi=1.0)
_EPOCH = Integer(lo=0)


@dataclass(frozen=True, slots=True)
class StepState:
    """Current step size and the epoch at which each rule last fired.

    Parameters
    ----------
    step : float
        Step size (Euclidean length of the premise update), > 0.
    last_increase : int
        Epoch (0-based) of the last increase, 0 if none.
    last_decrease : int
        Epoch (0-based) of the last decrease, 0 if none.
    """

    step: float
    last_increase: int = 0
    last_decrease: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "step", _INITIAL_STEP.check("step", self.step))
        for name in ("last_increase", "last_decrease"):
            object.__setattr__(self, name, _EPOCH.check(name, getattr(self, name)))


def check_step_rates(initial_step: float, increase_rate: float, decrease_rate: float) -> None:
    """Raise unless ``initial_step > 0``, ``increase_rate >= 1`` and ``0 < decrease_rate <= 1``.

    ``TypeError`` for a non-number, ``ValueError`` for a number out of range.
    """
    _INITIAL_STEP.check("initial_step", initial_step)
    _INCREASE_RATE.check("increase_rate", increase_rate)
    _DECREASE_RATE.check("decrease_rate", decrease_rate)


def update_step(
    errors: Sequence[float] | NDArray[np.float64],
    state: StepState,
    *,
    increase_rate: float = DEFAULT_INCREASE_RATE,
    decrease_rate: float = DEFAULT_DECREASE_RATE,
) -> StepState:
    """The step-size state after the epoch whose error is ``errors[-1]`` (pure function).

    Parameters
    ----------
    errors : sequence of float, length ``i + 1``
        Training errors of epochs ``0..i``.
    state : StepState
        State during epoch ``i``.
    increase_rate, decrease_rate : float
        Factors of the two rules (see the module docstring).

    Returns
    -------
    StepState
        State for epoch ``i + 1``.
    """
    if not isinstance(state, StepState):
        msg = f"state must be a StepState, got {type(state).__name__}."
        raise TypeError(msg)
    _INCREASE_RATE.check("increase_rate", increase_rate)
    _DECREASE_RATE.check("decrease_rate", decrease_rate)
    e = np.asarray(errors, dtype=np.float64)
    if e.ndim != 1:
        raise ValueError(f"errors must be a 1-D sequence of numbers, got shape {e.shape}.")
    _check_finite(e)
    i = e.size - 1
    if i < _MIN_GAP:
        return state
    d = np.diff(e[i - 4 :])  # four differences, oldest first
    oscillates = bool(d[0] > 0 and d[1] < 0 and d[2] > 0 and d[3] < 0)
    if oscillates and decrease_rate != 1 and i - state.last_decrease >= _MIN_GAP:
        return StepState(state.step * decrease_rate, state.last_increase, i)
    if bool(np.all(d < 0)) and increase_rate != 1 and i - state.last_increase >= _MIN_GAP:
        return StepState(state.step * increase_rate, i, state.last_decrease)
    return state


def _check_finite(errors: NDArray[np.float64]) -> None:
    if not np.all(np.isfinite(errors)):
        bad = int(np.count_nonzero(~np.isfinite(errors)))
        raise ValueError(f"errors must be finite, got {bad} of {errors.size} NaN or infinite.")


def step_schedule(
    errors: ArrayLike,
    *,
    initial_step: float = DEFAULT_INITIAL_STEP,
    increase_rate: float = DEFAULT_INCREASE_RATE,
    decrease_rate: float = DEFAULT_DECREASE_RATE,
) -> NDArray[np.float64]:
    """Steps used in each epoch for a given sequence of training errors.

    Parameters
    ----------
    errors : (n_epochs,) array_like of float
        Training error of each epoch.
    initial_step, increase_rate, decrease_rate : float
        Rule parameters.

    Returns
    -------
    (n_epochs,) float64
        ``step[i]`` is the step applied after epoch ``i``'s error was measured.

    Raises
    ------
    ValueError
        If a rule parameter is out of range, or ``errors`` is not 1-D or holds NaN or infinities.
    """
    check_step_rates(initial_step, increase_rate, decrease_rate)
    e = np.asarray(errors, dtype=np.float64)
    if e.ndim != 1:
        msg = f"errors must be 1-D (one per epoch), got shape {e.shape}."
        raise ValueError(msg)
    _check_finite(e)
    state = StepState(float(initial_step))
    out = np.empty(e.size)
    for i in range(e.size):
        out[i] = state.step
        state = update_step(
            e[: i + 1], state, increase_rate=increase_rate, decrease_rate=decrease_rate
        )
    return out


@dataclass(frozen=True, slots=True, eq=False)
class TrainingHistory:
    """Per-epoch record of hybrid learning.

    Parameters
    ----------
    rmse_m : (n_epochs,) float64
        Training RMSE of each epoch (after its least-squares step), metres.
    step : (n_epochs,) float64
        Step size used for the premise update of each epoch.
    best_epoch : int
        0-based epoch with the lowest RMSE (the first one on ties); its parameters are returned.
    fit_time_s : float
        Wall time of the whole training, seconds.
    """

    rmse_m: NDArray[np.float64]
    step: NDArray[np.float64]
    best_epoch: int
    fit_time_s: float

    def __post_init__(self) -> None:
        rmse = np.array(self.rmse_m, dtype=np.float64)
        step = np.array(self.step, dtype=np.float64)
        if rmse.ndim != 1 or rmse.size == 0 or step.shape != rmse.shape:
            msg = (
                "rmse_m and step must be 1-D of the same length >= 1, "
                f"got shapes {rmse.shape} and {step.shape}."
            )
            raise ValueError(msg)
        if not 0 <= self.best_epoch < rmse.size:
            msg = f"best_epoch must be in [0, {rmse.size}), got {self.best_epoch}."
            raise ValueError(msg)
        rmse.setflags(write=False)
        step.setflags(write=False)
        object.__setattr__(self, "rmse_m", rmse)
        object.__setattr__(self, "step", step)

    @property
    def n_epochs(self) -> int:
        """Number of epochs run."""
        return int(self.rmse_m.size)

    @property
    def best_rmse_m(self) -> float:
        """Training RMSE of the returned parameters, metres."""
        return float(self.rmse_m[self.best_epoch])


def has_converged(rmse_m: ArrayLike, *, tol: float, window: int) -> bool:
    """Whether a learning curve has converged: the best RMSE gained < ``tol`` in ``window`` epochs.

    Parameters
    ----------
    rmse_m : (n_epochs,) array_like of float
        Training RMSE of each epoch so far.
    tol : float
        Relative improvement threshold, in ``(0, 1)``.
    window : int
        Epochs over which the improvement is measured (>= 1).

    Returns
    -------
    bool
        ``False`` while ``n_epochs <= window``; else whether
        ``(b_old − b_now) / b_old < tol`` with ``b_now`` the lowest RMSE of all epochs and
        ``b_old`` the lowest of all but the last ``window`` (``True`` when ``b_old = 0``).
    """
    _TOL.check("tol", tol)
    if isinstance(window, bool) or not isinstance(window, int | np.integer) or window < 1:
        msg = f"window must be an integer >= 1, got {window!r}."
        raise ValueError(msg)
    r = np.asarray(rmse_m, dtype=np.float64)
    if r.ndim != 1:
        msg = f"rmse_m must be 1-D (one per epoch), got shape {r.shape}."
        raise ValueError(msg)
    if r.size <= window:
        return False
    old, now = float(r[:-window].min()), float(r.min())
    return old <= 0 or (old - now) / old < tol
