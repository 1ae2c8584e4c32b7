"""posterior_std: the posterior standard deviation of H against dense algebra and Monte-Carlo."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.laplacian import laplacian_matrix
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.smoothing_path import posterior_std, smoothing_path
from fuzzyterrain.fuzzy.sugeno import SugenoSurface, activations

PART = UnevenPartition.geometric(k=3, r=1.5, u_max_m=10.0)
QX = np.array([-9.3, -4.0, 0.5, 2.2, 7.7, 9.9])
QY = np.array([0.2, 5.0, 9.1, 3.3, 6.4, 1.0])


def _design(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    act = activations(PART, x, y)
    A = np.zeros((x.size, PART.n_rules))
    np.add.at(A, (np.arange(x.size)[None, :], act.rule), act.strength)
    return A


def _xy(n: int, seed: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Dense on the left, sparse on the right: the std differs a lot between query points."""
    rng = np.random.default_rng(seed)
    x = np.where(rng.uniform(size=n) < 0.9, rng.uniform(-10, 0, n), rng.uniform(0, 10, n))
    return x, rng.uniform(0, 10, n)


@pytest.mark.parametrize("smoothing", [0.0, 1e-3, 1.0])
def test_posterior_std__equals_dense_formula(smoothing: float) -> None:
    """Catches a diagonal-only variance (φᵀ diag(C) φ), σ² = RSS / W and a dropped penalty."""
    x, y = _xy(600, seed=0)
    z = np.sin(x / 3) + 0.1 * y + np.random.default_rng(1).normal(0, 0.05, x.size)
    ridge = 1e-4
    A = _design(x, y)
    L = laplacian_matrix(PART)
    S = A.T @ A + ridge * np.eye(PART.n_rules) + smoothing * (x.size / L.shape[0]) * L.T @ L
    m = z.mean()
    a = m + np.linalg.solve(S, A.T @ (z - m))
    dof = x.size - np.trace(np.linalg.solve(S, A.T @ A))
    sigma2 = np.sum((A @ a - z) ** 2) / dof
    Q = _design(QX, QY)
    expected = np.sqrt(np.diag(Q @ (sigma2 * np.linalg.inv(S)) @ Q.T))
    eq = NormalEquations.from_points(PART, x, y, z)
    got = posterior_std(eq, QX, QY, smoothing=smoothing, ridge=ridge)
    np.testing.assert_allclose(got, expected, rtol=1e-8)
    path = smoothing_path(eq, ridge=ridge)  # the same from a reused factorisation, any shape
    grid = posterior_std(path, QX[:, None], QY[None, :2], smoothing=smoothing)
    assert grid.shape == (QX.size, 2)
    np.testing.assert_allclose(grid[:, 0], posterior_std(path, QX, QY[0], smoothing=smoothing))
    np.testing.assert_allclose(
        posterior_std(path, QX, QY, smoothing=smoothing, sigma2=4 * sigma2), 2 * expected
    )


def test_posterior_std__matches_monte_carlo_refits() -> None:
    """Refits on resampled noise of a known model: empirical std of H within 15 % (200 draws).

    The standard error of a 200-draw std is 5 %; with 2000 draws the ratios are 1 ± 0.05.
    Catches a variance without the covariance's off-diagonal terms (8 %–52 % too high here).
    """
    x, y = _xy(1500, seed=2)
    truth = SugenoSurface(PART, np.random.default_rng(3).normal(size=PART.shape))
    h = truth(x, y)
    rng = np.random.default_rng(5)
    noise_m = 0.1
    fits = []
    predicted = None
    for _ in range(200):
        eq = NormalEquations.from_points(PART, x, y, h + rng.normal(0, noise_m, x.size))
        fits.append(SugenoSurface(PART, eq.solve())(QX, QY))
        if predicted is None:  # from one draw, with its estimated σ²
            predicted = posterior_std(eq, QX, QY)
    empirical = np.std(fits, axis=0, ddof=1)
    assert predicted is not None
    assert empirical.max() > 3 * empirical.min()  # the points differ: the test can tell
    np.testing.assert_allclose(predicted, empirical, rtol=0.15)


def test_posterior_std__nan_outside_the_universe() -> None:
    x, y = _xy(300, seed=5)
    eq = NormalEquations.from_points(PART, x, y, 0.01 * x)
    got = posterior_std(eq, [0.0, 11.0, 0.0], [5.0, 5.0, -1.0])
    assert np.isfinite(got[0]) and np.isnan(got[1:]).all()


def test_posterior_std__bad_input() -> None:
    x, y = _xy(300, seed=6)
    eq = NormalEquations.from_points(PART, x, y, 0.01 * x)
    with pytest.raises(TypeError, match="fit must be NormalEquations or SmoothingPath, got str"):
        posterior_std("fit", 0.0, 1.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="ridge is fixed by the SmoothingPath"):
        posterior_std(smoothing_path(eq), 0.0, 1.0, ridge=1e-3)
    with pytest.raises(ValueError, match="sigma2 must be a finite number >= 0"):
        posterior_std(eq, 0.0, 1.0, sigma2=-1.0)
    few = NormalEquations.from_points(PART, x[:5], y[:5], x[:5])  # 5 points, 28 rules
    with pytest.raises(TrainingError, match="cannot estimate the noise"):
        posterior_std(few, 0.0, 1.0, ridge=1e-6)
