"""Reweighting a design by corrections off the unit weights equals building the equations anew."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.fuzzy._reweighting import Reweighting
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import CellLocation, SugenoSurface

PART = UnevenPartition.geometric(k=4, r=1.3, u_max_m=10.0)


def _equations(seed: int = 0) -> NormalEquations:
    rng = np.random.default_rng(seed)
    n = 5000
    x, y = rng.uniform(-10, 10, n), rng.uniform(0, 10, n)
    return NormalEquations.from_points(PART, x, y, 0.1 * x + rng.normal(0, 0.05, n) + 3.0)


def _off_weights(
    rw: Reweighting, rng: np.random.Generator, zero_cells: int
) -> tuple[np.ndarray, np.ndarray]:
    """Weights in cell order: 1 for most points, 0 in whole cells, random for a few others."""
    n = rw.design.z_m.size
    w = np.ones(n)
    pick = rng.random(n) < 0.1
    w[pick] = rng.random(int(pick.sum()))
    w[np.isin(rw._segment, np.arange(zero_cells))] = 0.0
    return w, np.flatnonzero(w != 1.0)


@pytest.mark.parametrize("zero_cells", [0, 3])
def test_equations__equal_reweighted_equations(zero_cells: int) -> None:
    """Gram matrix, right side and totals equal :meth:`NormalEquations.reweighted` (old path).

    Catches a correction without the ``(z − shift)`` factor on the right side, weights paired
    with points in the wrong order (cell order against the design's), totals that ignore the
    correction, and a wrong choice of the cells summed directly.
    """
    eq = _equations()
    rw = Reweighting(PART, eq.design, eq.shift_m)
    w, off = _off_weights(rw, np.random.default_rng(1), zero_cells)
    new = rw.equations(w, off)
    old = eq.reweighted(rw.in_design_order(w))
    np.testing.assert_allclose(new.gram, old.gram, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(new.rhs, old.rhs, rtol=1e-12, atol=1e-12)
    for name in ("weight_sum", "wz_sum", "wzz_sum"):
        assert getattr(new, name) == pytest.approx(getattr(old, name), rel=1e-12, abs=1e-9)
    assert new.design is eq.design and new.shift_m == eq.shift_m


def test_equations__cells_mostly_without_weight_keep_full_precision() -> None:
    """A corner rule whose only cell has weight 0 but at one point gets ``G`` as summed anew.

    Catches summing such cells as ``S(1) − Σ (1 − w) b``: their moments are then a difference of
    nearly equal sums and keep a rounding residue of about 1e-14, which a ridge of 1e-6 turns
    into 1e-8 m in the consequent.
    """
    eq = _equations(2)
    rw = Reweighting(PART, eq.design, eq.shift_m)
    assert int(eq.design._present[0]) == 0  # the cell at (0, 0): rule 0 lies in no other cell
    w, _ = _off_weights(rw, np.random.default_rng(3), zero_cells=1)
    w[np.flatnonzero(rw._segment == 0)[-1]] = 1.0  # one point of that cell keeps its weight
    new = rw.equations(w, np.flatnonzero(w != 1.0))
    old = eq.reweighted(rw.in_design_order(w))
    assert 0 < new.gram[0, 0] == old.gram[0, 0]  # the same sum in the same order
    assert new.rhs[0] == pytest.approx(old.rhs[0], rel=1e-13)


def test_residuals__equal_the_surface_at_the_points() -> None:
    """``z − H`` (back in the design's order) equals the Sugeno surface at the located points.

    Catches corner rules in another order than the corner memberships (e.g. (0, 1) and (1, 0)
    swapped) and residuals left in cell order.
    """
    eq = _equations(4)
    d = eq.design
    rw = Reweighting(PART, d, eq.shift_m)
    a = np.random.default_rng(5).normal(3.0, 1.0, PART.shape)
    loc = CellLocation(d.cell, d.wx, d.wy, np.ones(d.cell.size, dtype=bool), PART)
    expected = d.z_m - SugenoSurface(PART, a).at_cells(loc)
    np.testing.assert_allclose(rw.in_design_order(rw.residuals(a)), expected, rtol=0, atol=1e-12)


def test_lows__quantile_of_each_sub_cell_never_a_lone_lowest() -> None:
    """One point per occupied sub-cell: of ``k`` points the one of rank
    ``max(⌊q (k − 1)⌋, min(1, k − 1))``. Catches a plain minimum (a single multipath return
    becomes the low point), a rank without the floor of 1, and sub-cells mixed across cells."""
    rng = np.random.default_rng(3)
    x0, x1 = PART.x.peaks_m[4], PART.x.peaks_m[5]  # one cell: x in [0, 1.6], y in [0, 1.6]
    y0, y1 = PART.y.peaks_m[0], PART.y.peaks_m[1]
    xl, yl = x0 + 0.1 * (x1 - x0), y0 + 0.1 * (y1 - y0)  # the lower-left quarter
    xu, yu = x0 + 0.9 * (x1 - x0), y0 + 0.9 * (y1 - y0)  # the upper-right quarter
    z_many = rng.permutation(np.arange(101.0))  # 101 points: rank ⌊0.05 · 100⌋ = 5
    x = np.r_[np.full(101, xl), xu, xu, 9.0]
    y = np.r_[np.full(101, yl), yu, yu, 9.0]
    z = np.r_[z_many, -5.0, 0.3, 7.0]  # two points, one deep; one point alone in another cell
    eq = NormalEquations.from_points(PART, x, y, z)
    assert eq.design is not None
    lows = Reweighting(PART, eq.design, eq.shift_m).lows(2, 0.05)
    assert sorted(lows.z_m.tolist()) == [0.3, 5.0, 7.0]
