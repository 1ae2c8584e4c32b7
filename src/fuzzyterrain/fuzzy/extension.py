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

from typing import Literal

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.partition import UnevenPartition, checked_partition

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
    TrainingError
        If the system is singular in floating point (peaks about 1e-8 of the universe apart).
    """
    checked_partition(partition)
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
    # free rules numbered along the longer axis, so that the band is the shorter side
    order: Literal["C", "F"] = "C" if a.shape[1] <= a.shape[0] else "F"
    numbers = np.full(a.size, -1, dtype=np.intp)
    numbers[np.flatnonzero(free.ravel(order=order))] = np.arange(np.count_nonzero(free))
    index = numbers.reshape(a.shape, order=order)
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
    upper = j >= i  # symmetric positive definite (every free rule is linked to a supported one
    band = int((j - i)[upper].max())  # on the connected grid) and banded: a banded Cholesky
    ab = np.zeros((band + 1, rhs.size))
    np.add.at(ab, (band + i[upper] - j[upper], j[upper]), v[upper])
    try:
        solution = scipy.linalg.solveh_banded(ab, rhs)
    except np.linalg.LinAlgError as exc:  # only with peaks ~1e-8 of the universe apart
        gaps = np.concatenate([np.diff(partition.x.peaks_m), np.diff(partition.y.peaks_m)])
        msg = (
            "the rules without data could not follow their neighbours: the system is singular "
            f"in floating point (peaks from {gaps.min():g} m to {gaps.max():g} m apart); use "
            "more evenly spaced peaks."
        )
        raise TrainingError(msg) from exc
    a[free] = solution[index[free]]
    return a
