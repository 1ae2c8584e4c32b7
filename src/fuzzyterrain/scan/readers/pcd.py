"""PCD (Point Cloud Library) files: ascii, binary and binary_compressed; organized or not.

A strict own parser rather than pypcd4: pypcd4 does not check the data length against the header
(a truncated ``binary`` file yields fewer points silently), parses ``ascii`` with a single-space
delimiter (tabs or double spaces fail), trusts the header's sizes before allocating, and raises
pydantic, struct, LZF or numpy errors on damaged files. ``binary_compressed`` data is decompressed
with python-neo-lzf (the LZF codec pypcd4 uses too). Header layout (PCD v0.7):
``VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA``.
"""

from __future__ import annotations

import io
import logging
import os
import struct

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.pose import rotation_from_quaternion
from fuzzyterrain.scan.readers._common import check_file, make_cloud, require

__all__ = ["PCD_ENCODINGS", "read_pcd"]

logger = logging.getLogger(__name__)

PCD_ENCODINGS = ("ascii", "binary", "binary_compressed")
_KEYS = ("VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS")
_SIZES = {"F": (4, 8), "I": (1, 2, 4, 8), "U": (1, 2, 4, 8)}
_MAX_HEADER_BYTES = 64 * 1024
_MAX_LZF_RATIO = 100  # an LZF back-reference codes at most 264 bytes in 3: ratio < 90
_MAX_POINT_BYTES = 1 << 20  # SIZE x COUNT summed over the fields (PCL descriptors: < 3 KiB)


def _header(data: bytes, src: str) -> tuple[dict[str, list[str]], int]:
    """Header entries (key -> tokens) and the offset where the data starts."""
    entries: dict[str, list[str]] = {}
    pos = 0
    while pos < min(len(data), _MAX_HEADER_BYTES):
        end = data.find(b"\n", pos)
        end = len(data) if end < 0 else end
        try:
            line = data[pos:end].decode("ascii").strip()
        except UnicodeDecodeError as exc:
            msg = f"{src}: expected a text PCD header line, got non-ASCII bytes at offset {pos}."
            raise ScanFormatError(msg) from exc
        pos = end + 1
        if not line or line.startswith("#"):
            continue
        key, *tokens = line.split()
        key = key.upper()
        if key == "DATA":
            entries["DATA"] = tokens
            return entries, min(pos, len(data))
        if key not in _KEYS:
            msg = f"{src}: unknown PCD header entry {key!r}; expected one of {[*_KEYS, 'DATA']}."
            raise ScanFormatError(msg)
        if key in entries:
            msg = f"{src}: PCD header entry {key} appears twice."
            raise ScanFormatError(msg)
        entries[key] = tokens
    msg = f"{src}: expected a PCD header ending in a DATA line, got none (not a PCD file?)."
    raise ScanFormatError(msg)


def _ints(entries: dict[str, list[str]], key: str, src: str) -> list[int]:
    try:
        values = [int(v) for v in entries[key]]
    except KeyError:
        msg = f"{src}: PCD header has no {key} line."
        raise ScanFormatError(msg) from None
    except ValueError:
        msg = f"{src}: PCD {key} must hold integers, got {entries[key]}."
        raise ScanFormatError(msg) from None
    if any(v < 0 for v in values):
        msg = f"{src}: PCD {key} must be non-negative, got {values}."
        raise ScanFormatError(msg)
    return values


