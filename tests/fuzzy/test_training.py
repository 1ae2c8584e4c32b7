from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import LSQBivariateSpline

from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.laplacian import laplacian_matrix
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.fuzzy.training import fit_elevation

PART = UnevenPartition.geometric()


def _xy(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-10, 10, n), rng.uniform(0, 10, n)


def test_fit_elevation__plane_is_reproduced_exactly() -> None:
    x, y = _xy(5000)
    z = 0.3 * x - 0.2 * y - 1.0
    surf = fit_elevation(np.c_[x, y, z], PART, ridge=0.0)
    xt, yt = _xy(1000, seed=1)
    np.testing.assert_allclose(surf(xt, yt), 0.3 * xt - 0.2 * yt - 1.0, atol=1e-9)
    # the default ridge (MATLAB's 1e-6) biases by far less than a micrometre here
    np.testing.assert_allclose(
        fit_elevation(np.c_[x, y, z], PART)(xt, yt), 0.3 * xt - 0.2 * yt - 1, atol=1e-6
    )


def test_fit_elevation__model_sampled_from_itself_is_recovered() -> None:
    truth = SugenoSurface(PART, np.random.default_rng(3).normal(size=PART.shape))
    x, y = _xy(20000)
    surf = fit_elevation(np.c_[x, y, truth(x, y)], PART, ridge=0.0)
    np.testing.assert_allclose(surf.consequents, truth.consequents, atol=1e-9)


def test_fit_elevation__equals_lsq_bivariate_spline_oracle() -> None:
    x, y = _xy(8000, seed=5)
    z = np.sin(x / 2) + 0.05 * y**2 + np.random.default_rng(6).normal(0, 0.05, x.size)
    surf = fit_elevation(np.c_[x, y, z], PART, ridge=0.0)
    spline = LSQBivariateSpline(
        x, y, z, PART.x.peaks_m[1:-1], PART.y.peaks_m[1:-1], kx=1, ky=1, bbox=[-10, 10, 0, 10]
    )
    xt, yt = _xy(2000, seed=7)
    np.testing.assert_allclose(surf(xt, yt), spline.ev(xt, yt), atol=1e-9)


def test_normal_equations__match_dense_design_matrix() -> None:
    x, y = _xy(300)
    z = np.cos(x) * y
    eq = NormalEquations.from_points(PART, x, y, z).shifted_to(0.0)
    A = (PART.x.memberships(x)[:, :, None] * PART.y.memberships(y)[:, None, :]).reshape(300, -1)
    np.testing.assert_allclose(eq.gram, A.T @ A, atol=1e-12)
    np.testing.assert_allclose(eq.rhs, A.T @ z, atol=1e-12)
    assert eq.n_points == 300


def test_fit_elevation__points_outside_the_universe_are_ignored() -> None:
    x, y = _xy(3000)
    z = 0.1 * x
    inside = np.c_[x, y, z]
    outside = np.array([[11.0, 5.0, 100.0], [0.0, -0.5, 100.0], [0.0, 10.5, -100.0]])
    a = fit_elevation(inside, PART).consequents
    b = fit_elevation(np.vstack([inside, outside]), PART).consequents
    np.testing.assert_array_equal(a, b)


def test_fit_elevation__rules_without_data_do_not_break_the_solve() -> None:
    x, y = _xy(4000)
    keep = x < 0  # right half of the universe has no data
    pts = np.c_[x[keep], y[keep], np.full(keep.sum(), -1.0)]
    surf = fit_elevation(pts, PART)
    assert np.all(np.isfinite(surf.consequents))
    np.testing.assert_allclose(surf(-5.0, 5.0), -1.0, atol=1e-6)
    # no data: the ridge pulls toward the mean elevation, not toward z = 0
    np.testing.assert_allclose(surf.consequents[-1], -1.0, atol=1e-12)
    with pytest.raises(TrainingError, match=r"singular \(\d+ rules without data\); use a ridge or"):
        fit_elevation(pts, PART, ridge=0.0)
    # 50 points on a line, no ridge: the Laplacian (planes in its null space) leaves
    # consequents free whatever its weight; the message names both causes and both remedies
    on_line = np.linspace(-9.0, 9.0, 50)
    line = np.c_[on_line, np.full(50, 5.0), on_line]
    with pytest.raises(TrainingError, match=r"leave consequents free, or the smoothing weight 1 "):
        fit_elevation(line, PART, ridge=0.0, smoothing=1.0)
    assert np.all(np.isfinite(fit_elevation(line, PART, smoothing=1.0).consequents))  # a ridge
    # was: "singular ...; use a ridge or smoothing weight > 0" with the smoothing weight at 1e16
    with pytest.raises(TrainingError, match=r"smoothing weight 1e\+16 is too large for the data"):
        fit_elevation(pts, PART, smoothing=1e16)


