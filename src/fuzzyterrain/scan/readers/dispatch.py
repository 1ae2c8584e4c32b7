"""``read_point_cloud``: any supported point-cloud file to a map-frame :class:`PointCloud`."""

from __future__ import annotations

import logging
import math
import os
import warnings
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._files import checked_path, existing_input
from fuzzyterrain._text import counted
from fuzzyterrain.errors import InputWarning, ScanFormatError
from fuzzyterrain.scan._suffixes import BAG_SUFFIXES
from fuzzyterrain.scan.cloud import CloudPose, PointCloud
from fuzzyterrain.scan.origin import check_origin
from fuzzyterrain.scan.pose import Frame, axis_vector, default_frame, map_from_input
from fuzzyterrain.scan.readers.e57 import read_e57
from fuzzyterrain.scan.readers.las import read_las
from fuzzyterrain.scan.readers.npy import read_npy
from fuzzyterrain.scan.readers.pcd import read_pcd
from fuzzyterrain.scan.readers.ply import read_ply
from fuzzyterrain.scan.readers.rosbag import read_bag
from fuzzyterrain.scan.readers.text import read_text

__all__ = ["BAG_SUFFIXES", "CLOUD_SUFFIXES", "read_point_cloud"]

logger = logging.getLogger(__name__)

_PLAIN: dict[str, Callable[[Path], PointCloud]] = {
    ".pcd": read_pcd,
    ".ply": read_ply,
    ".las": read_las,
    ".laz": read_las,
    ".xyz": read_text,
    ".txt": read_text,
    ".csv": read_text,
    ".asc": read_text,
    ".npy": read_npy,
}
CLOUD_SUFFIXES = (*sorted([*_PLAIN, ".e57"]), *BAG_SUFFIXES)
"""Every suffix :func:`read_point_cloud` understands (case-insensitive)."""


def _read_input(
    p: Path,
    *,
    topic: str | None,
    index: int | None,
    time_s: float | None,
    units: str | None,
    progress: Callable[[int, int, str], None] | None,
) -> PointCloud:
    is_bag_dir = p.is_dir() and (p / "metadata.yaml").is_file()
    suffix = p.suffix.lower()
    if p.is_dir() and not is_bag_dir:
        msg = f"{p}: a directory is read only as a ROS 2 bag, but it has no metadata.yaml."
        raise ScanFormatError(msg)
    if suffix == ".npz" and not is_bag_dir:
        msg = (
            f"{p}: .npz files are range images, not point clouds; read them with "
            "fuzzyterrain.scan.read_scan."
        )
        raise ScanFormatError(msg)
    if is_bag_dir or suffix in BAG_SUFFIXES:
        return read_bag(p, topic=topic, index=index, time_s=time_s, progress=progress)
    for name, value in (("topic", topic), ("time_s", time_s)):
        if value is not None:
            msg = f"{name} applies to ROS bags only, got {name}={value!r} for {p}."
            raise ValueError(msg)
    if units not in (None, "auto") and suffix not in (".las", ".laz"):
        msg = f"units applies to LAS/LAZ files only, got units={units!r} for {p}."
        raise ValueError(msg)
    if suffix == ".e57":
        return read_e57(p, index=index)
    if index is not None:
        msg = f"index applies to ROS bags and E57 files only, got index={index!r} for {p}."
        raise ValueError(msg)
    if suffix in (".las", ".laz"):
        return read_las(p, units=units or "auto", progress=progress)  # chunked: reports progress
    reader = _PLAIN.get(suffix)
    if reader is None:
        msg = f"{p}: unknown point-cloud suffix {suffix!r}; must be one of {list(CLOUD_SUFFIXES)}."
        raise ScanFormatError(msg)
    return reader(p)


LARGE_COORDINATE_M = 1e5
""":func:`read_point_cloud` warns when a map-frame coordinate exceeds this without a transform."""


def _warn_large(cloud: PointCloud) -> None:
    """Warn when the map frame keeps coordinates beyond :data:`LARGE_COORDINATE_M`."""
    finite = cloud.xyz_m[np.all(np.isfinite(cloud.xyz_m), axis=-1)]
    largest = float(np.abs(finite).max()) if finite.size else 0.0
    if largest > LARGE_COORDINATE_M:
        msg = (
            f"{cloud.source}: coordinates reach {largest:.6g} m, beyond {LARGE_COORDINATE_M:g} m "
            "without a transform (georeferenced?): the map keeps the file's coordinates, where "
            "float32 (7 significant digits) loses millimetres or more. Give the scanner position "
            "(origin_m) or a transform to the robot frame to map about it."
        )
        warnings.warn(msg, InputWarning, stacklevel=3)


