"""NumPy ``.npy`` arrays of points: ``(n, 3)``, organized ``(rows, cols, 3)`` or fields x, y, z."""

from __future__ import annotations

import os
import tokenize
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers._common import check_file, make_cloud, xyz_columns

__all__ = ["read_npy"]


def _load(p: os.PathLike[str], src: str) -> NDArray[Any]:
    """``np.load`` after checking that the header's shape fits the file (no huge allocation)."""
    size = os.path.getsize(p)
    try:
        with open(p, "rb") as fh:
            version = np.lib.format.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
            elif version == (2, 0):
                shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
            else:
                msg = f"{src}: expected .npy format version 1.0 or 2.0, got {version}."
                raise ScanFormatError(msg)
            offset = fh.tell()
    except (ValueError, OSError, EOFError, SyntaxError, TypeError, tokenize.TokenError) as exc:
        msg = f"{src}: not a valid .npy file ({type(exc).__name__}: {exc})."
        raise ScanFormatError(msg) from exc
    if dtype.hasobject:
        msg = f"{src}: expected a numeric array, got dtype {dtype} (objects are not loaded)."
        raise ScanFormatError(msg)
    need = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if need != size - offset:
        msg = f"{src}: header needs {need} data bytes, the file holds {size - offset}."
        raise ScanFormatError(msg)
    try:
        return np.asarray(np.load(p, allow_pickle=False))
    except (ValueError, OSError, EOFError) as exc:
        msg = f"{src}: not a readable .npy file ({exc})."
        raise ScanFormatError(msg) from exc


def read_npy(path: str | os.PathLike[str]) -> PointCloud:
    """Read points from a ``.npy`` file.

    Parameters
    ----------
    path : path-like
        A real array of shape ``(n, 3)`` (unorganized) or ``(rows, cols, 3)`` (organized, NaN =
        no return), or a structured array with fields ``x``, ``y``, ``z`` (1-D, or 2-D organized).

    Returns
    -------
    PointCloud
        In the array's frame, scanner at the origin, rotation axis z.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ScanFormatError
        If it is not a readable ``.npy`` file or the array has another shape or type.
    """
    p = check_file(path)
    src = str(p)
    arr = _load(p, src)
    if arr.dtype.names:
        columns = {name: arr[name].reshape(-1) for name in arr.dtype.names}
        xyz = xyz_columns(columns, ("x", "y", "z"), src)
        grid = (int(arr.shape[0]), int(arr.shape[1])) if arr.ndim == 2 else None
        if arr.ndim not in (1, 2):
            msg = f"{src}: expected a 1-D or 2-D structured array, got shape {arr.shape}."
            raise ScanFormatError(msg)
    elif arr.dtype.kind in "fiu" and arr.ndim in (2, 3) and arr.shape[-1] == 3:
        with np.errstate(invalid="ignore"):  # signalling NaNs
            xyz = arr.reshape(-1, 3).astype(np.float64)
        grid = (int(arr.shape[0]), int(arr.shape[1])) if arr.ndim == 3 else None
    else:
        msg = (
            f"{src}: expected a real array of shape (n, 3) or (rows, cols, 3), got "
            f"{arr.dtype} {arr.shape}."
        )
        raise ScanFormatError(msg)
    if grid is not None and grid[0] * grid[1] == 0:
        msg = f"{src}: expected at least one point, got an empty {arr.shape} array."
        raise ScanFormatError(msg)
    return make_cloud(xyz, source=src, grid_shape=grid)
