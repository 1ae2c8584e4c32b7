"""Robust ground fit: obstacles lose their pull, the ground keeps it, labels, invariances."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import RobustSettings, fit_ground

PART = UnevenPartition.geometric(k=4, r=1.3, u_max_m=10.0)
SIGMA = 0.02


def _ground(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    return 0.05 * x - 0.03 * y + 0.2  # a plane: the model reproduces it exactly


def _scene(
    seed: int = 0, block: bool = True
) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
    """Ground with noise plus (optionally) a 1.7 m 'person' block of points above it."""
    rng = np.random.default_rng(seed)
    n = 20000
    x, y = rng.uniform(-10, 10, n), rng.uniform(0, 10, n)
    z = _ground(x, y) + rng.normal(0, SIGMA, n)
    is_obstacle = np.zeros(n, dtype=bool)
    if block:
        m = 1500
        bx, by = rng.uniform(-0.8, 0.8, m), rng.uniform(2.5, 3.3, m)
        bz = _ground(bx, by) + rng.uniform(0.1, 1.7, m)
        x, y, z = np.concatenate([x, bx]), np.concatenate([y, by]), np.concatenate([z, bz])
        is_obstacle = np.concatenate([is_obstacle, np.ones(m, dtype=bool)])
    return np.column_stack([x, y, z]), is_obstacle, np.asarray(_ground(x, y))


def _neq(pts: NDArray[np.float64]) -> NormalEquations:
    return NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2])


def _peak_error(a: NDArray[np.float64]) -> float:
    X, Y = np.meshgrid(PART.x.peaks_m, PART.y.peaks_m, indexing="ij")
    return float(np.abs(a - _ground(X, Y)).max())


def test_fit_ground__obstacle_does_not_pull_the_surface() -> None:
    """Plain LSE is pulled > 10 cm by the block; the robust fit stays within 1 cm of the plane.
    A symmetric or disabled down-weighting (e.g. weights always 1) fails the second bound."""
    pts, _, _ = _scene()
    lse_error = _peak_error(_neq(pts).solve())
    fit = fit_ground(_neq(pts))
    assert lse_error > 0.10
    assert _peak_error(fit.consequents) < 0.01
    assert fit.converged


def test_fit_ground__labels_obstacles_not_ground() -> None:
    """≥ 95 % of block points above the taper are labelled, ≤ 0.5 % of ground points."""
    pts, is_obstacle, ground = _scene()
    fit = fit_ground(_neq(pts))
    high = is_obstacle & (pts[:, 2] - ground > 5 * SIGMA)
    assert fit.obstacle[high].mean() >= 0.95
    assert fit.obstacle[~is_obstacle].mean() <= 0.005


def test_fit_ground__scale_estimates_the_ground_noise() -> None:
    """σ from the points below the surface: within 10 % of the true noise despite obstacles."""
    pts, _, _ = _scene()
    assert fit_ground(_neq(pts)).scale_m == pytest.approx(SIGMA, rel=0.1)


def test_fit_ground__no_obstacles_equals_least_squares() -> None:
    """On pure ground the band keeps every point at full weight: the LSE solution (≤ 2 mm)."""
    pts, _, _ = _scene(block=False)
    fit = fit_ground(_neq(pts))
    assert np.abs(fit.consequents - _neq(pts).solve()).max() < 2e-3


@pytest.mark.parametrize("dz", [10.0, 1000.0])
def test_fit_ground__z_translation(dz: float) -> None:
    pts, _, _ = _scene()
    moved = pts.copy()
    moved[:, 2] += dz
    a0, a1 = fit_ground(_neq(pts)).consequents, fit_ground(_neq(moved)).consequents
    np.testing.assert_allclose(a1 - dz, a0, atol=1e-5)


def test_fit_ground__below_ground_outliers_have_bounded_pull() -> None:
    """1 % of points 5 m below (multipath) move the surface by < 2 cm (LSE: > 5 cm)."""
    pts, _, _ = _scene(block=False)
    rng = np.random.default_rng(3)
    idx = rng.choice(pts.shape[0], pts.shape[0] // 100, replace=False)
    pts[idx, 2] -= 5.0
    assert _peak_error(_neq(pts).solve()) > 0.05
    assert _peak_error(fit_ground(_neq(pts)).consequents) < 0.02


def test_fit_ground__bad_input() -> None:
    pts, _, _ = _scene(block=False)
    with pytest.raises(TypeError, match="NormalEquations"):
        fit_ground(pts)  # type: ignore[arg-type]
    no_design = NormalEquations.from_points(
        PART, pts[:, 0], pts[:, 1], pts[:, 2], keep_design=False
    )
    with pytest.raises(ValueError, match="keep their design"):
        fit_ground(no_design)
    with pytest.raises(TypeError, match="RobustSettings"):
        fit_ground(_neq(pts), settings={"band": 2})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="band"):
        RobustSettings(band=0.0)
    with pytest.raises(ValueError, match="max_iterations"):
        RobustSettings(max_iterations=0)


def test_fit_ground__a_start_near_the_solution_converges_to_it_in_fewer_iterations() -> None:
    pts, _, _ = _scene(block=True)
    cold = fit_ground(_neq(pts), smoothing=1e-3)
    warm = fit_ground(_neq(pts), smoothing=1e-3, start_m=cold.consequents)
    assert warm.converged and warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.consequents, cold.consequents, rtol=0, atol=2e-4)
    np.testing.assert_array_equal(warm.obstacle, cold.obstacle)
    with pytest.raises(ValueError, match=r"start_m must be finite with shape \(9, 5\)"):
        fit_ground(_neq(pts), start_m=np.zeros((3, 3)))
