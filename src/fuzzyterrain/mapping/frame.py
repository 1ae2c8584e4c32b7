"""The frame a map lives in: axes, origin, the pose of the input and how the universe was chosen.

The map's axes are always the paper's (X right, Y forward, Z up; metres). What varies is the
origin: without a transform it is the scanner's optical centre; with one (``--transform``) it is
the origin of the robot frame the transform leads to, given in the ``convention`` ``"paper"`` or
``"rep103"`` (x forward, y left, z up; its axes are turned to the paper's, see
:mod:`fuzzyterrain.scan.pose`). :func:`frame_of` reads all this from a scan or point cloud.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import crs_text
from fuzzyterrain.scan.header import check_stamp_ns, tf2_frame_name

__all__ = ["AXES", "ORIGINS", "MapFrame", "frame_of", "moved_origin_m", "stamp_json"]

AXES = "X right, Y forward, Z up"
"""The map frame's axes (the paper's), whatever the input's convention was."""
ORIGINS = ("scanner", "transform", "input")
"""Where a map frame's origin is: the scanner's optical centre, the origin of the frame a transform
leads to, or the origin of the input's coordinates (a cloud given as an array)."""
_CONVENTIONS = ("paper", "rep103")
_RIGID_ATOL = 1e-6


def _array(name: str, value: ArrayLike, shape: tuple[int, ...]) -> NDArray[np.float64]:
    arr = np.asarray(value)
    if arr.shape != shape or arr.dtype.kind not in "fiu":
        msg = f"{name} must be a real {shape} array, got {arr.dtype} {arr.shape}."
        raise ValueError(msg)
    out = np.array(arr, dtype=np.float64)
    if not np.all(np.isfinite(out)):
        msg = f"{name} must be finite, got {out.tolist()}."
        raise ValueError(msg)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class MapFrame:
    """Where a map's coordinates come from (recorded in ``map.json`` version 2).

    Parameters
    ----------
    convention : {"paper", "rep103"}, default "paper"
        Convention of the frame the input was given in (of the robot frame with a transform).
    frame_id : str, default "map"
        Name of the map frame for ROS tools (the GridMap message's ``header.frame_id``).
    origin : {"scanner", "transform", "input"}, default "scanner"
        The origin is the scanner's optical centre, the origin of the frame the transform leads
        to, or the origin of the input's coordinates.
    scanner_origin_m : (3,) array_like, default 0
        The scanner's optical centre in the map frame, metres (0 when ``origin`` is
        ``"scanner"``).
    map_from_input : (4, 4) array_like, default identity
        Rigid transform from the input's coordinates (the file's) to the map's:
        ``p_map = M[:3, :3] @ p_input + M[:3, 3]`` (it includes the move to the scanner origin).
    universe : str, default "not recorded"
        How the universe (the partition's bounds) was chosen, in words.
    stamp_ns : int, optional
        When the input was measured, nanoseconds since the epoch (a bag message's
        ``header.stamp``; the GridMap message's stamp); None: not known.
    crs : str, optional
        The coordinate reference system of the map's coordinates: the one the input file
        declares (a LAS/LAZ WKT or ``"EPSG:<code>"``, unchecked) when the map is in the file's
        coordinates (``map_from_input`` the identity); None: none (a local frame).

    Raises
    ------
    TypeError
        If ``frame_id``, ``universe`` or ``crs`` is not a str, or ``stamp_ns`` not an int.
    ValueError
        For an unknown ``convention`` or ``origin``, an empty ``frame_id``, arrays of the wrong
        shape, non-finite values, a ``map_from_input`` that is not rigid or a scanner origin away
        from 0 when ``origin`` is ``"scanner"``, an empty ``crs``, or a ``crs`` with a
        ``map_from_input`` other than the identity.
    """

    convention: Literal["paper", "rep103"] = "paper"
    frame_id: str = "map"
    origin: Literal["scanner", "transform", "input"] = "scanner"
    scanner_origin_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    map_from_input: NDArray[np.float64] = field(default_factory=lambda: np.eye(4))
    universe: str = "not recorded"
    stamp_ns: int | None = None
    crs: str | None = None

    def __post_init__(self) -> None:
        if self.convention not in _CONVENTIONS:
            msg = f"convention must be one of {list(_CONVENTIONS)}, got {self.convention!r}."
            raise ValueError(msg)
        if self.origin not in ORIGINS:
            msg = f"origin must be one of {list(ORIGINS)}, got {self.origin!r}."
            raise ValueError(msg)
        for name in ("frame_id", "universe"):
            if not isinstance(getattr(self, name), str):
                msg = f"{name} must be a str, got {type(getattr(self, name)).__name__}."
                raise TypeError(msg)
        if not self.frame_id:
            msg = "frame_id must be a non-empty frame name (a str), got ''."
            raise ValueError(msg)
        origin = _array("scanner_origin_m", self.scanner_origin_m, (3,))
        matrix = _array("map_from_input", self.map_from_input, (4, 4))
        rot = matrix[:3, :3]
        rigid = np.allclose(rot.T @ rot, np.eye(3), rtol=0.0, atol=_RIGID_ATOL) and np.allclose(
            matrix[3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=0.0
        )
        if not rigid or np.linalg.det(rot) <= 0.0:
            msg = "map_from_input must be a rigid transform [[R, t], [0, 0, 0, 1]] (R a rotation)."
            raise ValueError(msg)
        if self.origin == "scanner" and np.any(origin != 0.0):
            msg = f"scanner_origin_m must be 0 when origin is 'scanner', got {origin.tolist()}."
            raise ValueError(msg)
        object.__setattr__(self, "scanner_origin_m", origin)
        object.__setattr__(self, "map_from_input", matrix)
        if self.stamp_ns is not None:
            object.__setattr__(self, "stamp_ns", check_stamp_ns(self.stamp_ns))
        if crs_text(self.crs) is not None and not np.array_equal(matrix, np.eye(4)):
            msg = "crs applies to a map in the input's coordinates: map_from_input must be 1."
            raise ValueError(msg)

    @property
    def description(self) -> str:
        """The frame in words (the ``frame`` string of ``map.json`` version 1 when the origin is
        the scanner)."""
        if self.origin == "scanner":
            return f"{AXES}; origin at the scanner's optical centre; metres"
        where = _xyz(self.scanner_origin_m)
        robot = "REP-103 (x forward, y left, z up) " if self.convention == "rep103" else ""
        if self.origin == "transform":
            origin = f"the origin of the {robot}frame of the transform"
        elif (at := moved_origin_m(self.map_from_input)) is not None:
            origin = f"the input's point X, Y, Z = {_xyz(at)} m"
        else:
            origin = "the origin of the input's coordinates"
        return f"{AXES}; origin at {origin} (the scanner at X, Y, Z = {where} m); metres"

    @property
    def scanner_origin_input_m(self) -> NDArray[np.float64]:
        """``(3,)`` the scanner's optical centre in the input's coordinates, metres."""
        rot, trans = self.map_from_input[:3, :3], self.map_from_input[:3, 3]
        return np.asarray(rot.T @ (self.scanner_origin_m - trans))

    def as_json(self) -> dict[str, Any]:
        """The frame as ``map.json``'s ``frame`` object (JSON values; the universe apart): what
        every output records; ``crs`` only when there is one)."""
        out = {
            "description": self.description,
            "axes": AXES,
            "convention": self.convention,
            "frame_id": self.frame_id,
            "origin": self.origin,
            "scanner_origin_m": self.scanner_origin_m.tolist(),
            "scanner_origin_input_m": self.scanner_origin_input_m.tolist(),
            "map_from_input": self.map_from_input.tolist(),
            "stamp": None if self.stamp_ns is None else stamp_json(self.stamp_ns),
        }
        return out if self.crs is None else {**out, "crs": self.crs}

    def same_as(self, other: object) -> bool:
        """Whether ``other`` is a :class:`MapFrame` with equal fields (arrays compared exactly)."""
        if not isinstance(other, MapFrame):
            return False
        return (
            (self.convention, self.frame_id, self.origin, self.universe, self.stamp_ns, self.crs)
            == (
                other.convention,
                other.frame_id,
                other.origin,
                other.universe,
                other.stamp_ns,
                other.crs,
            )
            and np.array_equal(self.scanner_origin_m, other.scanner_origin_m)
            and np.array_equal(self.map_from_input, other.map_from_input)
        )


def stamp_json(stamp_ns: int) -> dict[str, int]:
    """``{"sec": …, "nanosec": …}`` of a stamp (``builtin_interfaces/Time``): JSON integers
    every reader keeps exactly (nanoseconds since the epoch exceed 2**53)."""
    sec, nanosec = divmod(check_stamp_ns(stamp_ns), 10**9)
    return {"sec": sec, "nanosec": nanosec}


def moved_origin_m(map_from_input: ArrayLike) -> NDArray[np.float64] | None:
    """The input's point at the map's origin when the map frame moves it, else ``None``.

    Parameters
    ----------
    map_from_input : array_like, shape (4, 4)
        The rigid transform from the input's coordinates to the map frame.

    Returns
    -------
    ndarray, shape (3,), or None
        ``−Rᵀ t`` (input coordinates, metres) when the translation ``t`` is not zero: the reader
        moved the points by the scanner origin it was given (``--origin``, a PCD ``VIEWPOINT``).
    """
    matrix = _array("map_from_input", map_from_input, (4, 4))
    if not np.any(matrix[:3, 3] != 0.0):
        return None
    return np.asarray(-matrix[:3, :3].T @ matrix[:3, 3])


def _xyz(point: NDArray[np.float64]) -> str:
    return ", ".join(f"{v:g}" for v in point.tolist())


def frame_of(source: Any, *, universe: str) -> MapFrame:
    """The frame of a map built from ``source`` on a universe chosen as ``universe`` says.

    Parameters
    ----------
    source : RangeScan or PointCloud
        A :class:`~fuzzyterrain.scan.cloud.PointCloud` read by
        :func:`~fuzzyterrain.scan.readers.read_point_cloud` carries its ``pose``; a range image is
        in the scanner's frame, a cloud without a pose in its own coordinates.
    universe : str
        How the universe was chosen, in words.

    Returns
    -------
    MapFrame
        Its ``frame_id`` is ``"map"``, or the frame of the bag message the cloud came from when
        the map is that frame turned to the paper's axes (REP-103 read without a transform, the
        scanner at the frame's origin): a GridMap, which is written in REP-103 axes, is then in
        that frame exactly. Its ``stamp_ns`` is the message's stamp, its ``crs`` the file's
        when the map is in the file's coordinates.
    """
    pose = getattr(source, "pose", None)
    header = getattr(source, "header", None)
    stamp_ns = None if header is None else header.stamp_ns
    crs = getattr(source, "crs", None)
    if pose is None:  # a range image, or a cloud given as an array
        origin = np.asarray(getattr(source, "origin_m", np.zeros(3)))
        at_scanner = bool(np.all(origin == 0.0))
        return MapFrame(
            origin="scanner" if at_scanner else "input",
            scanner_origin_m=origin,
            universe=universe,
            stamp_ns=stamp_ns,
            crs=crs,
        )
    named = None
    if (
        header is not None
        and pose.convention == "rep103"
        and not pose.transformed
        and np.array_equal(pose.map_from_input[:3, 3], np.zeros(3))
    ):
        named = tf2_frame_name(header.frame_id)
    return MapFrame(
        convention=pose.convention,
        frame_id="map" if named is None else named,
        origin="transform" if pose.transformed else "scanner",
        scanner_origin_m=source.origin_m,
        map_from_input=pose.map_from_input,
        universe=universe,
        stamp_ns=stamp_ns,
        crs=crs if np.array_equal(pose.map_from_input, np.eye(4)) else None,
    )
