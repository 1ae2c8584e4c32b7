"""First-order Gaussian ANFIS of [23]: structure, exact planes, analytic gradient, hybrid learning."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyterrain.baselines.anfis_first_order import (
    FirstOrderAnfis,
    fit_first_order_anfis,
    initial_sigmas,
    normalised_gaussians,
    squared_error_gradient,
)
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.step_rule import TrainingHistory, has_converged, step_schedule


def _terrain(n: int, seed: int, noise_m: float = 0.02) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-10.0, 10.0, n)
    y = rng.uniform(0.0, 10.0, n)
    z = 0.3 * np.sin(0.5 * x) + 0.2 * np.cos(0.7 * y) + 0.005 * x * y + rng.normal(0, noise_m, n)
    return np.column_stack([x, y, z])


def _rmse(model: FirstOrderAnfis, pts: np.ndarray) -> float:
    return float(np.sqrt(np.mean((model(pts[:, 0], pts[:, 1]) - pts[:, 2]) ** 2)))


def test_initial_sigmas__half_maximum_half_way_to_the_farther_neighbour() -> None:
    c = np.array([0.0, 1.0, 3.0, 4.0])
    s = initial_sigmas(c)
    gap = np.array([1.0, 2.0, 2.0, 1.0])
    np.testing.assert_allclose(s, gap / (2 * math.sqrt(2 * math.log(2))))
    mu_at_half_gap = np.exp(-((gap / 2) ** 2) / (2 * s**2))
    np.testing.assert_allclose(mu_at_half_gap, 0.5)


def test_initial_sigmas__rejects_unsorted_centres() -> None:
    with pytest.raises(ValueError, match=r"strictly increasing, n >= 2, got \[1.0, 0.0\]"):
        initial_sigmas([1.0, 0.0])


def test_normalised_gaussians__sum_to_one_far_from_every_centre() -> None:
    m = normalised_gaussians(
        np.array([0.0, 1e3, -1e3]), np.array([-1.0, 1.0]), np.array([0.1, 0.1])
    )
    np.testing.assert_allclose(m.sum(axis=1), 1.0)
    np.testing.assert_array_equal(m[1], [0.0, 1.0])


def test_fit_first_order_anfis__paper_structure_has_406_parameters() -> None:
    model = fit_first_order_anfis(_terrain(2000, seed=0), epochs=1)
    assert model.shape == (15, 8)
    assert model.n_rules == 120
    assert model.n_parameters == 406
    assert model.consequents.shape == (3, 15, 8)


def test_fit_first_order_anfis__a_plane_is_reproduced_exactly() -> None:
    pts = _terrain(3000, seed=1, noise_m=0.0)
    pts[:, 2] = 0.7 + 0.05 * pts[:, 0] - 0.12 * pts[:, 1]
    model = fit_first_order_anfis(pts, UnevenPartition.geometric(k=3), epochs=3)
    assert model.history.rmse_m.max() < 1e-6
    q = _terrain(500, seed=2)
    np.testing.assert_allclose(
        model(q[:, 0], q[:, 1]), 0.7 + 0.05 * q[:, 0] - 0.12 * q[:, 1], atol=1e-5
    )


def test_squared_error_gradient__matches_central_differences() -> None:
    rng = np.random.default_rng(3)
    pts = _terrain(400, seed=3)
    part = UnevenPartition.geometric(k=2)
    cx, cy = part.x.peaks_m + rng.normal(0, 0.1, 5), part.y.peaks_m + rng.normal(0, 0.1, 3)
    sx, sy = initial_sigmas(part.x.peaks_m) * 1.3, initial_sigmas(part.y.peaks_m) * 0.8
    abc = rng.normal(0.0, 0.3, (3, 5, 3))
    premise = np.concatenate([cx, sx, cy, sy])

    def sse(p: np.ndarray) -> float:
        return squared_error_gradient((p[:5], p[5:10], p[10:13], p[13:]), abc, pts)[0]

    _, grad = squared_error_gradient((cx, sx, cy, sy), abc, pts)
    h = 1e-6
    numeric = np.array(
        [(sse(premise + h * e) - sse(premise - h * e)) / (2 * h) for e in np.eye(premise.size)]
    )
    np.testing.assert_allclose(grad, numeric, rtol=1e-5, atol=1e-6 * np.abs(numeric).max())


def _first_order_model(
    centres_x_m: np.ndarray, centres_y_m: np.ndarray, consequents: np.ndarray
) -> FirstOrderAnfis:
    """A given first-order model of [23] on the universe |x| <= 10 m, 0 <= y <= 10 m."""
    return FirstOrderAnfis(
        centres_x_m=centres_x_m,
        sigmas_x_m=initial_sigmas(centres_x_m),
        centres_y_m=centres_y_m,
        sigmas_y_m=initial_sigmas(centres_y_m),
        consequents=consequents,
        bounds_m=(-10.0, 10.0, 0.0, 10.0),
        history=TrainingHistory(rmse_m=np.zeros(1), step=np.zeros(1), best_epoch=0, fit_time_s=0),
    )


def _sampled(model: FirstOrderAnfis, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-10.0, 10.0, n), rng.uniform(0.0, 10.0, n)
    return np.column_stack([x, y, model(x, y)])


def test_fit_first_order_anfis__a_model_sampled_from_itself_is_recovered() -> None:
    """Data of a first-order model with the initial premises and random consequents.

    Epoch 0 (least squares on the initial MFs) recovers the consequents up to the ridge (1e-6);
    later epochs move the premises by a step of fixed length and fit worse, so the returned model
    must be epoch 0. Fails with the y column of the design used for x, with the y memberships
    out of order in the design rows, and when the last epoch is returned.
    """
    part = UnevenPartition.geometric(k=2)
    abc = np.random.default_rng(10).normal(0.0, 0.3, (3, 5, 3))
    truth = _first_order_model(part.x.peaks_m, part.y.peaks_m, abc)
    model = fit_first_order_anfis(_sampled(truth, 2000, seed=11), part, epochs=3)
    h = model.history
    assert h.rmse_m[0] < 1e-6 < h.rmse_m[1:].min()
    assert h.best_epoch == 0
    np.testing.assert_allclose(model.consequents, abc, rtol=0, atol=1e-4)
    np.testing.assert_array_equal(model.centres_x_m, part.x.peaks_m)
    np.testing.assert_array_equal(model.sigmas_y_m, initial_sigmas(part.y.peaks_m))


def test_fit_first_order_anfis__moving_the_centres_toward_the_generating_ones_helps() -> None:
    """Data of a first-order model whose interior centres lie up to 0.6 m from the initial ones.

    The least-squares start cannot fit it (epoch 0); nine epochs of hybrid learning must more
    than halve the training RMSE (0.0137 m -> 0.0058 m) and bring the centres closer to the
    generating ones (distance × 0.83). With a large step the
    curve goes up and down: the returned model is that of the argmin of the recorded curve, not
    the last epoch, and its RMSE is the recorded one; refitting with ``best + 1`` epochs ends on
    the same model. Fails with the gradient step reversed or left out, with the centres' part of
    the step applied to the widths, and when the last epoch or the parameters after the step
    are returned.
    """
    part = UnevenPartition.geometric(k=2)
    cx, cy = part.x.peaks_m.copy(), part.y.peaks_m.copy()
    cx[1:-1] += [0.6, -0.3, 0.4]
    cy[1] += 0.5
    abc = np.random.default_rng(0).normal(0.0, 0.3, (3, 5, 3))
    pts = _sampled(_first_order_model(cx, cy, abc), 3000, seed=12)
    model = fit_first_order_anfis(pts, part, epochs=9, initial_step=0.2)
    h = model.history
    start = fit_first_order_anfis(pts, part, epochs=1)
    assert h.rmse_m[0] == start.history.rmse_m[0]
    assert h.rmse_m[0] == pytest.approx(_rmse(start, pts), rel=1e-9)
    assert h.best_epoch == np.argmin(h.rmse_m) and 0 < h.best_epoch < h.n_epochs - 1
    assert h.best_rmse_m < 0.5 * h.rmse_m[0]
    assert _rmse(model, pts) == pytest.approx(h.best_rmse_m, rel=1e-9)
    before = np.linalg.norm(np.r_[part.x.peaks_m - cx, part.y.peaks_m - cy])
    after = np.linalg.norm(np.r_[model.centres_x_m - cx, model.centres_y_m - cy])
    assert after < 0.9 * before
    again = fit_first_order_anfis(pts, part, epochs=h.best_epoch + 1, initial_step=0.2)
    np.testing.assert_array_equal(again.history.rmse_m, h.rmse_m[: h.best_epoch + 1])
    np.testing.assert_array_equal(again.consequents, model.consequents)
    np.testing.assert_allclose(h.step, step_schedule(h.rmse_m, initial_step=0.2))
    assert h.fit_time_s > 0


def test_fit_first_order_anfis__ignores_points_outside_and_is_nan_there() -> None:
    pts = _terrain(2000, seed=6)
    far = np.array([[50.0, 5.0, 1e6], [0.0, -3.0, -1e6]])
    a = fit_first_order_anfis(pts, UnevenPartition.geometric(k=2), epochs=2)
    b = fit_first_order_anfis(np.vstack([pts, far]), UnevenPartition.geometric(k=2), epochs=2)
    np.testing.assert_array_equal(a.consequents, b.consequents)
    assert np.isnan(a(far[:, 0], far[:, 1])).all()
    assert a(np.zeros((2, 3)), np.ones((2, 3))).shape == (2, 3)


def test_first_order_anfis__arrays_are_read_only_and_validated() -> None:
    model = fit_first_order_anfis(_terrain(500, seed=7), UnevenPartition.geometric(k=2), epochs=1)
    with pytest.raises(ValueError, match="read-only"):
        model.consequents[0, 0, 0] = 1.0
    with pytest.raises(
        ValueError, match=r"consequents must be finite with shape \(3, 5, 3\), got \(5, 3\)"
    ):
        FirstOrderAnfis(
            centres_x_m=model.centres_x_m,
            sigmas_x_m=model.sigmas_x_m,
            centres_y_m=model.centres_y_m,
            sigmas_y_m=model.sigmas_y_m,
            consequents=model.consequents[0],
            bounds_m=model.bounds_m,
            history=model.history,
        )
    with pytest.raises(ValueError, match="sigmas_x_m and sigmas_y_m must be > 0"):
        FirstOrderAnfis(
            centres_x_m=model.centres_x_m,
            sigmas_x_m=-model.sigmas_x_m,
            centres_y_m=model.centres_y_m,
            sigmas_y_m=model.sigmas_y_m,
            consequents=model.consequents,
            bounds_m=model.bounds_m,
            history=model.history,
        )


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"epochs": 0}, ValueError, "epochs must be an integer >= 1, got 0"),
        ({"epochs": 2.0}, ValueError, "epochs must be an integer >= 1, got 2.0"),
        ({"ridge": 0.0}, ValueError, "ridge must be a finite number > 0, got 0.0"),
        ({"ridge": np.nan}, ValueError, "ridge must be a finite number > 0"),
        ({"initial_step": -1.0}, ValueError, "initial_step must be a finite number > 0"),
        ({"partition": "15x8"}, TypeError, "partition must be an UnevenPartition or None, got str"),
    ],
)
def test_fit_first_order_anfis__rejects_bad_options(
    kwargs: dict[str, object], error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        fit_first_order_anfis(_terrain(100, seed=8), **kwargs)  # type: ignore[arg-type]


def test_fit_first_order_anfis__rejects_bad_points() -> None:
    with pytest.raises(ValueError, match=r"shape \(n, 3\).*got \(10, 2\)"):
        fit_first_order_anfis(np.zeros((10, 2)))
    with pytest.raises(ValueError, match=r"must be finite and within ±1e\+09 m; 1 of 2 rows"):
        fit_first_order_anfis([[0.0, 1.0, np.nan], [0.0, 1.0, 0.0]])
    with pytest.raises(TrainingError, match="no training point inside the universe"):
        fit_first_order_anfis([[50.0, 1.0, 0.0]])


def test_squared_error_gradient__rejects_mismatched_shapes() -> None:
    c, s = np.zeros(3), np.ones(3)
    pts = np.zeros((4, 3))
    with pytest.raises(ValueError, match=r"matching 1-D shapes, got \(3,\), \(2,\)"):
        squared_error_gradient((c, s[:2], c, s), np.zeros((3, 3, 3)), pts)
    with pytest.raises(ValueError, match="widths σ_x and σ_y must be > 0"):
        squared_error_gradient((c, -s, c, s), np.zeros((3, 3, 3)), pts)
    with pytest.raises(ValueError, match=r"shape \(3, n_x, n_y\) = \(3, 3, 3\), got \(3, 3\)"):
        squared_error_gradient((c, s, c, s), np.zeros((3, 3)), pts)


def test_has_converged__true_first_when_the_best_gains_less_than_tol_over_the_window() -> None:
    """Catches a rule that compares with the last epoch instead of the best, or is absolute.

    Improvement of the best RMSE over the last 2 epochs: 0.5 → 0.39995 (20 %), then
    0.4 → 0.39994 (1.5e-4 relative, < 1e-3): converged only at 5 epochs. An absolute rule
    (0.4 − 0.39994 = 6e-5 < 1e-3) would already fire at 4 epochs (0.5 → 0.39995 is 0.1 m, no);
    with the RMSE scaled by 1e-3 an absolute rule fires at 4, the relative one still at 5.
    """
    curve = np.array([1.0, 0.5, 0.4, 0.39995, 0.39994])
    for scale in (1.0, 1e-3):
        got = [has_converged(curve[:n] * scale, tol=1e-3, window=2) for n in range(1, 6)]
        assert got == [False, False, False, False, True], scale


def test_has_converged__a_rise_after_the_best_counts_as_no_gain() -> None:
    """Catches a rule on the last RMSE: the curve rises, the best does not improve in the window."""
    assert has_converged([1.0, 0.2, 0.3, 0.25], tol=1e-4, window=2)
    assert not has_converged([1.0, 0.2, 0.3, 0.19], tol=1e-4, window=2)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tol": 0.0, "window": 3}, "tol must be a finite number > 0 and < 1, got 0.0."),
        ({"tol": 1e-3, "window": 0}, "window must be an integer >= 1, got 0"),
    ],
)
def test_has_converged__rejects_bad_settings(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        has_converged([1.0, 0.5], **kwargs)  # type: ignore[arg-type]


def test_fit_first_order_anfis__tol_stops_at_the_first_converged_epoch() -> None:
    """Catches a fit that ignores ``tol`` (runs to the cap) or stops one epoch late or early."""
    pts = _terrain(3000, seed=4)
    model = fit_first_order_anfis(
        pts, UnevenPartition.geometric(k=3), epochs=500, initial_step=0.1, tol=1e-3, window=5
    )
    h = model.history
    assert model.converged and h.n_epochs < 500
    assert has_converged(h.rmse_m, tol=1e-3, window=5)
    assert not has_converged(h.rmse_m[:-1], tol=1e-3, window=5)
    assert h.best_rmse_m == h.rmse_m.min() and h.step.size == h.n_epochs


def test_fit_first_order_anfis__converged_beats_ten_epochs_by_a_measured_margin() -> None:
    """Catches a converged fit that keeps an early epoch or does not train longer than 10 epochs.

    Measured on this scene (1500 points, 5 mm noise, 7 × 4, step 0.1): 10 epochs 0.0049856 m,
    converged (tol 1e-4, window 10, 63 epochs) 0.0048566 m, 0.974 × the 10-epoch RMSE.
    """
    pts = _terrain(1500, seed=5, noise_m=0.005)
    part = UnevenPartition.geometric(k=3)
    ten = fit_first_order_anfis(pts, part, epochs=10, initial_step=0.1)
    conv = fit_first_order_anfis(pts, part, epochs=400, initial_step=0.1, tol=1e-4, window=10)
    assert conv.converged
    assert conv.history.best_rmse_m <= 0.98 * ten.history.best_rmse_m
    assert _rmse(conv, pts) == pytest.approx(conv.history.best_rmse_m, rel=1e-9)


def test_fit_first_order_anfis__validation_points_pick_the_epoch_kept() -> None:
    """Catches a fit that keeps the lowest *training* RMSE epoch although validation points are
    given, or stops by the training curve: the kept epoch is the validation curve's minimum."""
    pts = _terrain(1200, seed=6)
    part = UnevenPartition.geometric(k=3)
    model = fit_first_order_anfis(
        pts[:1000], part, epochs=60, initial_step=0.3, tol=1e-3, window=5, validation_m=pts[1000:]
    )
    val = model.validation_rmse_m
    assert val is not None and val.size == model.history.n_epochs
    assert model.history.best_epoch == int(np.argmin(val))
    assert has_converged(val, tol=1e-3, window=5) or val.size == 60
    q = pts[1000:]
    got = float(np.sqrt(np.mean((model(q[:, 0], q[:, 1]) - q[:, 2]) ** 2)))
    assert got == pytest.approx(val.min(), rel=1e-9)
