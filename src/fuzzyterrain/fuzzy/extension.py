"""Rules without data follow their neighbours: a harmonic extension of the consequent grid.

A rule that no training point touches (all its strengths are zero) does not enter the data term of
the fit: with a smoothing weight ``λ > 0`` the Laplacian penalty alone decides it, and since
planes cost nothing there it continues the slope of the nearest data linearly — on the far side
of a wall (a steep slope at the edge of the data) tens of metres above or below any return.
:func:`follow_neighbours` gives such rules instead the discrete harmonic function whose values on
the rules with data are fixed: each free rule is the weighted mean of its four grid neighbours
(weights ``1 / h²`` for peaks ``h`` apart). By the discrete maximum principle every free rule then
lies within the range of the consequents of the rules with data. ``H`` changes only in cells
without any training point, so the fit to the data is exactly the same.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain.fuzzy.partition import UnevenPartition

__all__ = ["follow_neighbours"]


def follow_neighbours(
    partition: UnevenPartition, consequents_m: ArrayLike, supported: ArrayLike
) -> NDArray[np.float64]:
    """The consequents with every unsupported rule replaced by the harmonic extension.

    Parameters
    ----------
    partition : UnevenPartition
        The rule grid (its peaks give the neighbour weights).
    consequents_m : (n_x, n_y) array_like of float
        Consequents of a fit, metres.
    supported : (n_x, n_y) array_like of bool
        Rules that some training point touches; they keep their value.

    Returns
    -------
    (n_x, n_y) float64
        A new array; equal to ``consequents_m`` when every rule (or none) is supported.

    Raises
    ------
    ValueError
        If the arrays do not have the partition's shape or the consequents are not finite.
    """
    if not isinstance(partition, UnevenPartition):
        msg = f"partition must be an UnevenPartition, got {type(partition).__name__}."
        raise TypeError(msg)
    a = np.array(consequents_m, dtype=np.float64)
    keep = np.asarray(supported)
    for name, arr in (("consequents_m", a), ("supported", keep)):
        if arr.shape != partition.shape:
            msg = f"{name} must have shape {partition.shape}, got {arr.shape}."
            raise ValueError(msg)
    if keep.dtype != np.bool_:
        msg = f"supported must be a boolean array, got dtype {keep.dtype}."
        raise ValueError(msg)
    if not np.all(np.isfinite(a)):
        msg = "consequents_m must be finite."
        raise ValueError(msg)
    free = ~keep
    if not free.any() or not keep.any():
        return a
    index = np.full(a.shape, -1, dtype=np.intp)
    index[free] = np.arange(np.count_nonzero(free))
    rows, cols, vals = [], [], []
    rhs = np.zeros(np.count_nonzero(free))
    for axis, peaks in ((0, partition.x.peaks_m), (1, partition.y.peaks_m)):
        w = 1.0 / np.diff(peaks) ** 2  # (n - 1,) edge weights along the axis
        shape = [1, 1]
        shape[axis] = w.size
        w_edge = np.broadcast_to(w.reshape(shape), np.diff(a, axis=axis).shape)
        lo = tuple(slice(None, -1) if ax == axis else slice(None) for ax in (0, 1))
        hi = tuple(slice(1, None) if ax == axis else slice(None) for ax in (0, 1))
        for src, dst in ((lo, hi), (hi, lo)):  # each edge seen from both ends
            at = free[src]
            i, j, we = index[src][at], index[dst][at], w_edge[at]
            rows += [i, i[j >= 0]]
            cols += [i, j[j >= 0]]
            vals += [we, -we[j >= 0]]
            np.add.at(rhs, i[j < 0], we[j < 0] * a[dst][at][j < 0])
    i, j, v = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    upper = j >= i  # symmetric positive definite, and banded (free rules numbered along the
    band = int((j - i)[upper].max())  # grid): a banded Cholesky solve, no sparse import
    ab = np.zeros((band + 1, rhs.size))
    np.add.at(ab, (band + i[upper] - j[upper], j[upper]), v[upper])
    a[free] = scipy.linalg.solveh_banded(ab, rhs)
    return a
