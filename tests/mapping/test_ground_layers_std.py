"""The ``elevation_std_m`` layer: local residual variance and the posterior of ``H``."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.integrate import quad

from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import GroundFit, RobustSettings, fit_ground
from fuzzyterrain.fuzzy.smoothing_path import SmoothingPath, posterior_std, smoothing_path
from fuzzyterrain.fuzzy.sugeno import activations, combine
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.ground_layers import local_residual_variance, with_ground_layers
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan.cloud import PointCloud

PART = UnevenPartition.from_peaks(np.linspace(-10, 10, 7), np.linspace(0, 10, 4))  # 7 x 4 rules


def _robust_rms_factor(scale_ratio: float = 1.0) -> float:
    """``sqrt(E[w u²] / E[w])`` for standard Gaussian ``u`` and the default robust weights at a
    robust scale ``scale_ratio`` times the noise's σ: the local σ of Gaussian noise of σ = 1 (the
    Huber tail and the taper shrink the squares, the more the narrower the band)."""
    s = RobustSettings()
    c, t = s.band * scale_ratio, s.taper * scale_ratio

    def w(u: float) -> float:
        if u < -c:
            return c / -u
        if u <= c:
            return 1.0
        return (1 - min((u - c) / t, 1.0) ** 2) ** 2

    def pdf(u: float) -> float:
        return float(np.exp(-u * u / 2) / np.sqrt(2 * np.pi))

    edges = (-np.inf, -c, c, c + t)
    num = sum(quad(lambda u: w(u) * u * u * pdf(u), a, b)[0] for a, b in itertools.pairwise(edges))
    den = sum(quad(lambda u: w(u) * pdf(u), a, b)[0] for a, b in itertools.pairwise(edges))
    return float(np.sqrt(num / den))


def _unit_fit(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> tuple[GroundFit, SmoothingPath]:
    """A plain least-squares fit (λ = 0) dressed as a GroundFit with every weight 1."""
    eq = NormalEquations.from_points(PART, x, y, z)
    a = eq.solve(ridge=1e-9)
    r = z - combine(activations(PART, x, y), a)
    ones = np.ones_like(z)
    g = GroundFit(a, ones, r, ones == 0, 1.0, 1, True, eq)
    return g, smoothing_path(eq, ridge=1e-9)


def _se(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Relative standard error ``sqrt(2 Σφ²) / Σφ`` of each rule's variance, (7, 4)."""
    act = activations(PART, x, y)
    s1, s2 = np.zeros(PART.n_rules), np.zeros(PART.n_rules)
    for rule, strength in zip(act.rule, act.strength, strict=True):
        s1 += np.bincount(rule, strength, minlength=PART.n_rules)
        s2 += np.bincount(rule, strength**2, minlength=PART.n_rules)
    return np.asarray(np.sqrt(2 * s2) / s1).reshape(PART.shape)


def test_local_residual_variance__is_the_local_mean_of_refits_without_each_point() -> None:
    """The oracle: 420 refits, each without one point, and that point's error under it; every
    rule's variance is the strength-weighted mean of those squared errors (1e-6 relative: the
    ridge's pull toward the data's mean changes a little without a point). Catches in-sample
    residuals (their mean is 14 % lower here, 15 points a rule), a leverage of the wrong
    point, and the residuals over residual degrees of freedom of the earlier layer."""
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-10, 10, 420), rng.uniform(0, 10, 420)
    z = 0.1 + 0.02 * x - 0.03 * y + 0.05 * np.sin(x) + rng.normal(0, 0.02, x.size)
    g, path = _unit_fit(x, y, z)
    loo = np.empty_like(z)
    for i in range(z.size):
        keep = np.arange(z.size) != i
        a = NormalEquations.from_points(PART, x[keep], y[keep], z[keep]).solve(ridge=1e-9)
        loo[i] = z[i] - combine(activations(PART, x[i : i + 1], y[i : i + 1]), a)[0]
    act = activations(PART, x, y)
    num, den = np.zeros(PART.n_rules), np.zeros(PART.n_rules)
    for rule, strength in zip(act.rule, act.strength, strict=True):
        num += np.bincount(rule, strength * loo**2, minlength=PART.n_rules)
        den += np.bincount(rule, strength, minlength=PART.n_rules)
    want = (num / den).reshape(PART.shape)
    got = local_residual_variance(g, path, smoothing=0.0)
    np.testing.assert_allclose(got, want, rtol=1e-6)
    in_sample = np.zeros(PART.n_rules)
    for rule, strength in zip(act.rule, act.strength, strict=True):
        in_sample += np.bincount(rule, strength * g.residuals_m**2, minlength=PART.n_rules)
    assert np.mean(in_sample / den) < 0.9 * np.mean(want)  # measured: 0.86


