"""The structure search (issue 10): recovery, validity, budget, held-out scoring, validation."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.errors import FitWarning, TrainingError
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.structure import (
    MAX_STRUCTURE_PARAMETERS,
    MIN_STRUCTURE_PARAMETERS,
    sample_shares,
    search_structure,
)
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.fuzzy.training import fit_elevation

BOX = UnevenPartition.from_peaks([-10.0, 0.0, 10.0], [0.0, 10.0])


def _points(rng: np.random.Generator, n: int, f: object, noise_m: float) -> np.ndarray:
    x = rng.uniform(-10, 10, n)
    y = rng.uniform(0, 10, n)
    z = f(x, y) + rng.normal(0, noise_m, n)  # type: ignore[operator]
    return np.column_stack([x, y, z])


def _truth_rmse(surface: SugenoSurface, f: object) -> float:
    X, Y = (a.ravel() for a in np.meshgrid(np.linspace(-10, 10, 201), np.linspace(0, 10, 101)))
    return float(np.sqrt(np.mean((surface(X, Y) - f(X, Y)) ** 2)))  # type: ignore[operator]


def test_search_structure__recovers_uneven_sfp_better_than_uniform_grid() -> None:
    """A known SFP model with crowded peaks is recovered far better than by a uniform grid of
    the same size. Catches: a search that never moves peaks off a uniform grid (or inserts them
    away from the residual energy), i.e. one no better than the uniform count sweep."""
    rng = np.random.default_rng(0)
    true = UnevenPartition.from_peaks(
        [-10.0, -1.0, -0.5, 0.0, 0.5, 1.0, 10.0], [0.0, 0.5, 1.0, 1.5, 10.0]
    )
    surface = SugenoSurface(true, rng.normal(0, 0.5, true.shape))
    pts = _points(rng, 40_000, surface, 0.01)
    budget = true.n_parameters  # 7 x 5: 47
    search = search_structure(pts, BOX, max_parameters=budget)
    uniform = UnevenPartition.from_peaks(np.linspace(-10, 10, 7), np.linspace(0, 10, 5))
    auto_err = _truth_rmse(fit_elevation(pts, search.partition), surface)
    uniform_err = _truth_rmse(fit_elevation(pts, uniform), surface)
    assert search.chosen.parameters <= budget
    assert auto_err < 0.5 * uniform_err, (auto_err, uniform_err, search.chosen)  # 0.45 measured


def test_search_structure__every_candidate_is_an_ordered_sfp_on_the_universe() -> None:
    """Every scored structure has strictly increasing peaks from the universe's lower to its
    upper bound, and its memberships sum to 1. Catches: an insertion that duplicates a peak,
    leaves the peaks unsorted or moves an end point."""
    rng = np.random.default_rng(1)
    pts = _points(rng, 5000, lambda x, y: np.sin(x) + 0.1 * y**2, 0.02)
    search = search_structure(pts, BOX, max_parameters=80)
    for c in search.candidates:
        for peaks, (lo, hi) in ((c.x_peaks_m, (-10.0, 10.0)), (c.y_peaks_m, (0.0, 10.0))):
            assert np.all(np.diff(peaks) > 0), c
            assert (peaks[0], peaks[-1]) == (lo, hi), c
    mu = search.partition.x.memberships(rng.uniform(-10, 10, 1000))
    np.testing.assert_allclose(mu.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    assert len(search.candidates) > 10


@pytest.mark.parametrize("budget", [8, 11, 20, 57, 143])
def test_search_structure__respects_the_parameter_budget(budget: int) -> None:
    """No scored candidate, and so not the chosen one, has more parameters (rules + MFs) than
    the budget. Catches: a budget counted in rules only, or checked after the insertion."""
    rng = np.random.default_rng(2)
    pts = _points(rng, 5000, lambda x, y: np.cos(x) * np.sin(y), 0.01)
    search = search_structure(pts, BOX, max_parameters=budget)
    assert max(c.parameters for c in search.candidates) <= budget
    assert search.chosen.parameters == search.partition.n_parameters <= budget
    assert search.max_parameters == budget


def test_search_structure__pure_noise_region_gets_no_peak() -> None:
    """Half the universe (x > 0) is a flat plane under strong noise, the other half a bumpy
    surface: the refinement puts its peaks where the bumps are. Catches: scoring by the training
    error instead of the held-out one (measured: the refinement then stalls with 4 peaks on the
    bumps, its insertions into the noisy intervals lowering the training error by too little),
    and a refinement that stops once the noisy intervals are rejected (no tabu)."""
    rng = np.random.default_rng(3)

    def f(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.where(x < 0, np.sin(1.5 * x) * np.cos(y), 0.0)

    x = rng.uniform(-10, 10, 30_000)
    y = rng.uniform(0, 10, 30_000)
    z = f(x, y) + np.where(x < 0, 0.01, 0.3) * rng.normal(size=x.size)
    search = search_structure(np.column_stack([x, y, z]), BOX, max_parameters=400)
    refined = search.candidates[search.path[-1]]  # the end of the greedy refinement
    inner_x = np.asarray(refined.x_peaks_m[1:-1])
    assert np.count_nonzero(inner_x > 0) <= 2, refined.x_peaks_m  # 2.5 and 5 m, while coarse
    assert np.count_nonzero(inner_x < 0) >= 10, refined.x_peaks_m  # the bumps were refined


def test_search_structure__target_gives_the_smallest_structure_that_meets_it() -> None:
    """With a target RMSE the chosen structure meets it and no smaller candidate does.
    Catches: a target read as a budget, or the lowest-score candidate returned regardless."""
    rng = np.random.default_rng(4)
    pts = _points(rng, 10_000, lambda x, y: np.sin(0.5 * x) + 0.05 * y**2, 0.01)
    search = search_structure(pts, BOX, target_rmse_m=0.02)
    assert search.chosen.rmse_estimate_m <= 0.02
    smaller = [c for c in search.candidates if c.parameters < search.chosen.parameters]
    assert smaller and all(c.rmse_estimate_m > 0.02 for c in smaller)
    assert search.stop_reason.startswith("target met")


def test_search_structure__a_target_out_of_reach_warns_and_takes_the_lowest_score() -> None:
    """Was: the lowest-score candidate returned silently (only ``stop_reason`` in summary.json
    told), for ``--target-rmse 0.001`` on 1 cm noise."""
    rng = np.random.default_rng(4)
    pts = _points(rng, 3000, lambda x, y: 0.1 * x, 0.01)
    with pytest.warns(FitWarning, match=r"reaches the target RMSE 0\.001 m: chose the lowest"):
        search = search_structure(pts, BOX, target_rmse_m=0.001, max_parameters=None)
    assert search.chosen.rmse_estimate_m > 0.001
    assert search.chosen.score_m2 == min(c.score_m2 for c in search.candidates)


def test_search_structure__summary_records_candidates_scores_and_time() -> None:
    """The record of summary.json lists every candidate with its score, and the time. Catches:
    a summary that drops the candidates or reports a chosen structure that is not the map's."""
    rng = np.random.default_rng(5)
    pts = _points(rng, 3000, lambda x, y: 0.1 * x, 0.01)
    search = search_structure(pts, BOX, max_parameters=30)
    record = search.summary()
    assert record["candidates_tried"] == len(record["candidates"]) == len(search.candidates)
    assert record["chosen"]["x_peaks_m"] == list(search.partition.x.peaks_m)
    assert all(c["score_m2"] >= 0 for c in record["candidates"])
    assert record["search_time_s"] > 0


