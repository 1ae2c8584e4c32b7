"""Coordinates at the boundary: ``x`` and ``y`` (or any two value arrays) of one shape."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["real_array", "xy_arrays"]


def real_array(
    name: str, value: ArrayLike, what: str = "numbers", *, points: bool = False
) -> NDArray[np.float64]:
    """``value`` as a float64 array (no copy when it is one), or ``TypeError`` when it does not
    hold real numbers (a str, bool or object array): ``"<name> must be real <what>, got dtype
    …"``. ``points``: ``value`` is an ``(n, 3)`` (or ``(n, 2)``) array of points, and a scan
    passed instead is named with the hint to pass its ``.points()``."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        got = f"dtype {arr.dtype}"
        if points and callable(getattr(value, "points", None)):  # a RangeScan or PointCloud
            got = f"a {type(value).__name__} (pass its points: .points())"
        msg = f"{name} must be real {what}, got {got}."
        raise TypeError(msg)
    return arr.astype(np.float64, copy=False)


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
    what = "coordinates in metres" if names == ("x", "y") else "numbers"
    xa, ya = real_array(names[0], x, what), real_array(names[1], y, what)
    try:
        xx, yy = np.broadcast_arrays(xa, ya)
    except ValueError:
        msg = (
            f"{names[0]} and {names[1]} must have shapes that broadcast to one, got {xa.shape} "
            f"and {ya.shape}."
        )
        raise ValueError(msg) from None
    return xx, yy
