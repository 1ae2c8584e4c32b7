"""The equations of one design under many weightings whose values are mostly 1 (robust fits).

In an iteration of :func:`~fuzzyterrain.fuzzy.robust.fit_ground` every point inside the ground
band keeps the weight 1 (about 92 % of them on the simulated scans). With the unit-weight moments
``S_c(1)`` of each cell kept, the moments for weights ``w`` are ::

    S_c(w) = S_c(1) + Σ_{n in c, w_n ≠ 1} (w_n − 1) b_n

so an iteration touches only the points off the band, besides the residuals every point needs.
Cells where most points are off the band (under an obstacle) are summed directly instead, so that
their moments, which may be near 0, keep full precision. Values are in the design's cell order.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.fuzzy.design import Design, corner_rules, scatter
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition

__all__ = ["Reweighting"]


class Reweighting:
    """The located points of ``design`` in cell order, and their unit-weight cell moments.

    Parameters
    ----------
    partition : UnevenPartition
    design : Design
    shift_m : float
        Reference elevation of the sums (that of the equations being reweighted).
    unit_sums : (13, n_cells_present) float64, optional
        ``design.cell_sums(None, shift_m)`` if already computed (not summed again then).
    """

    __slots__ = (
        "_base",
        "_base_totals",
        "_counts",
        "_rules",
        "_segment",
        "_z",
        "_zc",
        "design",
        "partition",
        "shift_m",
    )

    def __init__(
        self,
        partition: UnevenPartition,
        design: Design,
        shift_m: float,
        unit_sums: NDArray[np.float64] | None = None,
    ) -> None:
        self.partition, self.design, self.shift_m = partition, design, shift_m
        n = design.z_m.size
        self._z = design.z_m[design._order]
        self._zc = self._z - shift_m
        self._rules = corner_rules(partition, design._present)  # (4, cells present)
        self._counts = np.diff(np.append(design._starts, n))
        self._segment = np.repeat(np.arange(self._counts.size), self._counts)
        self._base = design.cell_sums(None, shift_m) if unit_sums is None else unit_sums
        zc = design.z_m - shift_m  # as NormalEquations.from_points sums them
        self._base_totals = (float(n), float(zc.sum()), float((zc * zc).sum()))

    def lows(self, subcells: int, quantile: float) -> Design:
        """The low point of each sub-cell: the design of one point per occupied sub-cell.

        Each cell is divided into ``subcells × subcells``; of the ``k`` points of a sub-cell
        (ranked by ``z``) the one of rank ``max(⌊quantile·(k − 1)⌋, min(1, k − 1))`` is kept: a
        low quantile, and never the single lowest of a sub-cell with more than one point (one
        return below the ground, such as multipath, does not become the low point).
        """
        d, m = self.design, subcells
        if self._z.size == 0:
            return d
        corners = d._basis[9:]  # (1 − wx)(1 − wy), (1 − wx) wy, wx (1 − wy), wx wy
        wx, wy = corners[2] + corners[3], corners[1] + corners[3]
        ix = np.minimum((wx * m).astype(np.intp), m - 1)
        iy = np.minimum((wy * m).astype(np.intp), m - 1)
        sub = (self._segment * m + ix) * m + iy
        z = self._z - self._z.min()
        by_z = np.argsort(sub + z / (2.0 * z.max() + 1e-300))  # by sub-cell, then by z
        sub = sub[by_z]
        starts = np.flatnonzero(np.concatenate([[True], sub[1:] != sub[:-1]]))
        counts = np.diff(np.append(starts, sub.size))
        rank = np.maximum((quantile * (counts - 1)).astype(np.intp), np.minimum(counts - 1, 1))
        keep = by_z[starts + rank]
        cell = d._present[self._segment[keep]]
        return Design(cell, wx[keep], wy[keep], self._z[keep])

    def in_design_order(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """Values in cell order, ``(n,)``, back in the order of the design's points."""
        out = np.empty_like(values)
        out[self.design._order] = values
        return out

    def residuals(self, consequents: NDArray[np.float64]) -> NDArray[np.float64]:
        """``z − H`` of every point, in cell order, for ``(n_x, n_y)`` consequents."""
        corners = self.design._basis[9:]  # membership of each point in its cell's 4 rules
        at_corners = np.repeat(consequents.ravel()[self._rules], self._counts, axis=1)
        return np.asarray(self._z - np.einsum("kn,kn->n", corners, at_corners))

    def equations(self, weights: NDArray[np.float64], off: NDArray[np.intp]) -> NormalEquations:
        """The equations with ``weights`` (cell order), which are 1 except at indices ``off``."""
        n_cells = self._counts.size
        seg = self._segment[off]
        delta = weights[off] - 1.0
        dense = 2 * np.bincount(seg, minlength=n_cells) > self._counts
        if dense.any():  # correct the other cells, sum these directly
            sparse = ~dense[seg]
            sums = self._base + self._cell_totals(off[sparse], seg[sparse], delta[sparse], n_cells)
            first, count = self.design._starts[dense], self._counts[dense]
            inside = np.arange(count.sum()) + np.repeat(first - np.cumsum(count) + count, count)
            direct = self._cell_totals(inside, self._segment[inside], weights[inside], n_cells)
            sums[:, dense] = direct[:, dense]
        else:
            sums = self._base + self._cell_totals(off, seg, delta, n_cells)
        gram, rhs = scatter(self.partition, self.design._present, sums)
        zc = self._zc[off]
        n, z1, z2 = self._base_totals
        return NormalEquations(
            self.partition,
            gram,
            rhs,
            int(self._z.size),
            n + float(delta.sum()),
            z1 + float((delta * zc).sum()),
            z2 + float((delta * zc * zc).sum()),
            self.shift_m,
            self.design,
        )

    def _cell_totals(
        self,
        points: NDArray[np.intp],
        seg: NDArray[np.intp],
        factor: NDArray[np.float64],
        n_cells: int,
    ) -> NDArray[np.float64]:
        """``Σ factor · b`` per cell over ``points`` (ascending, so ``seg`` ascends too),
        ``(13, n_cells)``, b as in :meth:`Design.cell_sums`."""
        out = np.zeros((13, n_cells))
        if points.size == 0:
            return out
        terms = np.take(self.design._basis, points, axis=1)
        terms *= factor
        terms[9:] *= self._zc[points]
        starts = np.flatnonzero(np.concatenate([[True], seg[1:] != seg[:-1]]))
        out[:, seg[starts]] = np.add.reduceat(terms, starts, axis=1)
        return out