def _dtype(entries: dict[str, list[str]], src: str) -> np.dtype[np.void]:
    fields = entries.get("FIELDS", [])
    types = [t.upper() for t in entries.get("TYPE", [])]
    sizes = _ints(entries, "SIZE", src)
    counts = _ints(entries, "COUNT", src) if "COUNT" in entries else [1] * len(fields)
    n = len(fields)
    if not n or not (len(types) == len(sizes) == len(counts) == n):
        msg = (
            f"{src}: expected as many SIZE, TYPE and COUNT entries as FIELDS ({n}), got "
            f"{len(sizes)}, {len(types)} and {len(counts)}."
        )
        raise ScanFormatError(msg)
    parts: list[tuple[str, str, tuple[int, ...]]] = []
    point_bytes = 0
    for i, (name, kind, size, count) in enumerate(zip(fields, types, sizes, counts, strict=True)):
        if size not in _SIZES.get(kind, ()):
            msg = (
                f"{src}: field {name!r} has unknown type {kind}{size}; expected F4, F8, I1-I8 or "
                "U1-U8."
            )
            raise ScanFormatError(msg)
        if count < 1:
            msg = f"{src}: field {name!r} must have COUNT >= 1, got {count}."
            raise ScanFormatError(msg)
        point_bytes += size * count
        if point_bytes > _MAX_POINT_BYTES:
            msg = (
                f"{src}: expected at most {_MAX_POINT_BYTES} bytes per point (SIZE x COUNT over "
                f"the fields), got {point_bytes} by field {name!r} (COUNT {count}; corrupted?)."
            )
            raise ScanFormatError(msg)
        label = f"_pad{i}" if name == "_" else name
        if any(label == p[0] for p in parts):
            msg = f"{src}: field {name!r} appears twice in FIELDS."
            raise ScanFormatError(msg)
        code = {"F": "f", "I": "i", "U": "u"}[kind]
        parts.append((label, f"<{code}{size}", (count,) if count > 1 else ()))
    for axis in ("x", "y", "z"):
        found = [p for p in parts if p[0] == axis]
        if not found or found[0][2]:
            msg = f"{src}: expected fields x, y, z with COUNT 1, got FIELDS {fields}."
            raise ScanFormatError(msg)
    return np.dtype(parts)


def _decode(
    data: bytes, start: int, dtype: np.dtype[np.void], n: int, encoding: str, src: str
) -> NDArray[np.float64]:
    body = memoryview(data)[start:]
    need = n * dtype.itemsize
    if encoding == "ascii":
        try:
            text = bytes(body).decode("ascii")
            if not text.strip():
                msg = f"{src}: expected {n} ascii rows of point data, got none."
                raise ScanFormatError(msg)
            table = np.loadtxt(io.StringIO(text), dtype=np.float64, ndmin=2, comments=None)
        except (UnicodeDecodeError, ValueError) as exc:
            msg = f"{src}: ascii PCD data is not a table of numbers ({exc})."
            raise ScanFormatError(msg) from exc
        first: dict[str, int] = {}  # first column of each field (COUNT columns each)
        width = 0
        for name in dtype.names or ():
            first[name] = width
            width += int(np.prod(dtype[name].shape))
        if table.shape != (n, width):
            msg = f"{src}: expected {n} ascii rows of {width} values, got {table.shape}."
            raise ScanFormatError(msg)
        return table[:, [first["x"], first["y"], first["z"]]]
    if encoding == "binary":
        if len(body) < need:
            msg = (
                f"{src}: expected {need} bytes of binary point data, got {len(body)} (truncated?)."
            )
            raise ScanFormatError(msg)
        if len(body) > need:
            logger.warning("%s: %d bytes after the point data ignored.", src, len(body) - need)
        rec = np.frombuffer(body, dtype=dtype, count=n)
        with np.errstate(invalid="ignore"):  # signalling NaNs
            return np.stack([rec[a].astype(np.float64) for a in ("x", "y", "z")], axis=1)
    if len(body) < 8:
        msg = f"{src}: expected an 8-byte compressed-size header, got {len(body)} bytes."
        raise ScanFormatError(msg)
    packed, unpacked = struct.unpack("<II", body[:8])
    if unpacked != need:
        msg = (
            f"{src}: expected {need} bytes once decompressed (POINTS x point size), got {unpacked}."
        )
        raise ScanFormatError(msg)
    if packed > len(body) - 8 or unpacked > _MAX_LZF_RATIO * packed + 64:
        msg = f"{src}: compressed block of {packed} bytes does not fit the file (truncated?)."
        raise ScanFormatError(msg)
    lzf = require("lzf", package="python-neo-lzf", what="binary_compressed PCD files")
    try:
        raw = lzf.decompress(bytes(body[8 : 8 + packed]), unpacked) if need else b""
    except ValueError as exc:
        msg = f"{src}: LZF data is corrupted ({exc})."
        raise ScanFormatError(msg) from exc
    if raw is None or len(raw) != need:
        msg = f"{src}: LZF data does not decompress to {need} bytes (corrupted)."
        raise ScanFormatError(msg)
    out = np.empty((n, 3))
    offset = 0
    for name in dtype.names or ():
        sub = dtype[name]
        if name in ("x", "y", "z"):
            with np.errstate(invalid="ignore"):  # signalling NaNs
                out[:, "xyz".index(name)] = np.frombuffer(raw, dtype=sub, count=n, offset=offset)
        offset += sub.itemsize * n
    return out