def test_sample_shares__raw_and_area_weights() -> None:
    """Training points in a cell share its raw returns (or its area) equally. Catches: shares
    that count the training points twice or ignore the raw density."""
    rng = np.random.default_rng(7)
    # 32 training points -> cells of 0.5 m (16 points per cell): 16 in each of two cells
    train = np.vstack([rng.uniform(0.1, 0.4, (16, 2)), rng.uniform(0.6, 0.9, (16, 2))])
    raw = np.vstack(
        [
            rng.uniform(0.1, 0.4, (48, 2)),  # 3 per training point
            rng.uniform(0.6, 0.9, (16, 2)),  # 1 per training point
            rng.uniform(0.1, 0.4, (10, 2)) + np.array([0.0, 0.5]),  # a cell without training pts
            [[5.0, 5.0]],  # outside the universe
        ]
    )
    shares = sample_shares(train, (0.0, 1.0, 0.0, 1.0), raw_m=raw)
    area = sample_shares(train, (0.0, 1.0, 0.0, 1.0))
    np.testing.assert_array_equal(shares, [3.0] * 16 + [1.0] * 16)
    np.testing.assert_array_equal(area, [1 / 16] * 32)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"max_parameters": 7}, ValueError, "max_parameters must be"),
        ({"max_parameters": MAX_STRUCTURE_PARAMETERS + 1}, ValueError, "max_parameters must be"),
        ({"max_parameters": 20.5}, TypeError, "max_parameters must be"),
        ({"target_rmse_m": 0.0}, ValueError, "target_rmse_m must be"),
        ({"target_rmse_m": float("inf")}, ValueError, "target_rmse_m must be"),
        ({"weights": np.ones(3)}, ValueError, r"weights must be 10 values \(one per point\)"),
        ({"weights": np.zeros(10)}, TrainingError, "no training point with a weight > 0"),
        (
            {"score_weights": -np.ones(10)},
            ValueError,
            "score_weights must be finite and >= 0, got 10 of",
        ),
        ({"ridge": 0.0}, ValueError, "ridge must be"),
    ],
)
def test_search_structure__rejects_bad_arguments(
    kwargs: dict[str, object], error: type[Exception], match: str
) -> None:
    """Each bad argument is refused with what was expected. Catches: a missing check."""
    pts = np.column_stack([np.linspace(-9, 9, 10), np.linspace(1, 9, 10), np.zeros(10)])
    with pytest.raises(error, match=match):
        search_structure(pts, BOX, **kwargs)  # type: ignore[arg-type]


def test_search_structure__default_budget_is_the_reference_and_minimum_is_2x2() -> None:
    """Without a budget or target the budget is the reference's parameter count; the smallest
    budget gives the 2 x 2 structure. Catches: an unbounded default search."""
    rng = np.random.default_rng(6)
    pts = _points(rng, 2000, lambda x, y: 0.1 * x * y, 0.01)
    ref = UnevenPartition.geometric(k=3, r=1.3, u_max_m=10.0)
    assert search_structure(pts, ref).max_parameters == ref.n_parameters == 39
    small = search_structure(pts, BOX, max_parameters=MIN_STRUCTURE_PARAMETERS)
    assert small.partition.shape == (2, 2)
    with pytest.raises(TypeError, match="reference must be an UnevenPartition"):
        search_structure(pts, "box")  # type: ignore[arg-type]