def test_local_residual_variance__weighted_and_smoothed_equals_dense_refits() -> None:
    """Robust-like weights in [0, 1] (ten of them 0) and λ = 0.05: every rule's variance is the
    weighted mean of the errors of dense refits without each point (its weight 0; the penalty's
    scale λW/M and the ridge's mean held fixed, as the leave-one-out identity assumes). Catches a
    leverage without the weight (h = q), a covariance without the smoothing prior, and points of
    weight 0 counted."""
    from fuzzyterrain.fuzzy.laplacian import laplacian_gram

    rng = np.random.default_rng(4)
    x, y = rng.uniform(-10, 10, 300), rng.uniform(0, 10, 300)
    z = 0.1 + 0.02 * x + 0.05 * np.sin(x) + rng.normal(0, 0.02, x.size)
    w = rng.uniform(0.2, 1.0, x.size)
    w[:10] = 0.0
    lam, ridge = 0.05, 1e-6
    eq = NormalEquations.from_points(PART, x, y, z).reweighted(w)
    a = eq.solve(ridge=ridge, smoothing=lam)
    r = z - combine(activations(PART, x, y), a)
    g = GroundFit(a, w, r, w == 0, 0.02, 1, True, eq)
    got = local_residual_variance(g, smoothing_path(eq, ridge=ridge), smoothing=lam)
    mx, my = PART.x.memberships(x), PART.y.memberships(y)
    A = (mx[:, :, None] * my[:, None, :]).reshape(x.size, -1)
    prior = ridge * np.eye(A.shape[1]) + lam * w.sum() * laplacian_gram(PART)
    mean = float(w @ z / w.sum())
    loo = np.zeros_like(z)
    for i in np.flatnonzero(w > 0):
        wi = w.copy()
        wi[i] = 0.0
        ai = np.linalg.solve(A.T @ (wi[:, None] * A) + prior, A.T @ (wi * z) + ridge * mean)
        loo[i] = z[i] - A[i] @ ai
    num = A.T @ (w * loo**2)  # A's columns are the rule strengths of each point
    want = (num / (A.T @ w)).reshape(PART.shape)
    np.testing.assert_allclose(got, want, rtol=1e-6)


def test_local_residual_variance__points_the_fit_interpolates_tell_nothing() -> None:
    """One point per rule (120 points, 15 × 8 rules, λ = 0): the fit interpolates, no residual
    degree of freedom: NaN, not the 1 mm floor (a guard on the leverage capped at 0.99 counted
    1.2 degrees of freedom here and passed)."""
    part = UnevenPartition.from_peaks(np.linspace(-10, 10, 15), np.linspace(0, 10, 8))
    X, Y = np.meshgrid(part.x.peaks_m, part.y.peaks_m, indexing="ij")
    x, y = X.ravel(), Y.ravel()
    z = 0.05 * np.random.default_rng(5).normal(size=x.size)
    eq = NormalEquations.from_points(part, x, y, z)
    a = eq.solve(ridge=1e-9)
    r = z - combine(activations(part, x, y), a)
    ones = np.ones_like(z)
    g = GroundFit(a, ones, r, ones == 0, 1.0, 1, True, eq)
    var = local_residual_variance(g, smoothing_path(eq, ridge=1e-9), smoothing=0.0)
    assert np.all(np.isnan(var))


def _halves(n: int, seed: int) -> np.ndarray:
    """z = 0.02 y with Gaussian noise of 1 cm for x < 0 and 3 cm for x > 0."""
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-10, 10, n), rng.uniform(0, 10, n)
    return np.c_[x, y, 0.02 * y + rng.normal(0, np.where(x < 0, 0.01, 0.03))]


