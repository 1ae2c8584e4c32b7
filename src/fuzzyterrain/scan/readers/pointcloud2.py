"""Decoding of ROS ``sensor_msgs/PointCloud2`` messages (ROS 1 and ROS 2 alike).

Fields are located by name, ``offset`` and ``datatype`` inside each ``point_step``-byte point;
rows are ``row_step`` bytes apart (padding allowed); ``is_bigendian`` sets the byte order. The
coordinates are read through strided views, so no copy of the other fields is made.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.errors import ScanFormatError

__all__ = ["POINTFIELD_DTYPES", "pointcloud2_xyz"]

POINTFIELD_DTYPES = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 8: "f8"}
"""``sensor_msgs/PointField`` datatype constants (INT8 … FLOAT64) to numpy type codes."""


def _int(msg: Any, name: str, src: str) -> int:
    value = getattr(msg, name, None)
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < 0:
        text = f"{src}: PointCloud2 {name} must be a non-negative integer, got {value!r}."
        raise ScanFormatError(text)
    return int(value)


def pointcloud2_xyz(
    msg: Any, *, source: str = "<PointCloud2>"
) -> tuple[NDArray[np.float64], tuple[int, int] | None]:
    """Coordinates of a ``PointCloud2`` message.

    Parameters
    ----------
    msg : sensor_msgs/PointCloud2
        Any object with the message's attributes (``height``, ``width``, ``fields``,
        ``is_bigendian``, ``point_step``, ``row_step``, ``data``), e.g. a rosbags message.
    source : str
        Named in error messages.

    Returns
    -------
    xyz_m : (height * width, 3) float64
        Row-major points; NaN/inf (no returns) are kept for organized clouds.
    grid_shape : (height, width) or None
        None when ``height == 1`` (unorganized).

    Raises
    ------
    ScanFormatError
        If fields x, y, z are missing or of an unknown type, or the data is shorter than the
        layout needs.
    """
    height, width = _int(msg, "height", source), _int(msg, "width", source)
    step, row_step = _int(msg, "point_step", source), _int(msg, "row_step", source)
    if height * width == 0:
        text = f"{source}: expected at least one point, got height x width = {height} x {width}."
        raise ScanFormatError(text)
    if step == 0 or row_step < width * step:
        text = (
            f"{source}: expected point_step > 0 and row_step >= width * point_step = "
            f"{width * step}, got point_step {step}, row_step {row_step}."
        )
        raise ScanFormatError(text)
    data = msg.data
    if isinstance(data, bytes | bytearray | memoryview):
        raw = np.frombuffer(data, dtype=np.uint8)
    else:
        raw = np.ascontiguousarray(data, dtype=np.uint8).reshape(-1)
    need = (height - 1) * row_step + width * step
    if raw.size < need:
        text = f"{source}: PointCloud2 data holds {raw.size} bytes, the layout needs {need}."
        raise ScanFormatError(text)
    order = ">" if bool(getattr(msg, "is_bigendian", False)) else "<"
    fields = {str(f.name): f for f in getattr(msg, "fields", ())}
    out = np.empty((height, width, 3))
    for k, axis in enumerate("xyz"):
        field = fields.get(axis)
        if field is None:
            text = f"{source}: expected PointCloud2 fields x, y, z, got {sorted(fields)}."
            raise ScanFormatError(text)
        code = POINTFIELD_DTYPES.get(int(field.datatype))
        if code is None:
            text = (
                f"{source}: field {axis!r} has unknown PointField datatype {field.datatype}; "
                f"expected one of {sorted(POINTFIELD_DTYPES)}."
            )
            raise ScanFormatError(text)
        dtype = np.dtype(order + code)
        offset = int(field.offset)
        if int(field.count) < 1 or offset < 0 or offset + dtype.itemsize > step:
            text = (
                f"{source}: field {axis!r} (offset {offset}, {dtype.itemsize} bytes, count "
                f"{field.count}) does not fit in point_step {step}."
            )
            raise ScanFormatError(text)
        view = np.ndarray(
            (height, width), dtype=dtype, buffer=raw, offset=offset, strides=(row_step, step)
        )
        with np.errstate(invalid="ignore"):  # signalling NaNs
            out[:, :, k] = view
    grid = (height, width) if height > 1 else None
    return out.reshape(-1, 3), grid
