"""LAS and LAZ files through laspy (LAZ decompression by lazrs), read in chunks."""

from __future__ import annotations

import logging
import mmap
import os
import struct
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._text import shortened
from fuzzyterrain.errors import InputWarning, ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers._common import check_file, decoding, make_cloud, require
from fuzzyterrain.scan.readers._las_crs import declared_crs
from fuzzyterrain.scan.readers._las_units import LAS_UNITS, UNIT_FACTORS_M, declared_units
from fuzzyterrain.scan.readers._laz import check_laz_structure

__all__ = ["LAS_CHUNK_POINTS", "LAS_UNITS", "MAX_LAZ_POINTS_PER_BYTE", "read_las"]

logger = logging.getLogger(__name__)

LAS_CHUNK_POINTS = 1_000_000
"""Points decoded at a time (memory stays bounded whatever the header claims)."""
_LAS_MIN_HEADER = 227  # LAS 1.0-1.2 public header
_LAS_14_HEADER = 375
_VLR_HEADER = 54
MAX_LAZ_POINTS_PER_BYTE = 1024
"""Plausibility bound of a LAZ header's point count (1M identical points compress to ~7.5 kB,
133 points per byte); a larger count is a corrupted header, not a file to decode for minutes."""


def _check_header(p: Path, size: int, src: str) -> None:
    """Check the public header's layout (and a LAZ file's chunks) before laspy trusts them.

    A damaged VLR count or data offset otherwise makes laspy parse garbage VLRs for minutes, and
    damaged LAZ chunk sizes make lazrs abort the process (see :mod:`._laz`).
    """
    with p.open("rb") as fh:
        head = fh.read(_LAS_14_HEADER)
    if len(head) < _LAS_MIN_HEADER or head[:4] != b"LASF":
        msg = f"{src}: expected a LAS header (signature 'LASF', {_LAS_MIN_HEADER} bytes), got none."
        raise ScanFormatError(msg)
    header_size, offset, n_vlrs = struct.unpack_from("<HII", head, 94)
    if not _LAS_MIN_HEADER <= header_size <= offset <= size:
        msg = (
            f"{src}: expected header size {header_size} <= point-data offset {offset} <= file size "
            f"{size} (truncated or corrupted header)."
        )
        raise ScanFormatError(msg)
    if n_vlrs * _VLR_HEADER > offset - header_size:
        msg = (
            f"{src}: header lists {n_vlrs} VLRs, more than fit in the {offset - header_size} bytes "
            "before the point data."
        )
        raise ScanFormatError(msg)
    if not head[104] & 0xC0:  # LAZ sets the point format's high bits
        return
    n = struct.unpack_from("<I", head, 107)[0]
    if head[25] >= 4 and header_size >= _LAS_14_HEADER:
        n = struct.unpack_from("<Q", head, 247)[0] or n
    with p.open("rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as data:
        check_laz_structure(data, n, struct.unpack_from("<H", head, 105)[0], src)


_UNIT_NAMES = {"m": "metres", "ft": "feet (0.3048 m)", "us-ft": "US survey feet (1200/3937 m)"}


def _unit_scale(header: object, units: str, src: str) -> tuple[float, float]:
    """Metres per unit of (x, y) and of z; warns when ``"auto"`` converts declared feet."""
    if units != "auto":
        return UNIT_FACTORS_M[units], UNIT_FACTORS_M[units]
    declared = declared_units(header)
    if declared is None:
        return 1.0, 1.0
    horizontal, vertical, where = declared
    h, v = UNIT_FACTORS_M[horizontal], UNIT_FACTORS_M[vertical]
    if (h, v) != (1.0, 1.0):
        msg = (
            f"{src}: the header declares x, y in {_UNIT_NAMES[horizontal]} and z in "
            f"{_UNIT_NAMES[vertical]} ({where}); the coordinates are converted to metres. Pass "
            "units='m' to keep the stored numbers, or the unit to convert silently."
        )
        warnings.warn(msg, InputWarning, stacklevel=3)
    return h, v


def read_las(
    path: str | os.PathLike[str],
    *,
    units: str = "auto",
    progress: Callable[[int, int, str], None] | None = None,
) -> PointCloud:
    """Read the scaled ``X Y Z`` of a LAS or LAZ file, in metres.

    Parameters
    ----------
    path : path-like
        LAS 1.0-1.4 file, any point format; ``.laz`` needs the lazrs backend.
    units : {"auto", "m", "ft", "us-ft"}, default "auto"
        Length unit of the stored coordinates: ``"auto"`` takes the one the header declares
        (GeoTIFF keys or WKT, see :mod:`._las_units`; metres if none) and converts feet to metres
        with an :class:`~fuzzyterrain.errors.InputWarning`; the others convert silently
        (``"ft"`` = 0.3048 m, ``"us-ft"`` = 1200/3937 m).
    progress : callable ``(points_done, points_total, label)``, optional
        Called after every chunk of :data:`LAS_CHUNK_POINTS` points (for a progress bar).

    Returns
    -------
    PointCloud
        Unorganized, in the file's coordinates converted to metres, scanner at the origin (LAS
        stores no scanner position: pass ``origin_m`` or a transform for georeferenced files),
        axis z.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ScanFormatError
        If the file is not a valid LAS/LAZ file or holds fewer points than its header says.
    ValueError
        If ``units`` is not one of :data:`LAS_UNITS`.

    Warns
    -----
    InputWarning
        When ``units="auto"`` and the header declares feet (the points are converted).
    """
    if units not in LAS_UNITS:
        msg = f"units must be one of {list(LAS_UNITS)}, got {units!r}."
        raise ValueError(msg)
    p = check_file(path)
    src = str(p)
    laspy = require("laspy", package="laspy", what="LAS/LAZ files")
    size = p.stat().st_size
    if p.suffix.lower() == ".laz":
        require("lazrs", package="lazrs", what="LAZ (compressed LAS) files")
    _check_header(p, size, src)
    chunks: list[NDArray[np.float64]] = []
    xyz_only = laspy.DecompressionSelection.XY_RETURNS_CHANNEL | laspy.DecompressionSelection.Z
    with (
        decoding(src, "LAS/LAZ file"),
        np.errstate(all="ignore"),  # damaged scales overflow to inf: no-returns
        laspy.open(
            str(p),
            laz_backend=laspy.LazBackend.Lazrs,  # the parallel one panics on damaged chunks
            read_evlrs=False,
            decompression_selection=xyz_only,
        ) as reader,
    ):
        header = reader.header
        n = int(header.point_count)
        scale = _unit_scale(header, units, src)
        declared = declared_crs(header)
        if n == 0:
            msg = f"{src}: expected at least one point, got an empty LAS file (point count 0)."
            raise ScanFormatError(msg)
        if header.are_points_compressed:
            if n > MAX_LAZ_POINTS_PER_BYTE * size:
                msg = f"{src}: header claims {n} points, more than a {size}-byte LAZ can hold."
                raise ScanFormatError(msg)
        elif n * header.point_format.size > size - header.offset_to_point_data:
            msg = (
                f"{src}: header says {n} points of {header.point_format.size} bytes, more than "
                f"the file holds after its header ({size - header.offset_to_point_data} bytes)."
            )
            raise ScanFormatError(msg)
        done = 0
        for chunk in reader.chunk_iterator(LAS_CHUNK_POINTS):
            xyz = np.stack([np.asarray(chunk.x), np.asarray(chunk.y), np.asarray(chunk.z)], axis=1)
            chunks.append(xyz.astype(np.float64))
            done += xyz.shape[0]
            if progress is not None:
                progress(done, n, f"reading {p.name}")
    got = sum(c.shape[0] for c in chunks)
    if got != n:
        msg = f"{src}: expected {n} points (header), got {got} (truncated?)."
        raise ScanFormatError(msg)
    xyz = np.concatenate(chunks)
    if scale != (1.0, 1.0):
        xyz *= np.array([scale[0], scale[0], scale[1]])
    return make_cloud(xyz, source=src, crs=_crs(declared, xyz, scale != (1.0, 1.0), src))


def _crs(
    declared: tuple[str, bool] | None, xyz: NDArray[np.float64], converted: bool, src: str
) -> str | None:
    """The CRS the header declares, if it can be the points': not after a unit conversion (the
    CRS is in the file's units), not one that is not projected (geographic, in degrees) for
    coordinates that are no degrees."""
    if declared is None:
        return None
    crs, projected = declared
    name = shortened(crs)
    if converted:
        logger.info("%s: its CRS %r is not kept (the points are converted to metres).", src, name)
        return None
    finite = np.isfinite(xyz[:, :2]).all(axis=1)  # damaged records read as inf
    lon, lat = np.abs(xyz[finite, :2]).max(axis=0, initial=0.0).tolist()
    if not projected and (lon > 180.0 or lat > 90.0):
        msg = (
            f"{src}: the header declares the geographic CRS {name!r} (degrees), but x reaches "
            f"{lon:.6g} and y {lat:.6g}: not degrees; the CRS is not kept (the map is in the "
            "file's coordinates, in metres)."
        )
        warnings.warn(msg, InputWarning, stacklevel=3)
        return None
    return crs
