"""Box-constrained convex quadratic programs: ``min ½ aᵀGa − bᵀa`` subject to ``lo ≤ a ≤ hi``.

Bounded least squares (the reliability mask's consequents in ``[0, 1]``) reduces to this with
``G = AᵀA`` and ``b = Aᵀv``. The primal-dual active-set method (Hintermüller, Ito & Kunisch 2002)
solves the small dense problems here in a few reduced Cholesky solves; if it has not reached a
KKT point after ``max_iter`` iterations the solution falls back to SciPy's BVLS.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

__all__ = ["solve_box_qp"]


def _kkt_ok(
    a: NDArray[np.float64], grad: NDArray[np.float64], lo: float, hi: float, tol: float
) -> bool:
    at_lo = a <= lo + tol
    at_hi = a >= hi - tol
    free = ~(at_lo | at_hi)
    return bool(
        np.all(np.abs(grad[free]) <= tol)
        and np.all(grad[at_lo & ~at_hi] >= -tol)
        and np.all(grad[at_hi & ~at_lo] <= tol)
    )


def solve_box_qp(
    G: NDArray[np.float64],
    b: NDArray[np.float64],
    lo: float,
    hi: float,
    *,
    max_iter: int = 100,
) -> NDArray[np.float64]:
    """Minimise ``½ aᵀGa − bᵀa`` over ``lo ≤ a ≤ hi`` for symmetric positive definite ``G``.

    Parameters
    ----------
    G : (n, n) float64
        Symmetric positive definite.
    b : (n,) float64
    lo, hi : float
        Bounds with ``lo < hi``.
    max_iter : int
        Active-set iterations before the BVLS fallback.

    Returns
    -------
    (n,) float64
        The minimiser, inside the box.
    """
    n = b.size
    if G.shape != (n, n) or not lo < hi:
        msg = f"need G of shape ({n}, {n}) and lo < hi, got {G.shape}, {lo}, {hi}."
        raise ValueError(msg)
    scale = float(np.max(np.abs(np.diag(G)))) or 1.0
    tol = 1e-10 * scale * max(1.0, hi - lo)
    c = 1.0 / np.diag(G)
    a = np.clip(scipy.linalg.solve(G, b, assume_a="pos", check_finite=False), lo, hi)
    lam = G @ a - b
    state = None
    for _ in range(max_iter):
        trial = a - c * lam
        at_lo, at_hi = trial < lo, trial > hi
        new_state = (at_lo.tobytes(), at_hi.tobytes())
        if new_state == state:
            break
        state = new_state
        free = ~(at_lo | at_hi)
        a = np.where(at_lo, lo, np.where(at_hi, hi, 0.0))
        if free.any():
            rhs = b[free] - G[np.ix_(free, ~free)] @ a[~free]
            a[free] = scipy.linalg.solve(
                G[np.ix_(free, free)], rhs, assume_a="pos", check_finite=False
            )
        lam = G @ a - b
        lam[free] = 0.0
    grad = G @ a - b
    if np.all((a >= lo - tol) & (a <= hi + tol)) and _kkt_ok(a, grad, lo, hi, tol):
        return np.asarray(np.clip(a, lo, hi), dtype=np.float64)
    from scipy.optimize import lsq_linear  # only for this rare fallback (slow to import)

    R = scipy.linalg.cholesky(G, lower=False, check_finite=False)
    target = scipy.linalg.solve_triangular(R, b, trans="T", check_finite=False)
    return np.asarray(lsq_linear(R, target, bounds=(lo, hi), method="bvls").x, dtype=np.float64)