def _metres(value: float) -> str:
    """A coordinate to the millimetre, without trailing zeros (``1.5``, ``-0.012``, ``0``)."""
    text = f"{value:.3f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _axis(axis: NDArray[np.float64]) -> str:
    """``x``/``y``/``z`` (or ``-x`` ...) for an axis along one of them, else the unit vector
    with 3 significant digits."""
    for name, unit in _AXES.items():
        for sign, prefix in ((1.0, ""), (-1.0, "-")):
            if np.allclose(axis, sign * np.asarray(unit), rtol=0.0, atol=1e-9):
                return prefix + name
    parts = (f"{v:.3g}" for v in axis + 0.0)  # + 0.0: no "-0"
    return f"({', '.join(parts)})"


_COARSEST_RESOLUTION_DEG = 10.0  # far coarser than any lidar's raw step (a few degrees at most)


def _warn_coarse_resolution(cloud: PointCloud) -> None:
    """Warn when a given resolution is coarser than any scanner's: degrees taken as radians?"""
    res = cloud.resolution_rad
    if res is None or max(res) <= math.radians(_COARSEST_RESOLUTION_DEG):
        return
    deg = ", ".join(f"{math.degrees(v):.3g}" for v in res)
    msg = (
        f"{cloud.source}: the angular resolution given (resolution_rad) is ({deg}) degrees, "
        f"coarser than {_COARSEST_RESOLUTION_DEG:g} degrees and any lidar's raw step (a few "
        "degrees at most): check the value and its unit."
    )
    warnings.warn(msg, InputWarning, stacklevel=3)


def _zero_fill_as_no_returns(cloud: PointCloud) -> PointCloud:
    """``cloud`` with its points at exactly (0, 0, 0) in the file's coordinates as no-returns,
    when the scanner sits there (its origin, given or from the file, is (0, 0, 0)): drivers
    (Ouster's, many PCD writers) fill missing returns with zeros, and the scanner's own position
    is never a return. A registered cloud with its scanner elsewhere keeps such a point."""
    if np.any(cloud.origin_m != 0.0):
        return cloud
    zero = np.all(cloud.xyz_m == 0.0, axis=1)
    n = int(np.count_nonzero(zero))
    if not n:
        return cloud
    if n == np.count_nonzero(np.isfinite(cloud.xyz_m).all(axis=1)):
        msg = f"{cloud.source}: every point is at (0, 0, 0): a zero-filled cloud, no return."
        raise ScanFormatError(msg)
    xyz = cloud.xyz_m.copy()
    xyz[zero] = np.nan
    logger.info(
        "%s: %s at exactly (0, 0, 0) taken as no-returns.", cloud.source, counted(n, "point")
    )
    return replace(cloud, xyz_m=xyz)


def _summary(cloud: PointCloud) -> str:
    """The line :func:`read_point_cloud` logs: ``scan.pcd: 24989 points (24989 finite),
    unorganized, scanner origin (0, 0, 0) m, rotation axis z.``"""
    origin = ", ".join(_metres(float(v)) for v in cloud.origin_m)
    return (
        f"{cloud.source}: {cloud.n_points} points ({cloud.n_valid} finite), {cloud.layout}, "
        f"scanner origin ({origin}) m, rotation axis {_axis(cloud.rotation_axis)}."
    )