def test_fit_elevation__smoothing_keeps_planes_and_fills_gaps_smoothly() -> None:
    x, y = _xy(4000)
    keep = x < 0
    z = 0.2 * x + 0.1 * y - 1
    pts = np.c_[x[keep], y[keep], z[keep]]
    smooth = fit_elevation(pts, PART, smoothing=1.0, ridge=0.0)
    # the Laplacian annihilates planes, so the plane extends into the data-less half
    np.testing.assert_allclose(smooth(7.0, 5.0), 0.2 * 7 + 0.1 * 5 - 1, atol=1e-8)
    L = laplacian_matrix(PART)
    plane = np.add.outer(0.2 * PART.x.peaks_m, 0.1 * PART.y.peaks_m)
    np.testing.assert_allclose(L @ plane.ravel(), 0.0, atol=1e-12)


def test_fit_elevation__smoothing_reduces_roughness() -> None:
    x, y = _xy(2000)
    z = np.random.default_rng(1).normal(0, 1.0, x.size)
    L = laplacian_matrix(PART)
    rough = np.linalg.norm(L @ fit_elevation(np.c_[x, y, z], PART).consequents.ravel())
    smooth = np.linalg.norm(
        L @ fit_elevation(np.c_[x, y, z], PART, smoothing=10.0).consequents.ravel()
    )
    assert smooth < 0.2 * rough


@pytest.mark.parametrize(
    ("points", "kw", "exc", "match"),
    [
        (np.zeros((5, 2)), {}, ValueError, r"shape \(n, 3\)"),
        (np.array([[0.0, 1.0, np.nan]]), {}, ValueError, "1 of 1 rows hold NaN"),
        (np.array([[20.0, 1.0, 0.0]]), {}, TrainingError, "no training point inside the universe"),
        (
            np.array([[0.0, 1.0, 0.0]]),
            {"ridge": -1.0},
            ValueError,
            "ridge must be a finite number >= 0",
        ),
        (np.array([[0.0, 1.0, 0.0]]), {"smoothing": float("inf")}, ValueError, "smoothing"),
        (
            np.array([[0.0, 1.0, 0.0]]),
            {"smoothing": "a lot"},
            TypeError,
            r"smoothing must be a finite number >= 0, got 'a lot' \(str\)",
        ),
    ],
)
def test_fit_elevation__rejects_bad_input(
    points: np.ndarray, kw: dict[str, object], exc: type[Exception], match: str
) -> None:
    with pytest.raises(exc, match=match):
        fit_elevation(points, PART, **kw)  # type: ignore[arg-type]


def test_fit_elevation__rejects_non_partition() -> None:
    with pytest.raises(TypeError, match="UnevenPartition"):
        fit_elevation(np.zeros((3, 3)), "15x8")  # type: ignore[arg-type]


def _wedge_terrain(n: int, seed: int = 0) -> np.ndarray:
    """Rough ground seen from a scanner: a 60° wedge ahead, so many rules have no data."""
    rng = np.random.default_rng(seed)
    r = 10 * np.sqrt(rng.uniform(0.01, 1, n))
    th = rng.uniform(np.deg2rad(60), np.deg2rad(120), n)
    x, y = r * np.cos(th), r * np.sin(th)
    return np.c_[x, y, -0.7 + 0.3 * np.sin(x) * np.cos(0.5 * y) + rng.normal(0, 0.02, n)]


def _nodes(part: UnevenPartition, step_m: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    x0, x1, y0, y1 = part.bounds_m
    xs = x0 + np.arange(round((x1 - x0) / step_m) + 1) * step_m
    ys = y0 + np.arange(round((y1 - y0) / step_m) + 1) * step_m
    return np.meshgrid(np.minimum(xs, x1), np.minimum(ys, y1), indexing="ij")


def _shifted(part: UnevenPartition, dx: float, dy: float) -> UnevenPartition:
    return UnevenPartition.from_peaks(part.x.peaks_m + dx, part.y.peaks_m + dy)


@pytest.mark.parametrize("d", [10.0, 1000.0])
@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("smoothing", [0.0, 1e-3])
def test_fit_elevation__translation_translates_the_surface(
    d: float, axis: int, smoothing: float
) -> None:
    pts = _wedge_terrain(3000)
    shift = np.zeros(3)
    shift[axis] = d
    base = fit_elevation(pts, PART, smoothing=smoothing)
    moved = fit_elevation(pts + shift, _shifted(PART, *shift[:2]), smoothing=smoothing)
    X, Y = _nodes(PART)
    np.testing.assert_allclose(
        moved(X + shift[0], Y + shift[1]) - shift[2], base(X, Y), rtol=0, atol=1e-6
    )
    np.testing.assert_allclose(moved.consequents - shift[2], base.consequents, rtol=0, atol=1e-6)
