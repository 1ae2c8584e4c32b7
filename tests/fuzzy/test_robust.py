"""Robust ground fit: obstacles lose their pull, the ground keeps it, labels, invariances."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import RobustSettings, fit_ground
from fuzzyterrain.fuzzy.sugeno import SugenoSurface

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
    with pytest.raises(ValueError, match=r"max_scale_m must be at least min_scale_m = 0.01 m"):
        RobustSettings(min_scale_m=0.01, max_scale_m=0.005)
    with pytest.raises(TrainingError, match="no training point inside the universe"):
        fit_ground(_neq(np.zeros((0, 3))))  # not the envelope's "zero-size array" ValueError


def test_fit_ground__scale_is_clipped_to_max_scale_m() -> None:
    """Ground noise of 0.5 m: the scale stops at the bound (0.2 m by default) and follows the
    data under a wider one (catches a bound that is not applied, or applied as a floor)."""
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-10, 10, 20000), rng.uniform(0, 10, 20000)
    z = _ground(x, y) + rng.normal(0, 0.5, x.size)
    pts = np.column_stack([x, y, z])
    assert fit_ground(_neq(pts)).scale_m == RobustSettings().max_scale_m == 0.2
    wide = fit_ground(_neq(pts), settings=RobustSettings(max_scale_m=2.0)).scale_m
    assert 0.45 < wide < 0.55


def test_fit_ground__a_fit_stopped_at_the_cap_says_so() -> None:
    pts, _, _ = _scene(block=True)
    stopped = fit_ground(_neq(pts), settings=RobustSettings(max_iterations=1))
    assert stopped.iterations == 1 and not stopped.converged
    assert fit_ground(_neq(pts)).converged


def test_fit_ground__a_start_near_the_solution_converges_to_it_in_fewer_iterations() -> None:
    pts, _, _ = _scene(block=True)
    cold = fit_ground(_neq(pts), smoothing=1e-3)
    warm = fit_ground(_neq(pts), smoothing=1e-3, start_m=cold.consequents)
    assert warm.converged and warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.consequents, cold.consequents, rtol=0, atol=2e-4)
    np.testing.assert_array_equal(warm.obstacle, cold.obstacle)
    with pytest.raises(ValueError, match=r"start_m must be finite with shape \(9, 5\)"):
        fit_ground(_neq(pts), start_m=np.zeros((3, 3)))


def _dense_irls(
    pts: NDArray[np.float64], smoothing: float, ridge: float = 1e-6
) -> tuple[NDArray[np.float64], NDArray[np.float64], float, int]:
    """The module docstring's IRLS with a dense design and ``np.linalg.solve`` (the oracle)."""
    from fuzzyterrain.fuzzy.laplacian import laplacian_matrix

    x, y, z = pts.T
    mx, my = PART.x.memberships(x), PART.y.memberships(y)
    A = (mx[:, :, None] * my[:, None, :]).reshape(x.size, -1)
    L = laplacian_matrix(PART)
    s = RobustSettings()

    def solve(w: NDArray[np.float64]) -> NDArray[np.float64]:
        mean = float(w @ z / w.sum())
        system = A.T @ (w[:, None] * A) + ridge * np.eye(A.shape[1])
        system += smoothing * (w.sum() / L.shape[0]) * (L.T @ L)
        return np.asarray(np.linalg.solve(system, A.T @ (w * z) + ridge * mean))

    def weights(r: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        sigma = float(np.median(-r[r < 0])) / 0.6744897501960817
        sigma = min(max(sigma, s.min_scale_m), s.max_scale_m)
        c, t = s.band * sigma, s.taper * sigma
        w = np.where(r > c, (1 - np.minimum((r - c) / t, 1) ** 2) ** 2, 1.0)
        return np.where(r < -c, c / np.abs(r), w), sigma

    a = solve(np.ones_like(z))
    for it in range(1, s.max_iterations + 1):  # noqa: B007 (returned)
        w, _ = weights(z - A @ a)
        a_new = solve(w)
        step, a = float(np.abs(a_new - a).max()), a_new
        if step < s.tol_m:
            break
    w, sigma = weights(z - A @ a)
    return a.reshape(PART.shape), w, sigma, it


@pytest.mark.parametrize("smoothing", [0.0, 1e-3])
def test_fit_ground__equals_a_dense_irls_oracle(smoothing: float) -> None:
    """Consequents, weights, scale and iteration count equal a dense IRLS of the same model.

    Catches a reweighting that pairs weights with the wrong points (cell order against the
    design's order), a scale taken from all residuals instead of those below the surface, a taper
    or Huber branch that differs from the docstring, and a cached Laplacian of another partition.
    """
    rng = np.random.default_rng(7)
    pts, _, _ = _scene(seed=3)
    pts = pts[rng.permutation(pts.shape[0])[:6000]]  # unsorted points: order matters
    start = _neq(pts).solve(smoothing=smoothing)  # the oracle starts from the plain LSE
    plain = RobustSettings(depth=0)  # the oracle's iterations are not accelerated
    fit = fit_ground(_neq(pts), smoothing=smoothing, start_m=start, settings=plain)
    a, w, sigma, iterations = _dense_irls(pts, smoothing)
    assert fit.iterations == iterations
    np.testing.assert_allclose(fit.consequents, a, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(fit.weights, w, rtol=1e-9, atol=1e-12)
    assert fit.scale_m == pytest.approx(sigma, rel=1e-9)


def _walled(
    m: int, person: bool = False, seed: int = 0
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Ground seen from the origin (density ∝ 1/range), and ``m`` points of a 3 m wall along
    y = 6 m, x in [2, 8] m, or (``person``) of a 0.5 × 0.5 × 1.8 m box at (−3, 5) m."""
    rng = np.random.default_rng(seed)
    r, phi = rng.uniform(0.5, 14.0, 20000), rng.uniform(0.0, np.pi, 20000)
    x, y = r * np.cos(phi), r * np.sin(phi)
    keep = (np.abs(x) <= 10) & (y <= 10)
    x, y = x[keep], y[keep]
    z = _ground(x, y) + rng.normal(0, SIGMA, x.size)
    if person:
        ox, oy, h = rng.uniform(-3.25, -2.75, m), rng.uniform(4.75, 5.25, m), 1.8
    else:
        ox, oy, h = rng.uniform(2.0, 8.0, m), 6.0 + rng.normal(0, 0.02, m), 3.0
    oz = _ground(ox, oy) + rng.uniform(0, h, m)
    pts = np.column_stack([np.r_[x, ox], np.r_[y, oy], np.r_[z, oz]])
    return pts, np.r_[np.zeros(x.size, dtype=bool), np.ones(m, dtype=bool)]


def _surface_error(pts: NDArray[np.float64], a: NDArray[np.float64]) -> float:
    """Largest ``|H − ground|`` at the given points, in units of the noise ``SIGMA``."""
    x, y = pts[:, 0], pts[:, 1]
    return float(np.abs(SugenoSurface(PART, a)(x, y) - _ground(x, y)).max() / SIGMA)


@pytest.mark.parametrize("person", [False, True])
def test_fit_ground__dense_wall_or_person_does_not_capture_the_ground(person: bool) -> None:
    """30 000 points of a wall (or 20 000 of a person) outnumber the ground of their cells.

    Catches the start from plain least squares (the old fit): that surface climbs the wall, the
    scale from the points below it grows to ≈ 0.7 m, the band then holds the whole wall and the
    surface ends 92 σ (wall; person: 14 σ) off the ground; the envelope start keeps it within 2 σ."""
    pts, obstacle = _walled(20000 if person else 30000, person=person)
    fit = fit_ground(_neq(pts))
    assert _surface_error(pts[~obstacle], fit.consequents) < 2.0
    assert fit.scale_m == pytest.approx(SIGMA, rel=0.1)
    assert fit.obstacle[obstacle & (fit.residuals_m > 0.2)].all()


def test_fit_ground__envelope_start_converges_in_fewer_iterations_to_the_same_fit() -> None:
    """The lower-envelope start is nearer the answer than plain least squares: fewer iterations
    at one tolerance, and the default fit (``tol_m`` = 0.5 mm) lies within ``tol_m`` of a fit
    converged to 1e-9 m. Catches a start no better than the LSE, and a tolerance that stops
    before the consequents settle (e.g. a test of the step against σ instead of ``tol_m``)."""
    pts, _, _ = _scene(block=True)
    tight = RobustSettings(tol_m=1e-9, max_iterations=1000)
    lse = _neq(pts).solve(smoothing=1e-3)
    from_lse = fit_ground(_neq(pts), smoothing=1e-3, settings=tight, start_m=lse)
    from_envelope = fit_ground(_neq(pts), smoothing=1e-3, settings=tight)
    assert from_envelope.iterations < from_lse.iterations
    default = fit_ground(_neq(pts), smoothing=1e-3)
    assert default.converged and default.iterations <= 5  # measured 3 (LSE start, 1e-4 m: 8)
    err = np.abs(default.consequents - from_envelope.consequents).max()
    assert err <= RobustSettings().tol_m


@pytest.mark.parametrize("person", [False, True])
def test_fit_ground__acceleration_keeps_the_fixed_point_in_fewer_iterations(person: bool) -> None:
    """Iterated to 1e-9 m, the accelerated fit equals the plain IRLS (``depth=0``) to 1e-6 m and
    needs at most 60 % of its iterations (measured 14 of 25, person 10 of 24).

    Catches an extrapolation that is never used (e.g. a history that never holds two moves) or a
    wrong combination of the moves (slower than plain), and a step map that differs between the
    two paths (another fixed point)."""
    pts, _ = _walled(20000 if person else 30000, person=person)
    plain = fit_ground(_neq(pts), settings=RobustSettings(tol_m=1e-9, max_iterations=1000, depth=0))
    fast = fit_ground(_neq(pts), settings=RobustSettings(tol_m=1e-9, max_iterations=1000))
    assert plain.converged and fast.converged
    np.testing.assert_allclose(fast.consequents, plain.consequents, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(fast.obstacle, plain.obstacle)
    assert fast.iterations <= 0.6 * plain.iterations


def test_fit_ground__default_is_within_a_millimetre_of_the_converged_fit() -> None:
    """The default tolerance (5e-4 m on the last move) leaves the consequents within 1 mm of the
    fit iterated to 1e-9 m, in fewer iterations than the plain IRLS at that tolerance (measured
    5 and 8). Catches a lost acceleration and a stop long before the fit settles."""
    pts, _ = _walled(30000)
    converged = fit_ground(_neq(pts), settings=RobustSettings(tol_m=1e-9, max_iterations=1000))
    fit = fit_ground(_neq(pts))
    plain = fit_ground(_neq(pts), settings=RobustSettings(depth=0))
    assert fit.converged and fit.iterations < plain.iterations
    assert np.abs(fit.consequents - converged.consequents).max() < 1e-3


def test_fixed_point__safeguard_falls_back_to_the_plain_step() -> None:
    """On a map where the extrapolation overshoots, a move that grows after an accelerated step
    is followed by the plain step from the last accepted iterate (the assertion on
    ``fallbacks``: it fails with the safeguard removed), and the iterations still reach the
    fixed point. Moves are below 1 cm, so every step may be extrapolated. (The safeguard is
    there for the real scans' erratic steps, not for speed: on this map it converges in 82
    steps, the plain iterations in 71, without the fallback in 34.)"""
    from fuzzyterrain.fuzzy._anderson import fixed_point

    def g(x: NDArray[np.float64]) -> NDArray[np.float64]:
        u = x / 0.01  # a map on the scale of 1 cm
        return 0.01 * np.array([0.2 * np.sin(8 * u[1]) + 0.5, 0.2 * np.cos(8 * u[0])])

    evaluated: list[NDArray[np.float64]] = []

    def step(x: NDArray[np.float64]) -> tuple[NDArray[np.float64], None]:
        evaluated.append(x.copy())
        return g(x), None

    s = RobustSettings(tol_m=1e-11, max_iterations=200)
    a, _, iterations, converged = fixed_point(step, np.zeros(2), s.tol_m, s.max_iterations, s.depth)
    assert converged and iterations < 200
    assert np.abs(g(a) - a).max() < 1e-10
    moves = [float(np.abs(g(x) - x).max()) for x in evaluated]
    fallbacks = [
        k
        for k in range(2, len(evaluated) - 1)
        if moves[k] > moves[k - 1] and np.array_equal(evaluated[k + 1], g(evaluated[k - 1]))
    ]
    assert fallbacks


def test_fit_ground__lift_of_the_start_stays_below_a_wall_that_holds_most_points() -> None:
    """Residuals about a low envelope: 16 000 ground returns 2 cm above it, 60 000 of a 3 m wall.
    Their median (≈ 1.1 m) lies in the wall; the lift finds the ground (within 0.3 σ), and a fit
    with such a wall stays within 3.5 σ of the ground (measured 3.10 σ; without a lift 3.13 σ).
    Catches a lift by the median or the mean of all residuals (that fit ends 91 σ off, in the
    wall)."""
    from fuzzyterrain.fuzzy.robust import _lift

    rng = np.random.default_rng(5)
    ground = 0.02 + rng.normal(0, SIGMA, 16000)
    r = rng.permutation(np.r_[ground, rng.uniform(0.0, 3.0, 60000)])
    assert np.median(r) > 1.0
    assert _lift(r, RobustSettings()) == pytest.approx(0.02, abs=0.3 * SIGMA)
    pts, obstacle = _walled(60000)
    fit = fit_ground(_neq(pts))
    assert _surface_error(pts[~obstacle], fit.consequents) < 3.5


def test_lift__residuals_all_far_above_lift_nothing() -> None:
    """Every sampled residual 5 m above the envelope: all weights 0, the lift stays 0 (catches
    a division by the zero weight sum: nan, and a RuntimeWarning)."""
    from fuzzyterrain.fuzzy.robust import _lift

    assert _lift(np.full(100, 5.0), RobustSettings()) == 0.0