def read_point_cloud(
    path: str | os.PathLike[str],
    *,
    transform: str | os.PathLike[str] | ArrayLike | None = None,
    frame: Frame | None = None,
    rotation_axis: str | ArrayLike | None = None,
    origin_m: ArrayLike | None = None,
    resolution_rad: tuple[float, float] | None = None,
    topic: str | None = None,
    index: int | None = None,
    time_s: float | None = None,
    min_range_m: float | None = None,
    max_height_m: float | None = None,
    units: str | None = None,
    progress: Callable[[int, int, str], None] | None = None,
) -> PointCloud:
    """Read a point cloud, move it to the map frame and filter it.

    The map frame (X right, Y forward, Z up) has its origin at the scanner: without
    ``transform`` the points are expressed relative to the scanner origin (so a georeferenced
    cloud read with its scanner's ``origin_m`` lands around 0), axes as in the input frame
    (turned by ``frame``); with ``transform`` its origin is the robot's, and the scanner origin is
    moved into the robot frame like the points.

    Parameters
    ----------
    path : path-like
        A file with one of :data:`CLOUD_SUFFIXES`, or a ROS 2 bag directory. ``.npz`` range
        images are refused (use :func:`fuzzyterrain.scan.read_scan`).
    transform : path-like or (4, 4) array_like, optional
        Input frame to robot frame (a text file of 4 lines of 4 numbers, or the matrix).
    frame : {"paper", "rep103"}, optional
        Convention of the robot frame; REP-103 (x forward, y left, z up) maps to X = −y, Y = x,
        Z = z. Default :func:`~fuzzyterrain.scan.pose.default_frame`: ``"rep103"`` for ROS bags
        (ROS's convention), ``"paper"`` for every other file.
    rotation_axis : {"x", "y", "z"}, "AX,AY,AZ" or (3,) array_like, optional
        The scanner's extra-rotation axis in the input frame; default z (spinning lidars, yawing
        scanners; use x for a pitching scanner, y for a rolling one).
    origin_m : (3,) array_like, optional
        Scanner origin in the input frame (for a georeferenced cloud: in the file's coordinates);
        default the file's (PCD VIEWPOINT) or 0.
    resolution_rad : (float, float), optional
        Raw angular resolutions for spherical sub-sampling; default: inferred.
    topic, index, time_s
        Bag message selection (see :func:`~fuzzyterrain.scan.readers.rosbag.read_bag`);
        ``index`` also picks the scan of an E57 file.
    min_range_m : float, optional
        Drop points closer than this to the scanner (robot self-hits).
    max_height_m : float, optional
        Drop points whose map-frame Z is above this (ceilings, canopies).
    units : {"auto", "m", "ft", "us-ft"}, optional
        LAS/LAZ only: the unit of the stored coordinates (see
        :func:`~fuzzyterrain.scan.readers.las.read_las`); default ``"auto"``, the header's.
    progress : callable ``(done, total, label)``, optional
        Progress callback while a bag or a LAS/LAZ file is read (messages or points).

    Returns
    -------
    PointCloud
        Points, origin and axis in the map frame (X right, Y forward, Z up), filters applied
        (organized clouds keep their shape with NaN rows); its ``pose`` records the transform
        from the file's coordinates.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist (a missing transform file raises
        :class:`~fuzzyterrain.errors.TransformNotFoundError`, which is both).
    ScanFormatError
        If the file, the transform or the selection is invalid, the scanner origin lies more than
        :data:`~fuzzyterrain.scan.origin.MAX_ORIGIN_DISTANCE_RATIO` bounding-box diagonals from
        the points (:func:`~fuzzyterrain.scan.origin.check_origin`), or no point is left.
    ValueError
        If an option is invalid or does not apply to the format.

    Warns
    -----
    InputWarning
        If the scanner origin lies farther from the points' bounding box than its diagonal (a
        georeferenced cloud without ``origin_m``; the check is made in the file's coordinates,
        before any ``transform``).
    """
    # a folder: a ROS 2 bag
    p = existing_input(checked_path("path", path), "Scan file", folder=True)
    frame = default_frame(p) if frame is None else frame
    to_map = map_from_input(transform, frame=frame)
    cloud = _read_input(p, topic=topic, index=index, time_s=time_s, units=units, progress=progress)
    if rotation_axis is not None or origin_m is not None or resolution_rad is not None:
        cloud = replace(
            cloud,
            rotation_axis=cloud.rotation_axis
            if rotation_axis is None
            else axis_vector(rotation_axis),
            origin_m=cloud.origin_m if origin_m is None else np.asarray(origin_m),
            resolution_rad=cloud.resolution_rad if resolution_rad is None else resolution_rad,
        )
    cloud = _zero_fill_as_no_returns(cloud)
    if resolution_rad is not None:
        _warn_coarse_resolution(cloud)
    check_origin(cloud, warn=True)
    shift = np.eye(4)
    if transform is None:  # the map frame is centred at the scanner
        shift[:3, 3] = -cloud.origin_m
        cloud = replace(cloud, xyz_m=cloud.xyz_m - cloud.origin_m, origin_m=np.zeros(3))
        _warn_large(cloud)
    if not np.array_equal(to_map, np.eye(4)):
        cloud = cloud.transformed(to_map)
    pose = CloudPose(
        map_from_input=to_map @ shift, convention=frame, transformed=transform is not None
    )
    cloud = replace(cloud, pose=pose)
    if min_range_m is not None or max_height_m is not None:
        cloud = cloud.filtered(min_range_m=min_range_m, max_height_m=max_height_m)
    logger.info("%s", _summary(cloud))
    return cloud
