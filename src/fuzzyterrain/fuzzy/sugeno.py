"""Zero-order Sugeno surfaces on an uneven standard fuzzy partition (paper eq. 5).

With an SFP of triangular MFs on each input and the product t-norm, the firing strengths already
sum to 1, so

    H(x, y) = Σ_i Σ_j μ_i(x) ν_j(y) a_ij,

which is exactly the tensor-product bilinear spline through the values ``a_ij`` at the peaks
``(f_i, g_j)``. At most four rules fire at any point.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._coordinates import xy_arrays
from fuzzyterrain.fuzzy.partition import UnevenPartition, checked_partition

MAX_ABS_CONSEQUENT = 1e300
"""Largest ``|a_ij|`` accepted (the cell coefficients, sums of four consequents, stay finite)."""

__all__ = [
    "MAX_ABS_CONSEQUENT",
    "CellLocation",
    "RuleActivations",
    "SugenoSurface",
    "activations",
    "combine",
    "locate_cells",
]


@dataclass(frozen=True, slots=True, eq=False)
class RuleActivations:
    """The (at most four) firing rules of each point, flattened over the input shape.

    ``rule[c]`` is the flat rule index ``i * n_y + j`` of corner ``c`` (``c`` = 00, 10, 01, 11 in
    (x, y) order) and ``strength[c]`` its firing strength; ``inside`` marks points in the universe
    (outside, strengths are NaN). The four strengths of a point sum to 1.
    """

    rule: NDArray[np.intp]  # (4, n)
    strength: NDArray[np.float64]  # (4, n)
    inside: NDArray[np.bool_]  # (n,)
    ix: NDArray[np.intp]  # (n,) x interval
    wx: NDArray[np.float64]  # (n,) weight of MF ix + 1
    iy: NDArray[np.intp]  # (n,) y interval
    wy: NDArray[np.float64]  # (n,) weight of MF iy + 1


def activations(partition: UnevenPartition, x: ArrayLike, y: ArrayLike) -> RuleActivations:
    """Firing rules and strengths of every point (flattened).

    Parameters
    ----------
    partition : UnevenPartition
    x, y : array_like of float, broadcastable to one shape
        Coordinates in metres.

    Returns
    -------
    RuleActivations
        Arrays of length ``n = size of the broadcast shape``.
    """
    checked_partition(partition)
    xx, yy = xy_arrays(x, y)
    ix, wx, in_x = partition.x.locate(xx.ravel())
    iy, wy, in_y = partition.y.locate(yy.ravel())
    ny = partition.y.size
    base = ix * ny + iy
    ux, uy = 1.0 - wx, 1.0 - wy
    rule = np.stack([base, base + ny, base + 1, base + ny + 1])
    strength = np.stack([ux * uy, wx * uy, ux * wy, wx * wy])
    return RuleActivations(rule, strength, in_x & in_y, ix, wx, iy, wy)


def combine(act: RuleActivations, consequents: NDArray[np.float64]) -> NDArray[np.float64]:
    """Model output ``Σ strength · consequent`` of precomputed activations, shape ``(n,)``."""
    a = consequents.ravel()
    s, r = act.strength, act.rule
    return np.asarray(s[0] * a[r[0]] + s[1] * a[r[1]] + s[2] * a[r[2]] + s[3] * a[r[3]])


@dataclass(frozen=True, slots=True, eq=False)
class CellLocation:
    """Cell of the peak grid holding each point and the bilinear weights inside it (flattened).

    ``cell = ix * (n_y - 1) + iy``; ``wx``/``wy`` are the memberships of MFs ``ix + 1``/``iy + 1``
    (NaN outside the universe, where ``inside`` is false).
    """

    cell: NDArray[np.intp]
    wx: NDArray[np.float64]
    wy: NDArray[np.float64]
    inside: NDArray[np.bool_]
    partition: UnevenPartition  # where they were located: a surface on another refuses them


def locate_cells(partition: UnevenPartition, x: ArrayLike, y: ArrayLike) -> CellLocation:
    """Locate points (any broadcastable shapes; results are flattened) in the peak grid."""
    checked_partition(partition)
    xx, yy = xy_arrays(x, y)
    ix, wx, in_x = partition.x.locate(xx.ravel())
    iy, wy, in_y = partition.y.locate(yy.ravel())
    cell = ix * (partition.y.size - 1)
    cell += iy
    return CellLocation(cell, wx, wy, in_x & in_y, partition)


def _cell_coefficients(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """(4, n_cells) coefficients c of ``z = c0 + wx c1 + wy (c2 + wx c3)`` in each cell."""
    a00, a10, a01, a11 = a[:-1, :-1], a[1:, :-1], a[:-1, 1:], a[1:, 1:]
    coef = np.stack([a00, a10 - a00, a01 - a00, a11 - a10 - a01 + a00])
    return np.ascontiguousarray(coef.reshape(4, -1))


@dataclass(frozen=True, slots=True, eq=False)
class SugenoSurface:
    """A fitted zero-order Sugeno model ``z = H(x, y)``.

    Parameters
    ----------
    partition : UnevenPartition
        Rule structure (MFs of x and y).
    consequents : (n_x, n_y) array_like of float
        ``a_ij``: the output of the rule "x is F_i and y is G_j" (row i = x-MF, column j = y-MF);
        real numbers (not bool or str), finite, ``|a_ij| <= MAX_ABS_CONSEQUENT``.
    """

    partition: UnevenPartition
    consequents: NDArray[np.float64]
    _coef: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        checked_partition(self.partition)
        raw = np.asarray(self.consequents)
        if raw.dtype.kind not in "fiu":
            msg = f"consequents must be a real (int or float) array, got dtype {raw.dtype}."
            raise TypeError(msg)
        a = np.array(raw, dtype=np.float64)
        if a.shape != self.partition.shape:
            msg = f"consequents must have shape (n_x, n_y) = {self.partition.shape}, got {a.shape}."
            raise ValueError(msg)
        if not np.all(np.abs(a) <= MAX_ABS_CONSEQUENT):  # also false for NaN
            msg = f"consequents must be finite with |a_ij| <= {MAX_ABS_CONSEQUENT:g}."
            raise ValueError(msg)
        a.setflags(write=False)
        object.__setattr__(self, "consequents", a)
        object.__setattr__(self, "_coef", _cell_coefficients(a))

    def at_cells(self, loc: CellLocation) -> NDArray[np.float64]:
        """``H`` at pre-located points (see :func:`locate_cells`), shape ``(n,)``.

        Equal to the rule sum ``Σ μ_i ν_j a_ij`` (bilinear form inside each cell).

        Raises
        ------
        TypeError
            If ``loc`` is not a :class:`CellLocation`.
        ValueError
            If ``loc`` was located on another partition (its cells would be this one's, wrongly).
        """
        if not isinstance(loc, CellLocation):
            msg = f"loc must be a CellLocation (locate_cells), got {type(loc).__name__}."
            raise TypeError(msg)
        if not loc.partition.same_peaks(self.partition):
            msg = (
                f"loc was located on another partition ({loc.partition.shape[0]} x "
                f"{loc.partition.shape[1]} MFs) than this surface's "
                f"({self.partition.shape[0]} x {self.partition.shape[1]})."
            )
            raise ValueError(msg)
        c = self._coef
        z = c[3].take(loc.cell)
        z *= loc.wx
        z += c[2].take(loc.cell)
        z *= loc.wy
        z += c[0].take(loc.cell)
        z += loc.wx * c[1].take(loc.cell)
        return np.asarray(z, dtype=np.float64)

    def __call__(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Evaluate the surface.

        Parameters
        ----------
        x, y : array_like of float, broadcastable
            Metres.

        Returns
        -------
        ndarray of float64, broadcast shape of ``x`` and ``y``
            ``H(x, y)``; NaN outside the universe.
        """
        xx, yy = xy_arrays(x, y)
        return self.at_cells(locate_cells(self.partition, xx, yy)).reshape(xx.shape)

    def gradient(
        self, x: ArrayLike, y: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Analytic gradient ``(∂H/∂x, ∂H/∂y)``.

        The surface is piecewise bilinear, so the gradient is discontinuous across peaks; on a
        peak the value of the interval to its right (above) is returned. NaN outside the universe.

        Returns
        -------
        dz_dx, dz_dy : ndarray of float64, broadcast shape of ``x`` and ``y``
        """
        xx, yy = xy_arrays(x, y)
        act = activations(self.partition, xx, yy)
        a = self.consequents
        px, py = self.partition.x.peaks_m, self.partition.y.peaks_m
        ix, iy, wx, wy = act.ix, act.iy, act.wx, act.wy
        a00, a10 = a[ix, iy], a[ix + 1, iy]
        a01, a11 = a[ix, iy + 1], a[ix + 1, iy + 1]
        dx = ((1.0 - wy) * (a10 - a00) + wy * (a11 - a01)) / (px[ix + 1] - px[ix])
        dy = ((1.0 - wx) * (a01 - a00) + wx * (a11 - a10)) / (py[iy + 1] - py[iy])
        dx[~act.inside] = np.nan
        dy[~act.inside] = np.nan
        return dx.reshape(xx.shape), dy.reshape(xx.shape)

    @property
    def n_parameters(self) -> int:
        """One consequent per rule plus one peak per MF (the paper's count)."""
        return self.partition.n_parameters
