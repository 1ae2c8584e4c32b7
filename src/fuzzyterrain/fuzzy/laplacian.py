"""The smoothing prior's operator: the discrete Laplacian of a partition's consequent grid.

On an uneven grid of peaks each row is a scaled second divided difference (zero on linear
sequences, ``[1 −2 1]`` on uniform ones), along x for every y peak and along y for every x peak,
so ``L a = 0`` exactly when the consequents lie on a plane (bilinear in each direction). The
smoothing term of :meth:`~fuzzyterrain.fuzzy.normal_equations.NormalEquations.solve` is
``smoothing · (W / M) · ‖L a‖²``, with the ``(R, R)`` matrix ``LᵀL / M`` cached per peak grid.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.fuzzy._threads import one_blas_thread
from fuzzyterrain.fuzzy.partition import UnevenPartition, checked_partition

__all__ = ["laplacian_gram", "laplacian_matrix"]


def _second_difference(peaks: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n-2, n) scaled second divided differences; zero on linear sequences, [1 -2 1] if uniform."""
    n = peaks.size
    out = np.zeros((max(n - 2, 0), n))
    for r in range(n - 2):
        h_lo, h_hi = peaks[r + 1] - peaks[r], peaks[r + 2] - peaks[r + 1]
        s = 2.0 / (h_lo + h_hi)
        out[r, r] = s * h_hi
        out[r, r + 1] = -s * (h_lo + h_hi)
        out[r, r + 2] = s * h_lo
    return out


def laplacian_matrix(partition: UnevenPartition) -> NDArray[np.float64]:
    """Discrete Laplacian ``L`` of the consequent grid: ``(M, R)``, rows for x then y."""
    checked_partition(partition)
    return _laplacian(partition.x.peaks_m, partition.y.peaks_m)


def laplacian_gram(partition: UnevenPartition) -> NDArray[np.float64]:
    """``LᵀL / M``, ``(R, R)``, read-only: the smoothing penalty per unit of weight ``W``.

    Cached per peak grid, so that the solves of a robust fit or a smoothing search share it.
    """
    checked_partition(partition)
    return _laplacian_gram(tuple(partition.x.peaks_m), tuple(partition.y.peaks_m))


def _laplacian(x_peaks: NDArray[np.float64], y_peaks: NDArray[np.float64]) -> NDArray[np.float64]:
    dx = np.kron(_second_difference(x_peaks), np.eye(y_peaks.size))
    dy = np.kron(np.eye(x_peaks.size), _second_difference(y_peaks))
    return np.vstack([dx, dy])


@functools.lru_cache(maxsize=32)
def _laplacian_gram(x_peaks: tuple[float, ...], y_peaks: tuple[float, ...]) -> NDArray[np.float64]:
    L = _laplacian(np.array(x_peaks), np.array(y_peaks))
    with one_blas_thread():
        out = np.asarray((L.T @ L) / max(L.shape[0], 1), dtype=np.float64)
    out.setflags(write=False)
    return out