def _viewpoint(
    entries: dict[str, list[str]], src: str
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Scanner origin and rotation axis (the sensor's z) in the file's frame from VIEWPOINT.

    VIEWPOINT ``tx ty tz qw qx qy qz`` is the sensor's pose in the cloud's frame (PCL's
    ``sensor_origin_`` and ``sensor_orientation_``): the origin is ``t``, the sensor's z axis
    ``R(q) e_z``.
    """
    if "VIEWPOINT" not in entries:
        return np.zeros(3), np.array([0.0, 0.0, 1.0])
    try:
        view = [float(v) for v in entries["VIEWPOINT"]]
    except ValueError:
        view = []
    if len(view) != 7 or not np.all(np.isfinite(view)):
        got = entries["VIEWPOINT"]
        msg = f"{src}: VIEWPOINT must be 7 numbers tx ty tz qw qx qy qz, got {got}."
        raise ScanFormatError(msg)
    rot = rotation_from_quaternion(view[3:], source=f"{src}: VIEWPOINT")
    return np.array(view[:3]), rot[:, 2]


def read_pcd(path: str | os.PathLike[str]) -> PointCloud:
    """Read a PCD file in its own (sensor) frame.

    Parameters
    ----------
    path : path-like
        PCD v0.7 (or .5/.6 without VIEWPOINT) file with fields ``x y z`` (any numeric type, other
        fields ignored); NaN = no return.

    Returns
    -------
    PointCloud
        ``(HEIGHT * WIDTH, 3)`` points, organized with ``grid_shape = (HEIGHT, WIDTH)`` when
        ``HEIGHT > 1``, in the file's frame. VIEWPOINT (the sensor's pose in that frame) gives
        the scanner origin (its translation) and the rotation axis (the sensor's z axis, turned
        by its quaternion); without VIEWPOINT the origin is 0 and the axis z.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ScanFormatError
        If the header or data are malformed (the message names the file and the problem).
    """
    p = check_file(path)
    src = str(p)
    data = p.read_bytes()
    entries, start = _header(data, src)
    encoding = (entries["DATA"] or [""])[0].lower()
    if encoding not in PCD_ENCODINGS:
        msg = f"{src}: unknown PCD DATA {encoding!r}; expected one of {list(PCD_ENCODINGS)}."
        raise ScanFormatError(msg)
    dtype = _dtype(entries, src)
    width = _ints(entries, "WIDTH", src)
    height = _ints(entries, "HEIGHT", src) if "HEIGHT" in entries else [1]
    if len(width) != 1 or len(height) != 1:
        msg = f"{src}: WIDTH and HEIGHT must be one integer each, got {width} and {height}."
        raise ScanFormatError(msg)
    n = width[0] * height[0]
    points = _ints(entries, "POINTS", src) if "POINTS" in entries else [n]
    if points != [n]:
        msg = f"{src}: expected POINTS = WIDTH x HEIGHT = {n}, got {points}."
        raise ScanFormatError(msg)
    if n == 0:
        msg = f"{src}: expected at least one point, got an empty PCD (POINTS 0)."
        raise ScanFormatError(msg)
    if encoding != "ascii" and n * dtype.itemsize > _MAX_LZF_RATIO * len(data):
        msg = f"{src}: header claims {n} points, far more than the file can hold (corrupted?)."
        raise ScanFormatError(msg)
    origin, axis = _viewpoint(entries, src)
    xyz = _decode(data, start, dtype, n, encoding, src)
    grid = (height[0], width[0]) if height[0] > 1 else None
    return make_cloud(xyz, source=src, grid_shape=grid, origin_m=origin, rotation_axis=axis)
