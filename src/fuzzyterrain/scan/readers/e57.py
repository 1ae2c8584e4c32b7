"""E57 files (ASTM E2807) through pye57 / libE57Format: one scan, in the scanner's own frame.

Points are read in the scan's local coordinates (scanner at the origin); the scan's pose to the
file's world frame is not applied (pass it as a transform if wanted). Cartesian and spherical
(range, azimuth from x toward y, elevation from the xy plane) coordinates are supported; points
flagged invalid are no-returns; ``rowIndex``/``columnIndex`` make the cloud organized.
"""

from __future__ import annotations

import logging
import os

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import integer
from fuzzyterrain._text import counted
from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers._common import check_file, decoding, make_cloud, require

__all__ = ["MAX_EMPTY_CELLS_PER_POINT", "read_e57"]

logger = logging.getLogger(__name__)

MAX_EMPTY_CELLS_PER_POINT = 16
"""A row/column grid larger than this many cells per point is treated as unorganized."""


def _xyz(data: dict[str, NDArray[np.generic]], src: str) -> NDArray[np.float64]:
    if all(f"cartesian{a}" in data for a in "XYZ"):
        return np.stack([np.asarray(data[f"cartesian{a}"], np.float64) for a in "XYZ"], axis=1)
    if all(f"spherical{a}" in data for a in ("Range", "Azimuth", "Elevation")):
        r = np.asarray(data["sphericalRange"], np.float64)
        az = np.asarray(data["sphericalAzimuth"], np.float64)
        el = np.asarray(data["sphericalElevation"], np.float64)
        return np.stack(
            [r * np.cos(el) * np.cos(az), r * np.cos(el) * np.sin(az), r * np.sin(el)], axis=1
        )
    msg = f"{src}: expected cartesianX/Y/Z or sphericalRange/Azimuth/Elevation, got {sorted(data)}."
    raise ScanFormatError(msg)


def _organize(
    xyz: NDArray[np.float64], data: dict[str, NDArray[np.generic]], src: str
) -> tuple[NDArray[np.float64], tuple[int, int] | None]:
    if "rowIndex" not in data or "columnIndex" not in data or not xyz.shape[0]:
        return xyz, None
    row = np.asarray(data["rowIndex"], dtype=np.int64)
    col = np.asarray(data["columnIndex"], dtype=np.int64)
    if row.min() < 0 or col.min() < 0:
        return xyz, None
    shape = (int(row.max()) + 1, int(col.max()) + 1)
    if shape[0] * shape[1] > MAX_EMPTY_CELLS_PER_POINT * xyz.shape[0] + 1024:
        logger.info("%s: row/column grid %s too sparse, read as unorganized.", src, shape)
        return xyz, None
    flat = row * shape[1] + col
    if np.bincount(flat, minlength=shape[0] * shape[1]).max() > 1:
        logger.info("%s: repeated row/column indices, read as unorganized.", src)
        return xyz, None
    grid = np.full((shape[0] * shape[1], 3), np.nan)
    grid[flat] = xyz
    return grid, shape


def read_e57(path: str | os.PathLike[str], *, index: int | None = None) -> PointCloud:
    """Read one scan of an E57 file.

    Parameters
    ----------
    path : path-like
        E57 file.
    index : int, optional
        Scan (``data3D`` entry) to read; default 0, the only one in single-scan files.

    Returns
    -------
    PointCloud
        In the scan's local frame, scanner at the origin, rotation axis z; organized by
        ``(rowIndex, columnIndex)`` when the file has them.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    TypeError
        If ``index`` is not an integer.
    ValueError
        If ``index`` is negative.
    ScanFormatError
        If the file is not a valid E57 file, has no such scan, or the scan holds no point.
    """
    i = 0 if index is None else integer("index", index, lo=0)  # before the file: a clear message
    p = check_file(path)
    src = str(p)
    pye57 = require("pye57", package="pye57", what="E57 files")
    with decoding(src, "E57 file"):
        e57 = pye57.E57(str(p), mode="r")
        try:
            count = int(e57.scan_count)
            if not i < count:
                msg = (
                    f"{src}: no scan number {i} (index); the file holds "
                    f"{counted(count, 'scan')}{', numbered from 0' if count else ''}."
                )
                raise ScanFormatError(msg)
            header = e57.get_header(i)
            if header.point_count == 0:
                msg = f"{src}: expected at least one point, scan {i} is empty."
                raise ScanFormatError(msg)
            data = e57.read_scan(i, row_column=True, transform=False, ignore_missing_fields=True)
        finally:
            e57.close()
    xyz, grid = _organize(_xyz(data, src), data, src)
    return make_cloud(xyz, source=src, grid_shape=grid)
