"""Points located on a partition, and the normal-equation moments accumulated from them.

Each point fires the four rules at the corners of its cell of the peak grid, with strengths
``(1 − wx)(1 − wy)``, ``(1 − wx) wy``, ``wx (1 − wy)`` and ``wx wy``. :class:`Design` keeps the
cell and the two weights of every point, sorted by cell once, so that the 9 distinct membership
products and the 4 weighted targets of each cell are a handful of ``reduceat`` calls for any
weights; :func:`accumulate` scatters them into ``G`` and ``b`` (no dense ``N × R`` matrix).
Used by :class:`~fuzzyterrain.fuzzy.normal_equations.NormalEquations`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._coordinates import real_array
from fuzzyterrain.fuzzy.partition import UnevenPartition

__all__ = [
    "Design",
    "accumulate",
    "as_vector",
    "corner_rules",
    "locate",
    "point_weights",
    "scatter",
]


@dataclass(frozen=True, slots=True, eq=False)
class Design:
    """Points located on a partition: what a re-weighting needs to rebuild the equations.

    Attributes
    ----------
    cell : (n,) intp
        Flat cell index ``ix * (n_y - 1) + iy`` of each point inside the universe.
    wx, wy : (n,) float64
        Membership of the upper peak of the cell along x and y (``1 - w`` for the lower one).
    z_m : (n,) float64
        Target values.
    """

    cell: NDArray[np.intp]
    wx: NDArray[np.float64]
    wy: NDArray[np.float64]
    z_m: NDArray[np.float64]
    _order: NDArray[np.intp] = field(init=False, repr=False)
    _starts: NDArray[np.intp] = field(init=False, repr=False)
    _present: NDArray[np.intp] = field(init=False, repr=False)
    _basis: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        small = self.cell.size == 0 or int(self.cell.max()) < 2**16
        order = np.argsort(self.cell.astype(np.uint16) if small else self.cell, kind="stable")
        cell = self.cell[order]
        starts = (
            np.flatnonzero(np.concatenate([[True], cell[1:] != cell[:-1]])) if cell.size else cell
        )
        wx, wy = self.wx[order], self.wy[order]
        ux, uy = 1.0 - wx, 1.0 - wy
        xs, ys = (ux * ux, ux * wx, wx * wx), (uy * uy, uy * wy, wy * wy)
        basis = np.empty((13, cell.size))
        for p in range(3):
            for q in range(3):
                np.multiply(xs[p], ys[q], out=basis[3 * p + q])  # moment X_a X_c Y_b Y_d
        for k, (xa, yb) in enumerate(((ux, uy), (ux, wy), (wx, uy), (wx, wy))):
            np.multiply(xa, yb, out=basis[9 + k])  # corner membership (a, b)
        object.__setattr__(self, "_order", order)
        object.__setattr__(self, "_starts", np.asarray(starts, dtype=np.intp))
        object.__setattr__(self, "_present", np.asarray(cell[starts], dtype=np.intp))
        object.__setattr__(self, "_basis", basis)

    def cell_sums(self, weights: NDArray[np.float64] | None, shift: float) -> NDArray[np.float64]:
        """Per-cell weighted moments ``(13, n_cells_present)``: 9 membership products, then the
        4 corner memberships times ``w (z − shift)`` (cells in ``_present`` order)."""
        if self._starts.size == 0:
            return np.zeros((13, 0))
        zw = self.z_m[self._order] - shift
        if weights is None:
            moments = np.add.reduceat(self._basis[:9], self._starts, axis=1)
            rhs = np.add.reduceat(self._basis[9:] * zw, self._starts, axis=1)
            return np.concatenate([moments, rhs])
        w = weights[self._order]
        terms = np.empty_like(self._basis)  # one reduction for all 13 moments
        np.multiply(self._basis[:9], w, out=terms[:9])
        zw *= w
        np.multiply(self._basis[9:], zw, out=terms[9:])
        return np.add.reduceat(terms, self._starts, axis=1)


@functools.lru_cache(maxsize=32)
def _scatter_index(nx: int, ny: int) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]]:
    """Where each cell moment lands: flat ``G`` index ``(n_cells, 16)``, the moment column of each
    of the 16 corner pairs ``(16,)``, and the rule of each corner ``(n_cells, 4)``."""
    n_cells = (nx - 1) * (ny - 1)
    ci, cj = np.divmod(np.arange(n_cells), ny - 1)
    corners = [(0, 0), (0, 1), (1, 0), (1, 1)]  # (a, b): rule (i + a, j + b), basis 9 + k
    rule = np.stack([(ci + a) * ny + (cj + b) for a, b in corners], axis=1)
    pair = ((0, 1), (1, 2))  # index of X_a X_c (and Y_b Y_d) among the 3 products
    flat, column = [], []
    for k, (a, b) in enumerate(corners):
        for m, (c, d) in enumerate(corners):
            flat.append(rule[:, k] * (nx * ny) + rule[:, m])
            column.append(3 * pair[a][c] + pair[b][d])
    return np.stack(flat, axis=1), np.asarray(column, dtype=np.intp), rule


def as_vector(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """``value`` as a 1-D float64 array; ``TypeError`` (not real numbers: bool, str, object) or
    ``ValueError`` (not 1-D) naming ``name``."""
    arr = real_array(name, value)
    if arr.ndim != 1:
        msg = f"{name} must be a 1-D array, got shape {arr.shape}."
        raise ValueError(msg)
    return arr


def point_weights(name: str, values: ArrayLike, n: int) -> NDArray[np.float64]:
    """``values`` as ``n`` finite weights ``>= 0`` (one per point), or an error naming ``name``,
    the expected count and how many values are bad."""
    w = real_array(name, values)
    if w.shape != (n,):
        msg = f"{name} must be {n} values (one per point), got shape {w.shape}."
        raise ValueError(msg)
    bad = int(np.count_nonzero(~(w >= 0) | ~np.isfinite(w)))  # NaN fails w >= 0
    if bad:
        msg = f"{name} must be finite and >= 0, got {bad} of {n} values that are not."
        raise ValueError(msg)
    return w


def locate(
    partition: UnevenPartition, x_m: ArrayLike, y_m: ArrayLike, z_m: ArrayLike
) -> tuple[Design, NDArray[np.bool_]]:
    """The :class:`Design` of the points inside the universe, and which points those are."""
    x, y, z = as_vector("x_m", x_m), as_vector("y_m", y_m), as_vector("z_m", z_m)
    if not x.shape == y.shape == z.shape:
        msg = f"x_m, y_m and z_m must have one length, got {x.size}, {y.size} and {z.size}."
        raise ValueError(msg)
    if not np.isfinite(z).all():
        msg = f"z_m must be finite; {int(np.count_nonzero(~np.isfinite(z)))} values are not."
        raise ValueError(msg)
    ix, wx, in_x = partition.x.locate(x)
    iy, wy, in_y = partition.y.locate(y)
    inside = in_x & in_y
    if not inside.all():
        bad = int(np.count_nonzero(~(np.isfinite(x) & np.isfinite(y))))
        if bad:  # NaN is "outside": refused instead (was dropped with the points outside)
            msg = (
                f"x_m and y_m must be finite; {bad} of {x.size} points hold NaN or inf (points "
                "outside the universe are ignored, not these)."
            )
            raise ValueError(msg)
        ix, wx, iy, wy, z = ix[inside], wx[inside], iy[inside], wy[inside], z[inside]
    cell = np.asarray(ix * (partition.shape[1] - 1) + iy, dtype=np.intp)
    return Design(cell, wx, wy, z), inside


def accumulate(
    partition: UnevenPartition, design: Design, weights: NDArray[np.float64] | None, shift: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``G``, ``b``, ``(Σw, Σw(z-s), Σw(z-s)²)`` and the per-cell moments
    (:meth:`Design.cell_sums`) they were scattered from (no dense design)."""
    moments = design.cell_sums(weights, shift)
    gram, rhs = scatter(partition, design._present, moments)
    z = design.z_m - shift
    w = np.ones_like(z) if weights is None else weights
    totals = np.array([w.sum(), (w * z).sum(), (w * z * z).sum()])
    return gram, rhs, np.asarray(totals, dtype=np.float64), moments


def scatter(
    partition: UnevenPartition, present: NDArray[np.intp], sums: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``G`` ``(R, R)`` and ``b`` ``(R,)`` from the moments ``(13, n)`` of the cells ``present``."""
    nx, ny = partition.shape
    n_rules = nx * ny
    flat, column, rule = _scatter_index(nx, ny)
    gram = np.bincount(
        flat[present].ravel(), weights=sums[column].T.ravel(), minlength=n_rules * n_rules
    )
    rhs = np.bincount(rule[present].ravel(), weights=sums[9:].T.ravel(), minlength=n_rules)
    G = np.asarray(gram, dtype=np.float64).reshape(n_rules, n_rules)
    return G, np.asarray(rhs, dtype=np.float64)


def corner_rules(partition: UnevenPartition, cell: NDArray[np.intp]) -> NDArray[np.intp]:
    """Flat rule index of the four corners ``(0,0), (0,1), (1,0), (1,1)`` of cells, ``(4, n)``."""
    nx, ny = partition.shape
    return np.ascontiguousarray(_scatter_index(nx, ny)[2][cell].T)
