"""Checks of the fields of a :class:`~fuzzyterrain.scan.cloud.PointCloud`, each raising
:class:`~fuzzyterrain.errors.ScanFormatError` that names the cloud's source."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._constraints import Real, TupleOf
from fuzzyterrain.errors import ScanFormatError

__all__ = ["RESOLUTION_RAD", "checked_grid_shape", "checked_resolution", "checked_vector3"]

RESOLUTION_RAD = TupleOf(Real(lo=0.0, lo_open=True, hi=math.pi), length=2)
"""Raw angular resolutions ``(along the 2D scan, of the extra rotation)``: two angles in
``(0, pi]`` radians (of a cloud, or given to spherical sub-sampling)."""


def checked_vector3(name: str, value: ArrayLike, source: str) -> NDArray[np.float64]:
    """``value`` as a finite float64 ``(3,)`` vector, else ``ScanFormatError`` naming ``source``."""
    arr = np.asarray(value)
    if arr.shape != (3,) or arr.dtype.kind not in "fiu":
        msg = f"{source}: {name} must be a real (3,) vector, got {arr.dtype} {arr.shape}."
        raise ScanFormatError(msg)
    out = np.array(arr, dtype=np.float64)
    if not np.all(np.isfinite(out)):
        msg = f"{source}: {name} must be finite, got {out.tolist()}."
        raise ScanFormatError(msg)
    return out


def checked_grid_shape(value: object, n: int, source: str) -> tuple[int, int] | None:
    """An organized cloud's ``(rows, cols)`` with ``rows * cols == n``, or None."""
    if value is None:
        return None
    if not isinstance(value, tuple | list) or len(value) != 2:
        msg = f"{source}: grid_shape must be (rows, cols) or None, got {value!r}."
        raise ScanFormatError(msg)
    rows, cols = value
    if not all(isinstance(v, int | np.integer) and not isinstance(v, bool) for v in (rows, cols)):
        msg = f"{source}: grid_shape must hold two integers, got {value!r}."
        raise ScanFormatError(msg)
    shape = (int(rows), int(cols))
    if shape[0] < 1 or shape[1] < 1 or shape[0] * shape[1] != n:
        msg = (
            f"{source}: grid_shape (rows, cols) must be positive with rows * cols = n_points = "
            f"{n}, got {shape}."
        )
        raise ScanFormatError(msg)
    return shape


def checked_resolution(value: object, source: str) -> tuple[float, float] | None:
    """Two raw angular resolutions in ``(0, pi]`` radians (:data:`RESOLUTION_RAD`), or None."""
    try:
        return None if value is None else RESOLUTION_RAD.check("resolution_rad", value)
    except (TypeError, ValueError) as exc:
        msg = f"{source}: {exc}"
        raise ScanFormatError(msg) from None
