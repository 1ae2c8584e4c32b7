"""A fixed-point iteration ``a ← g(a)``, Anderson-accelerated once it contracts smoothly.

Type-II Anderson acceleration: with the moves ``f_k = g(a_k) − a_k`` of the last ``depth + 1``
iterates, ``a_{k+1} = g(a_k) − ΔG γ``, where ``γ`` minimises ``‖f_k − ΔF γ‖`` and ``ΔF``, ``ΔG``
hold the differences of successive moves and of successive ``g``. Only moves below
:data:`ACCELERATE_BELOW_M` are extrapolated, and only while they shrink (the history restarts at
the iterate of a move that grew or exceeded it). Safeguard: when the move after an extrapolated
step is larger than the one before, that step is discarded, the history cleared and the plain
step ``g`` of the last accepted iterate taken instead. ``depth = 0`` gives the plain iterations.
Used by the robust ground fit (:mod:`~fuzzyterrain.fuzzy.robust`), whose module docstring gives
the measured effect.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

__all__ = ["ACCELERATE_BELOW_M", "fixed_point"]

ACCELERATE_BELOW_M = 0.01
"""Extrapolate only moves smaller than this, metres (the first steps of a robust fit from its
start are erratic on real scans: 0.1–0.5 m, growing and shrinking)."""

_E = TypeVar("_E")  # what each step returns beside the new iterate (e.g. its equations)


def fixed_point(
    step: Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], _E]],
    a: NDArray[np.float64],
    tol_m: float,
    max_iterations: int,
    depth: int,
) -> tuple[NDArray[np.float64], _E, int, bool]:
    """Iterate ``a ← step(a)[0]`` until it moves less than ``tol_m``, Anderson-accelerated.

    Parameters
    ----------
    step : callable
        ``step(a) -> (g(a), extra)``, ``a`` and ``g(a)`` of one shape.
    a : ndarray of float64
        The start.
    tol_m : float
        Stop when no entry moves by more than this (> 0).
    max_iterations : int
        Steps at most (≥ 1).
    depth : int
        Moves the extrapolation combines beside the last (0: plain iterations).

    Returns
    -------
    g : ndarray of float64
        The last ``step(a)[0]``.
    extra
        Its ``step(a)[1]``.
    iterations : int
        Steps done.
    converged : bool
        Whether the last move was below ``tol_m``.
    """
    xs: list[NDArray[np.float64]] = []  # recent iterates and their moves f = step(x) − x
    fs: list[NDArray[np.float64]] = []
    x, accelerated, last_move, last_g = a, False, np.inf, a
    for it in range(1, max_iterations + 1):
        g, extra = step(x)
        f = g - x
        move = float(np.abs(f).max())
        if move < tol_m:
            return g, extra, it, True
        if it == max_iterations:
            break
        if move > last_move or move > ACCELERATE_BELOW_M:  # not (yet) contracting smoothly
            xs.clear()
            fs.clear()
            if accelerated:  # the extrapolation did worse: the plain step instead
                x, accelerated = last_g, False
                continue
        keep = max(len(xs) - depth, 0)  # the last depth + 1 iterates
        xs, fs = [*xs[keep:], x.ravel()], [*fs[keep:], f.ravel()]
        last_move, last_g, accelerated = move, g, len(fs) > 1
        if accelerated:  # type-II Anderson: the combination of moves of least norm
            d_f = np.diff(np.array(fs), axis=0).T
            d_g = d_f + np.diff(np.array(xs), axis=0).T
            gamma = np.linalg.lstsq(d_f, f.ravel(), rcond=None)[0]
            x = g - (d_g @ gamma).reshape(g.shape)
        else:
            x = g
    return g, extra, max_iterations, False
