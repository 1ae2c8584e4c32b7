"""Coordinates at the boundary: ``x`` and ``y`` (or any two value arrays) of one shape."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["xy_arrays"]


def xy_arrays(
    x: ArrayLike, y: ArrayLike, *, names: tuple[str, str] = ("x", "y")
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``x`` and ``y`` as float64 arrays of their broadcast shape; ``names`` name them in messages.

    Do not write to the results: they may be the caller's own arrays (float64 of the broadcast
    shape already) or broadcast views of them.

    Raises
    ------
    TypeError
        If either is not real numbers (a str, bool or object array).
    ValueError
        If their shapes do not broadcast to one.
    """
    xa, ya = np.asarray(x), np.asarray(y)
    for name, arr in zip(names, (xa, ya), strict=True):
        if arr.dtype.kind not in "fiu":
            what = "coordinates in metres" if names == ("x", "y") else "numbers"
            msg = f"{name} must be real {what}, got dtype {arr.dtype}."
            raise TypeError(msg)
    try:
        xx, yy = np.broadcast_arrays(
            xa.astype(np.float64, copy=False), ya.astype(np.float64, copy=False)
        )
    except ValueError:
        msg = (
            f"{names[0]} and {names[1]} must have shapes that broadcast to one, got {xa.shape} "
            f"and {ya.shape}."
        )
        raise ValueError(msg) from None
    return xx, yy
