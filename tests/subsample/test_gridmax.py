"""Grid-max sub-sampling: known answers, ties, brute-force agreement, input checks."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.subsample.gridmax import grid_cell_counts, grid_max_subsample


def _cloud(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-10.0, 10.0, n)
    y = rng.uniform(0.0, 10.0, n)
    z = 0.3 * np.sin(0.5 * x) + 0.2 * np.cos(0.7 * y) + rng.normal(0.0, 0.05, n)
    return np.column_stack([x, y, z])


def test_grid_cell_counts__whole_numbers_of_cells_are_not_rounded_up() -> None:
    assert grid_cell_counts(0.1) == (200, 100)
    assert grid_cell_counts(0.3) == (67, 34)
    assert grid_cell_counts(30.0) == (1, 1)


def test_grid_max_subsample__known_answer() -> None:
    pts = [
        [0.01, 0.01, 1.0],  # cell (100, 0)
        [0.05, 0.09, 3.0],  # same cell, higher
        [0.15, 0.05, 2.0],  # cell (101, 0)
        [-9.99, 9.99, 0.5],  # cell (0, 99)
    ]
    sub = grid_max_subsample(pts)
    assert sub.method == "grid-max"
    assert sub.source_shape == (4,)
    np.testing.assert_array_equal(sub.index, [3, 1, 2])  # ordered by cell, x-major
    np.testing.assert_array_equal(sub.points_m[:, 2], [0.5, 3.0, 2.0])


def test_grid_max_subsample__ties_go_to_the_smallest_index() -> None:
    pts = [[0.02, 0.02, 1.0], [0.03, 0.03, 2.0], [0.04, 0.04, 2.0], [0.05, 0.05, 2.0]]
    assert grid_max_subsample(pts).index.tolist() == [1]
    assert grid_max_subsample(pts[::-1]).index.tolist() == [0]


def test_grid_max_subsample__matches_brute_force() -> None:
    pts = _cloud(5000, seed=1)
    pts[::7, 2] = np.round(pts[::7, 2], 1)  # create some ties
    sub = grid_max_subsample(pts, cell_m=0.5)
    best: dict[tuple[int, int], int] = {}
    for k, (x, y, z) in enumerate(pts):
        cell = (min(int((x + 10) / 0.5), 39), min(int(y / 0.5), 19))
        if cell not in best or z > pts[best[cell], 2]:
            best[cell] = k
    assert sorted(sub.index.tolist()) == sorted(best.values())


def test_grid_max_subsample__at_most_one_point_per_cell_and_each_is_the_cell_max() -> None:
    pts = _cloud(20000, seed=2)
    sub = grid_max_subsample(pts)
    cells = np.floor((sub.points_m[:, :2] - [-10.0, 0.0]) / 0.1).astype(int)
    assert len({tuple(c) for c in cells}) == sub.n_points
    assert sub.n_points <= 200 * 100
    np.testing.assert_array_equal(sub.points_m, pts[sub.index])


def test_grid_max_subsample__skips_outside_and_non_finite_rows_keeps_the_upper_edge() -> None:
    pts = np.array(
        [
            [10.0, 10.0, 1.0],  # on the far corner: last cell
            [10.5, 5.0, 9.0],  # outside in x
            [0.0, -0.1, 9.0],  # outside in y
            [np.nan, 1.0, 9.0],
            [1.0, 1.0, np.inf],
        ]
    )
    sub = grid_max_subsample(pts)
    assert sub.index.tolist() == [0]


def test_grid_max_subsample__organised_cloud_keeps_its_shape() -> None:
    pts = _cloud(600, seed=3).reshape(20, 30, 3)
    sub = grid_max_subsample(pts)
    assert sub.source_shape == (20, 30)
    np.testing.assert_array_equal(sub.points_m, pts.reshape(-1, 3)[sub.index])
    assert sub.rows.max() < 20
    assert sub.cols.max() < 30


def test_grid_max_subsample__permutation_changes_nothing_but_indices() -> None:
    pts = _cloud(3000, seed=4)
    perm = np.random.default_rng(0).permutation(len(pts))
    a = grid_max_subsample(pts)
    b = grid_max_subsample(pts[perm])
    np.testing.assert_array_equal(a.points_m, b.points_m)


def test_grid_max_subsample__empty_universe_gives_empty_subsample() -> None:
    sub = grid_max_subsample(np.array([[50.0, 50.0, 0.0]]))
    assert sub.n_points == 0
    assert sub.points_m.shape == (0, 3)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"points_m": np.zeros((4, 2))}, ValueError, r"shape \(\.\.\., 3\).*got \(4, 2\)"),
        ({"points_m": np.zeros(3)}, ValueError, r"shape \(\.\.\., 3\)"),
        ({"cell_m": 0.0}, ValueError, "cell_m must be a finite number > 0, got 0.0"),
        ({"cell_m": np.nan}, ValueError, "cell_m must be a finite number > 0"),
        ({"cell_m": True}, TypeError, r"cell_m must be a finite number > 0, got True \(bool\)"),
        ({"cell_m": "0.1"}, TypeError, "cell_m must be a finite number"),
        (
            {"bounds_m": (0.0, 1.0, 0.0)},
            TypeError,
            r"bounds_m must be a sequence of 4 numbers \(x_min",
        ),
        ({"bounds_m": (1.0, 0.0, 0.0, 1.0)}, ValueError, "x_min < x_max and y_min < y_max"),
        ({"bounds_m": (0.0, 1.0, 0.0, np.inf)}, ValueError, "bounds_m must be a finite number"),
        ({"bounds_m": ("a", 1, 2, 3)}, TypeError, "bounds_m must be a finite number, got 'a'"),
    ],
)
def test_grid_max_subsample__rejects_bad_input(
    kwargs: dict[str, object], error: type[Exception], match: str
) -> None:
    args: dict[str, object] = {"points_m": np.zeros((4, 3))} | kwargs
    with pytest.raises(error, match=match):
        grid_max_subsample(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("cell_m", "cells"), [(1e-9, r"2e\+20"), (1e-310, "inf"), (1e-3, "200,000,000")]
)
def test_grid_cell_counts__refuses_a_grid_too_fine(cell_m: float, cells: str) -> None:
    """Was: grid_cell_counts(1e-12) returned (19999999980000, 9999999990000), and
    grid_max_subsample(cell_m=1e-9) failed in numpy ("Maximum allowed dimension exceeded")."""
    match = (
        rf"^cell_m = {cell_m:g} m gives {cells} grid-max cells over the universe; at most "
        r"50,000,000 are"
    )
    with pytest.raises(ValueError, match=match):
        grid_cell_counts(cell_m)
    with pytest.raises(ValueError, match=match):
        grid_max_subsample(np.zeros((5, 3)), cell_m=cell_m)
    assert grid_cell_counts(0.0025) == (8000, 4000)  # 3.2e7 cells: accepted


def test_grid_cell_counts__one_cell_over_the_limit_is_counted_exactly() -> None:
    """Was: "gives 5e+07 grid-max cells …; at most 5e+07" for 50,000,001 cells."""
    assert grid_cell_counts(0.1, (0.0, 5e6, 0.0, 0.1)) == (50_000_000, 1)  # at the limit
    with pytest.raises(ValueError, match=r"gives 50,000,001 grid-max cells .* at most 50,000,000"):
        grid_cell_counts(0.1, (0.0, 5e6 + 0.05, 0.0, 0.1))
