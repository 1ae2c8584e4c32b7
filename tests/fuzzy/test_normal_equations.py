"""NormalEquations: dense least-squares oracles, exact sums, re-weighting, smoothing path."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize
from numpy.typing import NDArray

from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.laplacian import laplacian_gram, laplacian_matrix
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.smoothing_path import smoothing_path
from fuzzyterrain.fuzzy.sugeno import activations

PART = UnevenPartition.geometric(k=3, r=1.5, u_max_m=10.0)


def _points(n: int, seed: int = 0) -> NDArray[np.float64]:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-10, 10, n)
    y = rng.uniform(0, 10, n)
    z = 0.3 * np.sin(x) + 0.05 * y + rng.normal(0, 0.02, n)
    return np.column_stack([x, y, z])


def _dense(part: UnevenPartition, pts: NDArray[np.float64]) -> NDArray[np.float64]:
    """The dense N x R design matrix (the oracle the moments must equal)."""
    act = activations(part, pts[:, 0], pts[:, 1])
    A = np.zeros((pts.shape[0], part.n_rules))
    np.add.at(A, (np.arange(pts.shape[0])[None, :], act.rule), act.strength)
    return A


def _neq(pts: NDArray[np.float64], **kw: object) -> NormalEquations:
    return NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2], **kw)  # type: ignore[arg-type]


def test_solve__equals_dense_weighted_least_squares() -> None:
    """Catches a wrong moment scatter (e.g. swapped corners) or weights applied twice."""
    pts = _points(3000)
    w = np.random.default_rng(1).uniform(0.1, 2.0, pts.shape[0])
    A = _dense(PART, pts)
    sw = np.sqrt(w)
    expected = np.linalg.lstsq(A * sw[:, None], pts[:, 2] * sw, rcond=None)[0]
    got = _neq(pts, weights=w).solve(ridge=0.0)
    np.testing.assert_allclose(got.ravel(), expected, atol=1e-10)
    neq = _neq(pts, weights=w)
    np.testing.assert_allclose(neq.gram, (A * w[:, None]).T @ A, atol=1e-9)


def test_solve__ridge_pulls_toward_the_weighted_mean_not_zero() -> None:
    """Dense oracle of ‖A a − z‖² + ridge ‖a − m‖²; a ridge toward 0 fails it (data-less rules)."""
    pts = _points(400)
    pts = pts[pts[:, 0] < 0]  # half the rules get no data
    pts[:, 2] += 50.0
    ridge = 1e-3
    A = _dense(PART, pts)
    m = pts[:, 2].mean()
    lhs = np.vstack([A, np.sqrt(ridge) * np.eye(PART.n_rules)])
    rhs = np.concatenate([pts[:, 2], np.sqrt(ridge) * np.full(PART.n_rules, m)])
    expected = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    got = _neq(pts).solve(ridge=ridge)
    np.testing.assert_allclose(got.ravel(), expected, atol=1e-9)
    assert np.abs(got - m).max() < 5.0  # empty rules sit at the mean, not at 0


@pytest.mark.parametrize("dz", [10.0, 1000.0, -1e5])
def test_solve__z_translation_translates_consequents(dz: float) -> None:
    """With empty rules, default ridge and smoothing; catches any absolute-z regularisation."""
    pts = _points(500)
    pts = pts[pts[:, 1] < 4]
    moved = pts.copy()
    moved[:, 2] += dz
    for smoothing in (0.0, 1e-3):
        a0 = _neq(pts).solve(smoothing=smoothing)
        a1 = _neq(moved).solve(smoothing=smoothing)
        np.testing.assert_allclose(a1 - dz, a0, atol=1e-6)


def test_add__equals_accumulating_all_points_at_once() -> None:
    """Sums of chunks with different shifts are exact; catches a missing shift conversion."""
    pts = _points(2000)
    far = pts.copy()
    far[:, 2] += 300.0  # a second chunk far away in z: a different shift
    both = np.vstack([pts, far])
    total = _neq(pts) + _neq(far)
    whole = _neq(both)
    np.testing.assert_allclose(total.gram, whole.gram, atol=1e-9)
    np.testing.assert_allclose(total.mean_m, both[:, 2].mean(), atol=1e-9)
    np.testing.assert_allclose(total.solve(), whole.solve(), atol=1e-7)
    again = total.reweighted(np.ones(total.n_points))
    np.testing.assert_allclose(again.solve(), whole.solve(), atol=1e-7)


def test_reweighted__equals_building_with_weights() -> None:
    pts = _points(1000)
    w = np.random.default_rng(2).uniform(0, 1, pts.shape[0])
    np.testing.assert_allclose(
        _neq(pts).reweighted(w).solve(), _neq(pts, weights=w).solve(), atol=1e-12
    )


def test_points_outside_universe_are_ignored() -> None:
    pts = _points(800)
    outside = np.array([[50.0, 3.0, 9.0], [0.0, -2.0, 9.0]])
    neq = _neq(np.vstack([pts, outside]))
    assert neq.n_points == pts.shape[0]
    np.testing.assert_allclose(neq.solve(), _neq(pts).solve(), atol=1e-12)


def test_smoothing_path__matches_direct_solves_and_dense_statistics() -> None:
    """Eigen path equals the direct Cholesky solve; trace, RSS and covariance equal dense forms."""
    pts = _points(600)
    neq = _neq(pts)
    path = smoothing_path(neq, ridge=1e-6)
    A = _dense(PART, pts)
    L = laplacian_matrix(PART)
    for lam in (0.0, 1e-4, 1e-2, 1.0):
        a = path.consequents(lam)
        np.testing.assert_allclose(a, neq.solve(smoothing=lam), atol=1e-8)
        S = A.T @ A + 1e-6 * np.eye(PART.n_rules) + lam * (pts.shape[0] / L.shape[0]) * (L.T @ L)
        np.testing.assert_allclose(
            path.effective_parameters(lam), np.trace(np.linalg.solve(S, A.T @ A)), rtol=1e-8
        )
        rss = float(np.sum((A @ a.ravel() - pts[:, 2]) ** 2))
        np.testing.assert_allclose(path.residual_sum(lam), rss, rtol=1e-6)
        n = pts.shape[0]
        np.testing.assert_allclose(
            path.gcv(lam), n * rss / (n - path.effective_parameters(lam)) ** 2, rtol=1e-6
        )
        np.testing.assert_allclose(
            path.covariance(lam, sigma2=0.04), 0.04 * np.linalg.inv(S), rtol=1e-6, atol=1e-10
        )


def test_smoothing_never_bends_a_plane() -> None:
    x, y = np.meshgrid(np.linspace(-10, 10, 40), np.linspace(0, 10, 30))
    z = 0.2 * x - 0.1 * y + 3.0
    neq = NormalEquations.from_points(PART, x.ravel(), y.ravel(), z.ravel())
    a = neq.solve(ridge=0.0, smoothing=10.0)
    X, Y = np.meshgrid(PART.x.peaks_m, PART.y.peaks_m, indexing="ij")
    np.testing.assert_allclose(a, 0.2 * X - 0.1 * Y + 3.0, atol=1e-9)


def test_errors() -> None:
    pts = _points(50)
    with pytest.raises(ValueError, match="one length"):
        NormalEquations.from_points(PART, pts[:, 0], pts[:-1, 1], pts[:, 2])
    with pytest.raises(ValueError, match="weights must be finite"):
        _neq(pts, weights=-np.ones(pts.shape[0]))
    with pytest.raises(ValueError, match="z_m must be finite"):
        NormalEquations.from_points(PART, [0.0], [1.0], [np.nan])
    with pytest.raises(TypeError, match="UnevenPartition"):
        NormalEquations.from_points(None, [0.0], [1.0], [0.0])  # type: ignore[arg-type]
    with pytest.raises(TrainingError, match="no training point"):
        NormalEquations.from_points(PART, [99.0], [1.0], [0.0]).solve()
    with pytest.raises(TrainingError, match="singular"):
        NormalEquations.from_points(PART, [0.0], [1.0], [0.0]).solve(ridge=0.0)
    other = UnevenPartition.geometric(k=2, r=1.5, u_max_m=10.0)
    with pytest.raises(ValueError, match="same partition"):
        _ = _neq(pts) + NormalEquations.from_points(other, [0.0], [1.0], [0.0])
    with pytest.raises(ValueError, match="keep no design"):
        _neq(pts, keep_design=False).reweighted(np.ones(pts.shape[0]))
    with pytest.raises(ValueError, match="weights must be"):
        _neq(pts).reweighted(np.ones(3))


def test_from_grid__equals_from_points_on_the_meshgrid() -> None:
    """Catches a transposed Kronecker product or right-hand side (the grid is not square)."""
    xc = np.linspace(-9.95, 9.95, 37)
    yc = np.linspace(0.05, 9.95, 23)
    values = np.random.default_rng(2).uniform(0, 3, (xc.size, yc.size))
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    ref = NormalEquations.from_points(PART, X.ravel(), Y.ravel(), values.ravel()).shifted_to(0.0)
    got = NormalEquations.from_grid(PART, xc, yc, values).shifted_to(0.0)
    np.testing.assert_allclose(got.gram, ref.gram, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got.rhs, ref.rhs, rtol=1e-12, atol=1e-12)
    assert got.n_points == ref.n_points == values.size
    np.testing.assert_allclose(
        [got.weight_sum, got.wz_sum, got.wzz_sum],
        [ref.weight_sum, ref.wz_sum, ref.wzz_sum],
        rtol=1e-12,
    )
    with pytest.raises(ValueError, match=r"values must be finite with shape \(37, 23\)"):
        NormalEquations.from_grid(PART, xc, yc, values.T)
    with pytest.raises(ValueError, match="inside the universe"):
        NormalEquations.from_grid(PART, xc + 1.0, yc, values)


def test_solve__bounds_equal_dense_bounded_least_squares() -> None:
    """Oracle: BVLS on ‖A a − z‖² + ridge ‖a − m‖² with 0 <= a <= 1 (active bounds)."""
    pts = _points(500)
    pts[:, 2] = (pts[:, 2] > 0.1).astype(float) * 1.6 - 0.3  # targets -0.3 and 1.3
    ridge = 1e-2
    A = _dense(PART, pts)
    m = pts[:, 2].mean()
    lhs = np.vstack([A, np.sqrt(ridge) * np.eye(PART.n_rules)])
    rhs = np.concatenate([pts[:, 2], np.sqrt(ridge) * np.full(PART.n_rules, m)])
    expected = scipy.optimize.lsq_linear(lhs, rhs, bounds=(0, 1), method="bvls", tol=1e-14).x
    got = _neq(pts).solve(ridge=ridge, bounds=(0.0, 1.0))
    assert np.any(expected == 0.0) and np.any(expected == 1.0)
    np.testing.assert_allclose(got.ravel(), expected, atol=1e-9)
    with pytest.raises(ValueError, match=r"bounds must be \(lo, hi\) with lo < hi"):
        _neq(pts).solve(bounds=(1.0, 0.0))
    for bad in (True, (1.0,), (0.0, 1.0, 2.0)):  # was: "'bool' object is not iterable", unpacking
        with pytest.raises(TypeError, match=r"bounds must be a pair \(lo, hi\) of numbers, got"):
            _neq(pts).solve(bounds=bad)  # type: ignore[arg-type]


def test_laplacian_gram__is_that_of_its_own_peaks() -> None:
    """``LᵀL / M`` of each partition, read-only, also for two grids of one shape.

    Catches a cache keyed on the grid's shape (the second partition would get the first one's
    penalty) and a cached array that callers could change in place.
    """
    even = UnevenPartition.geometric(k=4, r=1.05, u_max_m=10.0)
    uneven = UnevenPartition.geometric(k=4, r=1.5, u_max_m=10.0)
    assert even.shape == uneven.shape
    for part in (even, uneven, even):
        L = laplacian_matrix(part)
        np.testing.assert_allclose(laplacian_gram(part), L.T @ L / L.shape[0], rtol=1e-14)
    assert not laplacian_gram(even).flags.writeable
