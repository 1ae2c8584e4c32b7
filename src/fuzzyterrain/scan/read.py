"""One entry point for every supported scan file: :func:`read`.

The kind of file is known from its name before it is read: ``.npz`` is a range image
(:class:`~fuzzyterrain.scan.range_scan.RangeScan`), a ROS bag (``.bag``, ``.mcap``, ``.db3`` or a
ROS 2 bag folder) and every other supported suffix a point cloud
(:class:`~fuzzyterrain.scan.cloud.PointCloud`). Options that do not apply to that kind are refused
before anything is read (:func:`check_read_options`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from fuzzyterrain._files import checked_path

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from fuzzyterrain.scan.cloud import PointCloud
    from fuzzyterrain.scan.pose import Frame
    from fuzzyterrain.scan.range_scan import RangeScan

__all__ = [
    "CLOUD_OPTIONS",
    "ScanKind",
    "check_read_options",
    "cloud_only_message",
    "read",
    "scan_kind",
]

ScanKind = Literal["range image", "point cloud", "bag"]

CLOUD_OPTIONS = (
    "transform",
    "frame",
    "rotation_axis",
    "resolution_rad",
    "origin_m",
    "topic",
    "index",
    "time_s",
    "units",
)
"""Options of :func:`read` for point clouds and bags only (``units`` for LAS/LAZ files only)."""


def cloud_only_message(options: Sequence[str], names: Mapping[str, str], what: str) -> str:
    """``"--frame, --topic: for point clouds and bags only, not <what>."`` for the given
    ``options`` (of :data:`CLOUD_OPTIONS`, named by ``names``); ``units`` is named apart, as for
    LAS/LAZ files only."""
    parts = []
    general = [names.get(o, o) for o in options if o != "units"]
    if general:
        parts.append(f"{', '.join(general)}: for point clouds and bags only")
    if "units" in options:
        parts.append(f"{names.get('units', 'units')}: for LAS/LAZ files only")
    return f"{'; '.join(parts)}, not {what}."


def scan_kind(path: str | os.PathLike[str]) -> ScanKind:
    """What :func:`read` reads ``path`` as, from its name (a folder is a ROS 2 bag)."""
    from fuzzyterrain.scan._suffixes import is_bag

    p = checked_path("path", path)
    if is_bag(p):
        return "bag"
    return "range image" if p.suffix.lower() == ".npz" else "point cloud"


def check_read_options(
    path: str | os.PathLike[str],
    options: Mapping[str, object],
    *,
    names: Mapping[str, str] | None = None,
) -> None:
    """Check that the given ``options`` of :func:`read` apply to the kind of ``path``.

    Parameters
    ----------
    path : path-like
        The file to be read (it is not opened).
    options : mapping
        Option name -> value; ``None`` means not given.
    names : mapping, optional
        How the message names each option (the CLI passes its flags); default the names of
        :func:`read`'s parameters.

    Raises
    ------
    ValueError
        If an option does not apply to the kind of file, two options exclude each other, or
        ``rotation_axis`` is not an axis.
    """
    from fuzzyterrain.scan._suffixes import BAG_SUFFIXES
    from fuzzyterrain.scan.pose import axis_vector

    def name(option: str) -> str:
        return option if names is None else names.get(option, option)

    unknown = sorted(set(options) - {*CLOUD_OPTIONS, "min_range_m", "max_range_m", "max_height_m"})
    if unknown:
        msg = f"unknown read options {unknown}."
        raise TypeError(msg)
    given = {  # units="auto" is the default: as if not given
        key
        for key, value in options.items()
        if value is not None and not (key == "units" and value == "auto")
    }
    lo, hi = options.get("min_range_m"), options.get("max_range_m")
    if isinstance(lo, int | float) and isinstance(hi, int | float) and lo >= hi:
        msg = f"{name('min_range_m')} {lo:g} must be below {name('max_range_m')} {hi:g}."
        raise ValueError(msg)
    kind = scan_kind(path)
    if kind == "range image":
        cloud_only = [option for option in CLOUD_OPTIONS if option in given]
        if cloud_only:
            shown = {option: name(option) for option in cloud_only}
            raise ValueError(cloud_only_message(cloud_only, shown, "range images (.npz)"))
        return
    if "max_range_m" in given:
        msg = (
            f"{name('max_range_m')} applies to range images; crop point clouds with "
            f"{name('max_height_m')}."
        )
        raise ValueError(msg)
    if kind != "bag" and given & {"topic", "time_s"}:
        msg = (
            f"{name('topic')}/{name('time_s')} apply to ROS bags ({', '.join(BAG_SUFFIXES)}, a "
            "folder) only."
        )
        raise ValueError(msg)
    if {"index", "time_s"} <= given:
        msg = f"give {name('index')} or {name('time_s')}, not both."
        raise ValueError(msg)
    if "index" in given and kind != "bag" and Path(path).suffix.lower() != ".e57":
        msg = f"{name('index')} applies to ROS bags and E57 files only."
        raise ValueError(msg)
    if "units" in given and Path(path).suffix.lower() not in (".las", ".laz"):
        msg = f"{name('units')} applies to LAS/LAZ files only."
        raise ValueError(msg)
    axis = options.get("rotation_axis")
    if axis is not None:
        try:
            axis_vector(axis)  # type: ignore[arg-type]
        except ValueError as exc:
            text = str(exc).removeprefix("rotation_axis ")  # "rotation_axis must be ..."
            raise ValueError(f"{name('rotation_axis')} {text}") from None


def read(
    path: str | os.PathLike[str],
    *,
    min_range_m: float | None = None,
    max_range_m: float | None = None,
    max_height_m: float | None = None,
    transform: str | os.PathLike[str] | ArrayLike | None = None,
    frame: Frame | None = None,
    rotation_axis: str | ArrayLike | None = None,
    resolution_rad: tuple[float, float] | None = None,
    origin_m: ArrayLike | None = None,
    topic: str | None = None,
    index: int | None = None,
    time_s: float | None = None,
    units: str | None = None,
    progress: Callable[[int, int, str], None] | None = None,
) -> RangeScan | PointCloud:
    """Read any supported scan file: a range image, a point cloud or a ROS bag.

    Parameters
    ----------
    path : path-like
        ``.npz`` range image (:func:`~fuzzyterrain.scan.npz.read_scan`), or a point cloud or bag
        (:func:`~fuzzyterrain.scan.readers.read_point_cloud`: ``.pcd .ply .las .laz .e57 .xyz
        .txt .csv .asc .npy``, ``.bag .mcap .db3`` or a ROS 2 bag folder).
    min_range_m : float, optional
        Drop returns closer than this to the scanner (range images: default the file's limit).
    max_range_m : float, optional
        Range images only: drop returns farther than this (default the file's limit).
    max_height_m : float, optional
        Drop points higher than this above the map origin (ceilings, canopies), metres.
    transform, frame, rotation_axis, resolution_rad, origin_m, topic, index, time_s, units
        Point clouds and bags only; see :func:`~fuzzyterrain.scan.readers.read_point_cloud`
        (``frame`` default ``"rep103"`` for bags, ``"paper"`` otherwise). ``topic`` and
        ``time_s`` apply to bags, ``index`` to bags and E57 files, ``units`` to LAS/LAZ files.
    progress : callable ``(done, total, label)``, optional
        Progress callback while a bag or a LAS/LAZ file is read.

    Returns
    -------
    RangeScan or PointCloud
        A range image for ``.npz``, else a point cloud in the map frame.

    Raises
    ------
    ValueError
        If an option does not apply to the kind of file (checked before the file is opened, see
        :func:`check_read_options`) or has a bad value.
    FileNotFoundError
        If ``path`` does not exist.
    ScanFormatError
        If the file is malformed.
    """
    cloud_options = {
        "transform": transform,
        "frame": frame,
        "rotation_axis": rotation_axis,
        "resolution_rad": resolution_rad,
        "origin_m": origin_m,
        "topic": topic,
        "index": index,
        "time_s": time_s,
        "units": units,
    }
    check_read_options(
        path,
        {
            **cloud_options,
            "min_range_m": min_range_m,
            "max_range_m": max_range_m,
            "max_height_m": max_height_m,
        },
    )
    if scan_kind(path) != "range image":
        from fuzzyterrain.scan.readers import read_point_cloud

        return read_point_cloud(
            path,
            transform=transform,
            frame=frame,
            rotation_axis=rotation_axis,
            resolution_rad=resolution_rad,
            origin_m=origin_m,
            topic=topic,
            index=index,
            time_s=time_s,
            min_range_m=min_range_m,
            max_height_m=max_height_m,
            units=units,
            progress=progress,
        )
    from fuzzyterrain.scan.npz import read_scan
    from fuzzyterrain.scan.range_scan import drop_above

    scan = read_scan(path, min_range_m=min_range_m, max_range_m=max_range_m)
    return scan if max_height_m is None else drop_above(scan, max_height_m)
