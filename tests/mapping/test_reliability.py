from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

from fuzzyterrain.fuzzy.box_qp import solve_box_qp
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.mapping.reliability import fit_reliability, occupancy_grid

PART = UnevenPartition.geometric()


def _fan(n: int = 20000, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    r = np.sqrt(rng.uniform(0, 100, n))
    th = rng.uniform(np.deg2rad(30), np.deg2rad(150), n)
    return np.c_[r * np.cos(th), r * np.sin(th), np.zeros(n)]


def test_occupancy_grid__marks_cells_with_points() -> None:
    pts = np.array([[-9.95, 0.05, 0.0], [0.01, 9.99, 0.0], [10.0, 10.0, 0.0], [12.0, 1.0, 0.0]])
    grid = occupancy_grid(pts, PART, cell_m=0.1)
    assert grid.occupied.shape == (200, 100)
    assert grid.occupied[0, 0] and grid.occupied[100, 99] and grid.occupied[199, 99]
    assert grid.occupied.sum() == 3  # the point outside the universe is ignored
    np.testing.assert_allclose(grid.x_centres_m[[0, -1]], [-9.95, 9.95])


def test_fit_reliability__values_in_unit_interval_and_mask_follows_data() -> None:
    V = fit_reliability(_fan(60000), PART)  # ~6 points per 0.1 m cell
    assert V.consequents.min() >= 0 and V.consequents.max() <= 1
    rng = np.random.default_rng(1)
    v = V(rng.uniform(-10, 10, 10000), rng.uniform(0, 10, 10000))
    assert np.all((v >= 0) & (v <= 1 + 1e-12))  # convex combination, up to rounding
    assert V(0.0, 5.0) > 0.9  # inside the fan, densely covered
    assert V(-9.5, 0.5) < 0.1  # outside the fan's 30°…150° wedge


def test_fit_reliability__full_coverage_gives_one_and_none_gives_zero() -> None:
    xs, ys = np.meshgrid(np.arange(-9.95, 10, 0.1), np.arange(0.05, 10, 0.1), indexing="ij")
    full = np.c_[xs.ravel(), ys.ravel(), np.zeros(xs.size)]
    np.testing.assert_allclose(fit_reliability(full, PART).consequents, 1.0, atol=1e-5)
    lonely = np.array([[0.0, 5.0, 0.0]])
    assert fit_reliability(lonely, PART).consequents.max() < 0.05


def test_fit_reliability__equals_dense_bounded_least_squares_oracle() -> None:
    pts = _fan(5000)
    part = UnevenPartition.geometric(k=3)
    V = fit_reliability(pts, part, cell_m=0.25, ridge=1e-6)
    grid = occupancy_grid(pts, part, cell_m=0.25)
    X, Y = np.meshgrid(grid.x_centres_m, grid.y_centres_m, indexing="ij")
    A = part.x.memberships(X.ravel())[:, :, None] * part.y.memberships(Y.ravel())[:, None, :]
    A = A.reshape(X.size, -1)
    aug = np.vstack([A, np.sqrt(1e-6) * np.eye(part.n_rules)])
    target = np.r_[grid.occupied.ravel().astype(float), np.zeros(part.n_rules)]
    ref = scipy.optimize.lsq_linear(aug, target, bounds=(0, 1), tol=1e-14, method="bvls").x
    np.testing.assert_allclose(V.consequents.ravel(), ref, atol=1e-7)


def test_solve_box_qp__matches_bvls_on_random_problems() -> None:
    rng = np.random.default_rng(2)
    for _ in range(20):
        A = rng.normal(size=(60, 25))
        v = rng.normal(0.5, 1.0, 60)
        a = solve_box_qp(A.T @ A, A.T @ v, 0.0, 1.0)
        ref = scipy.optimize.lsq_linear(A, v, bounds=(0, 1), method="bvls", tol=1e-14).x
        np.testing.assert_allclose(a, ref, atol=1e-8)
    with pytest.raises(ValueError, match="lo < hi"):
        solve_box_qp(np.eye(2), np.zeros(2), 1.0, 0.0)


@pytest.mark.parametrize(
    ("kw", "exc", "match"),
    [
        ({"cell_m": 0.0}, ValueError, r"cell_m .* must be a finite number > 0 and <= 10, got 0.0"),
        ({"cell_m": 50.0}, ValueError, "cell_m"),
        ({"cell_m": "fine"}, TypeError, r"cell_m .* got 'fine' \(str\)"),
        ({"cell_m": 0.001}, ValueError, r"gives 2e\+08 occupancy cells"),
        ({"ridge": -1.0}, ValueError, "ridge"),
    ],
)
def test_fit_reliability__rejects_bad_options(
    kw: dict[str, object], exc: type[Exception], match: str
) -> None:
    with pytest.raises(exc, match=match):
        fit_reliability(_fan(100), PART, **kw)  # type: ignore[arg-type]


@pytest.mark.parametrize("d", [10.0, 1000.0])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_fit_reliability__translation_translates_the_mask(d: float, axis: int) -> None:
    pts = _fan(20000, seed=2)
    shift = np.zeros(3)
    shift[axis] = d
    moved_part = UnevenPartition.from_peaks(PART.x.peaks_m + shift[0], PART.y.peaks_m + shift[1])
    base = fit_reliability(pts, PART)
    moved = fit_reliability(pts + shift, moved_part)
    np.testing.assert_array_equal(
        occupancy_grid(pts + shift, moved_part).occupied, occupancy_grid(pts, PART).occupied
    )
    X, Y = np.meshgrid(np.linspace(-10, 10, 201), np.linspace(0, 10, 101), indexing="ij")
    np.testing.assert_allclose(moved(X + shift[0], Y + shift[1]), base(X, Y), rtol=0, atol=1e-9)