def test_local_residual_variance__each_half_has_its_own_noise() -> None:
    """Robust fit, noise 1 cm on the left, 3 cm on the right: the rules whose support lies in one
    half recover its robust-weighted RMS within 4 standard errors (for Gaussian noise of σ under
    the fit's global scale σ_g that is σ times :func:`_robust_rms_factor` of σ_g / σ: 0.981σ at
    σ_g = σ, about 0.85σ on the right, whose noise the global band clips); the rule on x = 0
    lies between. Catches a global σ (the same value in both halves)."""
    pts = _halves(60000, 1)
    eq = NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2])
    g = fit_ground(eq, smoothing=0.01)
    var = local_residual_variance(g, smoothing_path(g.equations), smoothing=0.01)
    se = _se(pts[:, 0], pts[:, 1])
    assert _robust_rms_factor() == pytest.approx(0.9807, abs=1e-4)
    expected = [(sigma * _robust_rms_factor(g.scale_m / sigma)) ** 2 for sigma in (0.01, 0.03)]
    for cols, want in zip((slice(0, 3), slice(4, 7)), expected, strict=True):
        assert np.all(np.abs(var[cols] / want - 1) < 4 * se[cols])
    assert np.all((var[3] > expected[0]) & (var[3] < expected[1]))
    assert expected[1] / 0.03**2 < 0.8  # the right half's noise is 1.6 σ_g: clipped


def test_local_residual_variance__obstacles_add_nothing() -> None:
    """Noise 1 cm and a 1 m box top, a bush (returns 0.05–0.6 m up) in two rules' supports: every
    rule's σ is that of the noise within 4 standard errors. Catches the obstacle points counted
    (with weight 1: σ of 6 cm and more by the box)."""
    rng = np.random.default_rng(2)
    x, y = rng.uniform(-10, 10, 40000), rng.uniform(0, 10, 40000)
    ground = np.c_[x, y, 0.02 * y + rng.normal(0, 0.01, x.size)]
    bx, by = rng.uniform(3.0, 3.6, 400), rng.uniform(3.0, 3.6, 400)
    sx, sy = rng.uniform(-7.0, -6.0, 400), rng.uniform(6.0, 7.0, 400)
    pts = np.vstack(
        [
            ground,
            np.c_[bx, by, 0.02 * by + 1.0],
            np.c_[sx, sy, 0.02 * sy + rng.uniform(0.05, 0.6, 400)],
        ]
    )
    eq = NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2])
    g = fit_ground(eq, smoothing=0.01)
    assert g.obstacle[-800:].mean() > 0.9
    var = local_residual_variance(g, smoothing_path(g.equations), smoothing=0.01)
    c, se = _robust_rms_factor(), _se(x, y)
    assert np.all(np.abs(var / (c * 0.01) ** 2 - 1) < 4 * se)


def test_with_ground_layers__std_is_local_sigma_times_sqrt_one_plus_q() -> None:
    """The layer is ``sqrt(σ²(x, y) (1 + q))`` with ``σ²`` the Sugeno surface of the local
    variances and ``q`` the posterior variance at unit noise; at a rule's peak ``σ² = σⱼ²``, so
    the left half's std is about 1 cm, the right's 3 cm; shape kept, NaN outside the universe.
    Catches the old global scale and the posterior left unscaled."""
    pts = _halves(60000, 4)
    config = MapConfig.paper(k=3, p=None, train="robust", cell_m=0.5, smoothing=0.01)
    result = build_map(PointCloud(pts), config, evaluate=False)
    fmap, g = result.map, result.ground
    assert g is not None
    part = fmap.partition
    xq = np.array([[part.x.peaks_m[1], part.x.peaks_m[-2]], [0.3, 12.0]])
    yq = np.array([[part.y.peaks_m[1], part.y.peaks_m[1]], [4.1, 5.0]])
    std = fmap.sample(xq, yq)["elevation_std_m"]
    assert std.shape == (2, 2) and np.isnan(std[1, 1])
    path = smoothing_path(g.equations)
    var = local_residual_variance(g, path, smoothing=0.01)
    q = posterior_std(path, xq, yq, smoothing=0.01, sigma2=1.0) ** 2
    s2 = combine(activations(part, xq, yq), var).reshape(xq.shape)
    np.testing.assert_allclose(std, np.sqrt(s2 * (1 + q)), rtol=1e-12)
    assert s2[0, 0] == pytest.approx(var[1, 1], rel=1e-12)
    assert std[0, 0] < 0.011 < 0.02 < std[0, 1]  # about 1 cm on the left, 3 cm on the right


