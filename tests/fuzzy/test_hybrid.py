"""Hybrid learning of the SFP peaks: projection, analytic gradient, never worse than fixed peaks."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.hybrid import fit_elevation_hybrid, peak_gradient, project_peaks
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.step_rule import step_schedule
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.fuzzy.training import fit_elevation


def _terrain(n: int, seed: int, noise_m: float = 0.02) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-10.0, 10.0, n)
    y = rng.uniform(0.0, 10.0, n)
    z = 0.3 * np.sin(0.5 * x) + 0.2 * np.cos(0.7 * y) + 0.005 * x * y + rng.normal(0, noise_m, n)
    return np.column_stack([x, y, z])


def _rmse(surface: SugenoSurface, pts: np.ndarray) -> float:
    return float(np.sqrt(np.mean((surface(pts[:, 0], pts[:, 1]) - pts[:, 2]) ** 2)))


def test_project_peaks__feasible_peaks_are_unchanged() -> None:
    p = np.array([0.0, 1.0, 2.5, 4.0, 10.0])
    np.testing.assert_array_equal(project_peaks(p, 0.5), p)


def test_project_peaks__orders_with_the_minimum_gap_and_fixed_ends() -> None:
    p = np.array([-10.0, -2.0, -3.0, 12.0, 9.0, 10.0])
    q = project_peaks(p, 0.5)
    assert q[0] == -10.0
    assert q[-1] == 10.0
    assert np.all(np.diff(q) >= 0.5 - 1e-12)
    np.testing.assert_allclose(project_peaks(q, 0.5), q)  # idempotent


def _projection_by_slsqp(p: np.ndarray, gap: float) -> np.ndarray:
    lo, hi = p[0], p[-1]

    def gaps(v: np.ndarray) -> np.ndarray:
        return np.asarray(np.diff(np.r_[lo, v, hi]) - gap)

    res = minimize(
        lambda v: np.sum((v - p[1:-1]) ** 2),
        np.linspace(lo, hi, p.size)[1:-1],
        constraints=[{"type": "ineq", "fun": gaps}],
        method="SLSQP",
        options={"ftol": 1e-12},
    )
    return np.asarray(np.r_[lo, res.x, hi])


def test_project_peaks__is_the_euclidean_projection() -> None:
    rng = np.random.default_rng(0)
    for _ in range(5):
        p = np.r_[0.0, rng.uniform(-2.0, 12.0, 5), 10.0]
        np.testing.assert_allclose(project_peaks(p, 0.8), _projection_by_slsqp(p, 0.8), atol=1e-5)


def test_project_peaks__two_peaks_and_bad_gaps() -> None:
    np.testing.assert_array_equal(project_peaks([0.0, 1.0], 1.0), [0.0, 1.0])
    with pytest.raises(
        ValueError, match=r"min_gap_m must be in \(0, 0.5\] for these 3 peaks, got 0.6"
    ):
        project_peaks([0.0, 0.2, 1.0], 0.6)
    with pytest.raises(ValueError, match=r"min_gap_m must be a finite number > 0, got 0\.0"):
        project_peaks([0.0, 0.2, 1.0], 0.0)
    with pytest.raises(ValueError, match=r"1-D, finite, with n >= 2, got shape \(1,\)"):
        project_peaks([0.0], 0.1)


def test_peak_gradient__matches_central_differences() -> None:
    pts = _terrain(3000, seed=1)
    part = UnevenPartition.geometric(k=3)
    a = fit_elevation(pts, part).consequents + np.random.default_rng(1).normal(0, 0.05, part.shape)
    px, py = part.x.peaks_m, part.y.peaks_m

    def sse(qx: np.ndarray, qy: np.ndarray) -> float:
        surface = SugenoSurface(UnevenPartition.from_peaks(qx, qy), a)
        return peak_gradient(surface, pts)[0]

    _, gx, gy = peak_gradient(SugenoSurface(part, a), pts)
    h = 1e-6
    for peaks, grad, is_x in ((px, gx, True), (py, gy, False)):
        for i in range(1, peaks.size - 1):
            e = np.zeros(peaks.size)
            e[i] = h
            if is_x:
                num = (sse(px + e, py) - sse(px - e, py)) / (2 * h)
            else:
                num = (sse(px, py + e) - sse(px, py - e)) / (2 * h)
            assert grad[i] == pytest.approx(num, rel=1e-4, abs=1e-6)


def test_fit_elevation_hybrid__moves_the_peaks_to_those_that_generated_the_data() -> None:
    """Data of a zero-order surface whose interior peaks lie 0.5-0.8 m from the initial ones.

    Epoch 0 is the fixed-peak least-squares fit; 20 epochs must bring the peaks to within 5 %
    of their initial distance from the generating ones (measured: 2.8 %), cut the training RMSE
    20-fold (measured: 36-fold) and recover the consequents to 1 cm (3 mm). The returned surface
    is that of the argmin of the recorded curve (epoch 13, not the last). Fails with the gradient reversed, with the step left out or applied
    to one variable only, and when the last epoch is returned.
    """
    part = UnevenPartition.geometric(k=2)
    px, py = part.x.peaks_m.copy(), part.y.peaks_m.copy()
    px[1:-1] += [0.8, -0.5, 0.6]
    py[1] += 0.7
    a = np.random.default_rng(0).normal(0.0, 0.3, part.shape)
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-10.0, 10.0, 3000), rng.uniform(0.0, 10.0, 3000)
    pts = np.column_stack([x, y, SugenoSurface(UnevenPartition.from_peaks(px, py), a)(x, y)])
    fit = fit_elevation_hybrid(pts, part, epochs=20, initial_step=0.1)
    h = fit.history
    assert h.rmse_m[0] == pytest.approx(_rmse(fit_elevation(pts, part), pts), rel=1e-12)
    assert h.best_epoch == np.argmin(h.rmse_m) and h.best_epoch < h.n_epochs - 1
    assert _rmse(fit.surface, pts) == pytest.approx(h.best_rmse_m, rel=1e-12)
    assert h.best_rmse_m < h.rmse_m[0] / 20
    q = fit.surface.partition
    before = np.linalg.norm(np.r_[part.x.peaks_m - px, part.y.peaks_m - py])
    after = np.linalg.norm(np.r_[q.x.peaks_m - px, q.y.peaks_m - py])
    assert after < 0.05 * before
    np.testing.assert_allclose(fit.surface.consequents, a, rtol=0, atol=0.01)
    np.testing.assert_allclose(h.step, step_schedule(h.rmse_m, initial_step=0.1))


def test_fit_elevation_hybrid__peaks_stay_ordered_with_fixed_ends() -> None:
    pts = _terrain(3000, seed=3)
    part = UnevenPartition.geometric(k=3)
    fit = fit_elevation_hybrid(pts, part, epochs=15, initial_step=3.0, min_gap_fraction=0.5)
    for new, old in ((fit.surface.partition.x, part.x), (fit.surface.partition.y, part.y)):
        assert new.lower_m == old.lower_m
        assert new.upper_m == old.upper_m
        assert np.all(np.diff(new.peaks_m) >= 0.5 * np.diff(old.peaks_m).min() - 1e-9)


def test_fit_elevation_hybrid__one_epoch_is_the_least_squares_fit() -> None:
    pts = _terrain(2000, seed=4)
    part = UnevenPartition.geometric(k=2)
    fit = fit_elevation_hybrid(pts, part, epochs=1)
    np.testing.assert_array_equal(fit.surface.consequents, fit_elevation(pts, part).consequents)
    np.testing.assert_array_equal(fit.surface.partition.x.peaks_m, part.x.peaks_m)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"epochs": 0}, ValueError, "epochs must be an integer >= 1, got 0"),
        (
            {"min_gap_fraction": 0.0},
            ValueError,
            "min_gap_fraction must be a finite number > 0 and <= 1",
        ),
        ({"min_gap_fraction": 1.5}, ValueError, "> 0 and <= 1, got 1.5"),
        ({"decrease_rate": 2.0}, ValueError, "decrease_rate must be a finite number > 0 and <= 1"),
        ({"ridge": -1.0}, ValueError, "ridge must be a finite number >= 0"),
    ],
)
def test_fit_elevation_hybrid__rejects_bad_options(
    kwargs: dict[str, object], error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        fit_elevation_hybrid(_terrain(200, seed=5), UnevenPartition.geometric(k=2), **kwargs)  # type: ignore[arg-type]


def test_fit_elevation_hybrid__rejects_bad_inputs() -> None:
    part = UnevenPartition.geometric(k=2)
    with pytest.raises(TypeError, match="partition must be an UnevenPartition, got tuple"):
        fit_elevation_hybrid(_terrain(10, seed=6), (5, 3))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"shape \(n, 3\).*got \(3,\)"):
        fit_elevation_hybrid(np.zeros(3), part)
    with pytest.raises(TrainingError, match="no training point inside the universe"):
        fit_elevation_hybrid([[0.0, 20.0, 1.0]], part)


@pytest.mark.parametrize("d", [10.0, 1000.0])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_fit_elevation_hybrid__translation_translates_surface_and_peaks(
    d: float, axis: int
) -> None:
    pts = _terrain(3000, seed=4)
    pts = pts[pts[:, 0] < 2.0]  # x > 2 m has no data: rules set by the ridge alone
    part = UnevenPartition.geometric(k=3)
    shift = np.zeros(3)
    shift[axis] = d
    moved_part = UnevenPartition.from_peaks(part.x.peaks_m + shift[0], part.y.peaks_m + shift[1])
    base = fit_elevation_hybrid(pts, part, epochs=4)
    moved = fit_elevation_hybrid(pts + shift, moved_part, epochs=4)
    assert moved.history.best_epoch == base.history.best_epoch > 0
    np.testing.assert_allclose(moved.history.rmse_m, base.history.rmse_m, rtol=1e-9)
    b, m = base.surface.partition, moved.surface.partition
    np.testing.assert_allclose(m.x.peaks_m - shift[0], b.x.peaks_m, rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.y.peaks_m - shift[1], b.y.peaks_m, rtol=0, atol=1e-9)
    X, Y = np.meshgrid(np.linspace(-10, 10, 201), np.linspace(0, 10, 101), indexing="ij")
    np.testing.assert_allclose(
        moved.surface(X + shift[0], Y + shift[1]) - shift[2],
        base.surface(X, Y),
        rtol=0,
        atol=1e-6,
    )
