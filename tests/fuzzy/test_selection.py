"""Smoothing selection: GCV/REML scores against dense formulas, and choices that generalise."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from fuzzyterrain.fuzzy.laplacian import laplacian_matrix
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.selection import choose_smoothing
from fuzzyterrain.fuzzy.smoothing_path import smoothing_path
from fuzzyterrain.fuzzy.sugeno import SugenoSurface

PART = UnevenPartition.geometric(k=7, r=1.3, u_max_m=10.0)


def _truth(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(0.3 * np.sin(0.4 * x) + 0.02 * y**1.5)


def _sparse_points(n: int, seed: int) -> NDArray[np.float64]:
    """Few points that thin out with range, as a scan's (what makes rules ill-posed)."""
    rng = np.random.default_rng(seed)
    rho = 10 * rng.uniform(0, 1, n) ** 2
    th = rng.uniform(0, np.pi, n)
    x, y = rho * np.cos(th), rho * np.sin(th)
    return np.column_stack([x, y, _truth(x, y) + rng.normal(0, 0.03, n)])


def _error(a: NDArray[np.float64]) -> float:
    x, y = np.meshgrid(np.linspace(-7, 7, 60), np.linspace(0.5, 7, 40))
    return float(np.sqrt(np.mean((SugenoSurface(PART, a)(x, y) - _truth(x, y)) ** 2)))


@pytest.mark.parametrize("criterion", ["gcv", "reml"])
def test_choose_smoothing__beats_no_smoothing_on_sparse_data(criterion: str) -> None:
    """Sparse data: the chosen weight predicts the truth better than λ = 0 (over-fit) and than a
    huge weight (a bilinear surface). A criterion that always returns 0 or the largest fails."""
    pts = _sparse_points(400, seed=1)
    neq = NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2])
    choice = choose_smoothing(neq, criterion=criterion)
    chosen = _error(choice.path.consequents(choice.smoothing))
    assert chosen < 0.7 * _error(neq.solve(smoothing=0.0))
    assert chosen < 0.7 * _error(neq.solve(smoothing=1e3))
    assert choice.scores.size == choice.candidates.size
    assert choice.gcv <= choice.scores.min() + 1e-15


def test_reml__differences_equal_dense_formula() -> None:
    """REML(λ1) − REML(λ2) from the eigen path equals the dense log-determinant formula."""
    pts = _sparse_points(600, seed=2)
    neq = NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2])
    path = smoothing_path(neq)
    L = laplacian_matrix(PART)
    n = pts.shape[0]
    P = (n / L.shape[0]) * (L.T @ L)
    S = neq.gram + 1e-6 * np.eye(PART.n_rules)
    rank = np.linalg.matrix_rank(L)

    def dense(lam: float) -> float:
        a = neq.solve(smoothing=lam).ravel()
        c = a - neq.mean_m
        z = pts[:, 2]
        act = SugenoSurface(PART, a.reshape(PART.shape))(pts[:, 0], pts[:, 1])
        fit = np.sum((act - z) ** 2) + lam * c @ P @ c
        logdet = np.linalg.slogdet(S + lam * P)[1]
        return float((n - (PART.n_rules - rank)) * np.log(fit) + logdet - rank * np.log(lam))

    for l1, l2 in ((1e-4, 1e-2), (1e-3, 1.0)):
        assert path.reml(l1) - path.reml(l2) == pytest.approx(dense(l1) - dense(l2), rel=1e-6)
    assert path.reml(0.0) == np.inf


def test_choose_smoothing__bad_input() -> None:
    pts = _sparse_points(100, seed=0)
    neq = NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2])
    with pytest.raises(ValueError, match="criterion must be one of"):
        choose_smoothing(neq, criterion="aic")
    with pytest.raises(TypeError, match="NormalEquations"):
        choose_smoothing(pts)  # type: ignore[arg-type]