def test_local_residual_variance__nan_without_a_degree_of_freedom() -> None:
    """28 points on 28 rules (each fitted exactly): no σ, so NaN everywhere (as the global
    noise variance raises); 29 points give finite values."""
    xs, ys = np.meshgrid(PART.x.peaks_m, PART.y.peaks_m, indexing="ij")
    x, y = xs.ravel(), ys.ravel()
    z = np.random.default_rng(5).normal(0, 0.01, x.size)
    g, path = _unit_fit(x, y, z)
    assert np.isnan(local_residual_variance(g, path, smoothing=0.0)).all()
    g, path = _unit_fit(np.append(x, 0.5), np.append(y, 0.5), np.append(z, 0.0))
    assert np.isfinite(local_residual_variance(g, path, smoothing=0.0)).all()


def test_local_residual_variance__validation() -> None:
    pts = _halves(2000, 6)
    eq = NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2])
    g = fit_ground(eq)
    with pytest.raises(TypeError, match="ground must be a GroundFit, got dict"):
        local_residual_variance({}, smoothing_path(g.equations), smoothing=0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"path must factorise ground\.equations, got .* other"):
        local_residual_variance(g, smoothing_path(eq), smoothing=0.0)
    with pytest.raises(TypeError, match="path must be a SmoothingPath, got NormalEquations"):
        local_residual_variance(g, g.equations, smoothing=0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="smoothing must be"):
        local_residual_variance(g, smoothing_path(g.equations), smoothing=-1.0)
    no_design = NormalEquations.from_points(
        PART, pts[:, 0], pts[:, 1], pts[:, 2], keep_design=False
    )
    bare = GroundFit(g.consequents, g.weights, g.residuals_m, g.obstacle, 1.0, 1, True, no_design)
    with pytest.raises(ValueError, match="must keep their design"):
        local_residual_variance(bare, smoothing_path(no_design), smoothing=0.0)


def test_with_ground_layers__validation() -> None:
    pts = _halves(2000, 7)
    config = MapConfig.paper(k=3, p=None, train="robust", cell_m=0.5, smoothing=0.01)
    result = build_map(PointCloud(pts), config, evaluate=False)
    g, train = result.ground, pts[result.map.partition.contains(pts[:, 0], pts[:, 1])]
    assert g is not None
    base = build_map(PointCloud(pts), MapConfig.paper(k=3, p=None), evaluate=False).map
    with pytest.raises(TypeError, match="points_m must be a numpy array, got list"):
        with_ground_layers(base, train.tolist(), g, smoothing=0.01, ridge=1e-6)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"points_m must have shape \(2000, 3\)"):
        with_ground_layers(base, train[:-1], g, smoothing=0.01, ridge=1e-6)
    with pytest.raises(ValueError, match="smoothing must be"):
        with_ground_layers(base, train, g, smoothing=-0.01, ridge=1e-6)
    with pytest.raises(TypeError, match="ground must be a GroundFit, got NoneType"):
        with_ground_layers(base, train, None, smoothing=0.01, ridge=1e-6)  # type: ignore[arg-type]


def test_local_residual_variance__noise_free_plane_keeps_the_scale_floor() -> None:
    """A noise-free plane: every residual is ~0, so the local variance is the robust scale's
    floor ``min_scale_m²`` (1 mm), not ~1e-19 m² (a layer no error of the fit lies within)."""
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-10, 10, 3000), rng.uniform(0, 10, 3000)
    eq = NormalEquations.from_points(PART, x, y, 0.1 * x - 0.05 * y + 2.0)
    g = fit_ground(eq)
    var = local_residual_variance(g, smoothing_path(g.equations), smoothing=0.0)
    np.testing.assert_array_equal(var, np.full(PART.shape, RobustSettings().min_scale_m ** 2))
