"""Point clouds of one scan, in the map frame, with the scanner's pose.

The map frame is the paper's: X right, Y forward, Z up. A :class:`PointCloud` also carries where
the scanner was (``origin_m``) and the axis of its extra rotation (``rotation_axis``), both in that
frame, which is what spherical sub-sampling of point clouds needs
(:func:`fuzzyterrain.subsample.cloud.spherical_subsample_cloud`).

Organized clouds (a range image written as points: a PCD with HEIGHT > 1, an E57 with row and column
indices, a ROS ``PointCloud2`` with height > 1) keep their ``grid_shape`` and every row, including
the no-returns, which are NaN rows; unorganized clouds keep only finite points.
"""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, dataclass, field, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import crs_text, real
from fuzzyterrain._limits import MAX_COORDINATE_M
from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan._cloud_fields import (
    RESOLUTION_RAD,
    checked_grid_shape,
    checked_resolution,
    checked_vector3,
)
from fuzzyterrain.scan.header import MessageHeader
from fuzzyterrain.scan.pose import validate_transform

__all__ = ["MAX_COORDINATE_M", "RESOLUTION_RAD", "CloudPose", "PointCloud", "checked_cloud"]


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class CloudPose:
    """How a reader moved a cloud from its file's coordinates to the map frame.

    Parameters
    ----------
    map_from_input : (4, 4) array_like of float
        Rigid transform from the file's coordinates to the cloud's (checked by
        :func:`~fuzzyterrain.scan.pose.validate_transform`).
    convention : {"paper", "rep103"}
        Convention of the robot frame (``--frame``).
    transformed : bool
        True when a transform (``--transform``) set the origin, False when the points were moved
        to the scanner origin.
    """

    map_from_input: NDArray[np.float64]
    convention: Literal["paper", "rep103"] = "paper"
    transformed: bool = False

    def __post_init__(self) -> None:
        matrix = validate_transform(self.map_from_input, source="map_from_input")
        object.__setattr__(self, "map_from_input", matrix)


@dataclass(frozen=True, slots=True, eq=False)
class PointCloud:
    """One scan as 3D points in the map frame.

    Parameters
    ----------
    xyz_m : (n, 3) array_like of float
        Points in metres in the map frame (X right, Y forward, Z up). A row with any non-finite
        coordinate, or one beyond ``MAX_COORDINATE_M``, is a no-return: it becomes an all-NaN row
        in an organized cloud and is dropped from an unorganized one.
    grid_shape : (rows, cols) or None
        Shape of an organized cloud, ``rows * cols == n``, rows stored row-major; None when
        unorganized.
    origin_m : (3,) array_like of float
        Scanner origin (optical centre) in the map frame, metres, finite; its distance from the
        points is checked where it is used (:func:`fuzzyterrain.scan.origin.check_origin`).
    rotation_axis : (3,) array_like of float
        Axis of the scanner's extra rotation in the map frame (normalised here): X for a pitching
        2D scanner, Z for a spinning lidar or a yawing 2D scanner.
    resolution_rad : (float, float) or None
        Raw angular resolutions ``(along the 2D scan, of the extra rotation)`` in radians; None to
        let sub-sampling infer them.
    source : str
        Where the cloud came from, used in messages.
    pose : CloudPose or None
        How the reader moved the points from the file's coordinates (None: not recorded).
    header : MessageHeader or None
        The header of the ROS message the cloud was read from (a bag; None otherwise), as it was:
        its ``frame_id`` names the frame of the message's points, which a transform moves out of
        (``pose`` says how).
    crs : str or None
        The coordinate reference system the file declares for its coordinates (a LAS/LAZ WKT or
        ``"EPSG:<code>"``), while the points are in them (:meth:`transformed` drops it); None:
        none declared.

    Raises
    ------
    ScanFormatError
        If a value has the wrong shape or type, or the cloud holds no finite point.
    """

    xyz_m: NDArray[np.float64]
    _: KW_ONLY
    grid_shape: tuple[int, int] | None = None
    origin_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    rotation_axis: NDArray[np.float64] = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    resolution_rad: tuple[float, float] | None = None
    source: str = "<array>"
    pose: CloudPose | None = None
    header: MessageHeader | None = None
    crs: str | None = None

    def __post_init__(self) -> None:
        src = str(self.source)
        raw = np.asarray(self.xyz_m)
        if raw.ndim != 2 or raw.shape[1] != 3:
            msg = f"{src}: xyz_m must have shape (n, 3), got {raw.shape}."
            raise ScanFormatError(msg)
        if raw.dtype.kind not in "fiu":
            msg = f"{src}: xyz_m must be real numbers, got dtype {raw.dtype}."
            raise ScanFormatError(msg)
        with np.errstate(invalid="ignore"):  # float32 signalling NaNs from damaged files
            xyz = np.array(raw, dtype=np.float64)
        shape = checked_grid_shape(self.grid_shape, xyz.shape[0], src)
        bad = ~np.all(np.abs(xyz) <= MAX_COORDINATE_M, axis=1)  # NaN compares False
        if shape is None:
            xyz = xyz[~bad]
        else:
            xyz[bad] = np.nan
        if not xyz.size or bad.all():
            msg = f"{src}: expected at least one finite point, got none of {raw.shape[0]}."
            raise ScanFormatError(msg)
        axis = checked_vector3("rotation_axis", self.rotation_axis, src)
        norm = math.hypot(*axis.tolist())  # no overflow for finite components
        if norm < 1e-9:
            msg = f"{src}: rotation_axis must be a non-zero vector, got {axis.tolist()}."
            raise ScanFormatError(msg)
        axis /= norm
        origin = checked_vector3("origin_m", self.origin_m, src)  # its distance: scan.origin
        for arr in (xyz, origin, axis):
            arr.setflags(write=False)
        object.__setattr__(self, "xyz_m", xyz)
        object.__setattr__(self, "grid_shape", shape)
        object.__setattr__(self, "origin_m", origin)
        object.__setattr__(self, "rotation_axis", axis)
        object.__setattr__(self, "resolution_rad", checked_resolution(self.resolution_rad, src))
        object.__setattr__(self, "source", src)
        if self.pose is not None and not isinstance(self.pose, CloudPose):
            msg = f"{src}: pose must be a CloudPose or None, got {type(self.pose).__name__}."
            raise TypeError(msg)
        if self.header is not None and not isinstance(self.header, MessageHeader):
            msg = f"{src}: header must be a MessageHeader or None, got {self.header!r}."
            raise TypeError(msg)
        try:
            crs_text(self.crs)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{src}: {exc}") from None

    @property
    def n_points(self) -> int:
        """Number of rows of ``xyz_m`` (no-returns of an organized cloud included)."""
        return int(self.xyz_m.shape[0])

    @property
    def layout(self) -> str:
        """``"unorganized"`` or ``"organized ROWS x COLS"`` (for messages)."""
        shape = self.grid_shape
        return "unorganized" if shape is None else f"organized {shape[0]} x {shape[1]}"

    @property
    def valid(self) -> NDArray[np.bool_]:
        """``(n,)`` bool: True where a row is a finite point."""
        return np.asarray(~np.isnan(self.xyz_m[:, 0]))

    @property
    def n_valid(self) -> int:
        """Number of finite points."""
        return int(np.count_nonzero(self.valid))

    def points(self) -> NDArray[np.float64]:
        """Finite points, in row order.

        Returns
        -------
        (n_valid, 3) float64
            Map-frame coordinates in metres.
        """
        return np.array(self.xyz_m[self.valid])

    def ranges_m(self) -> NDArray[np.float64]:
        """``(n,)`` float64 distance of every row from the scanner origin (NaN for no-returns)."""
        return np.asarray(np.linalg.norm(self.xyz_m - self.origin_m, axis=1))

    def transformed(self, matrix: ArrayLike) -> PointCloud:
        """The same scan in another frame.

        Parameters
        ----------
        matrix : (4, 4) array_like of float
            Rigid transform ``p_new = R p + t`` from this cloud's frame to the new one (see
            :func:`fuzzyterrain.scan.pose.validate_transform`).

        Returns
        -------
        PointCloud
            Points and origin moved by ``R, t``, rotation axis turned by ``R``; a ``pose`` gets
            ``R, t`` composed into its ``map_from_input`` and counts as ``transformed``; ``crs``
            dropped unless ``matrix`` is the identity.
        """
        m = validate_transform(matrix, source=self.source)
        rot, trans = m[:3, :3], m[:3, 3]
        pose = self.pose
        if pose is not None:
            pose = replace(pose, map_from_input=m @ pose.map_from_input, transformed=True)
        moved = not np.array_equal(m, np.eye(4))  # the file's CRS no longer holds
        return replace(
            self,
            crs=None if moved else self.crs,
            xyz_m=self.xyz_m @ rot.T + trans,
            origin_m=rot @ self.origin_m + trans,
            rotation_axis=rot @ self.rotation_axis,
            pose=pose,
        )

    def filtered(
        self, *, min_range_m: float | None = None, max_height_m: float | None = None
    ) -> PointCloud:
        """Drop robot self-hits and points above a height.

        Parameters
        ----------
        min_range_m : float, optional
            Points closer than this to the scanner origin are removed.
        max_height_m : float, optional
            Points whose map-frame Z is above this are removed (ceilings, canopies, overhangs).

        Returns
        -------
        PointCloud
            Removed points become NaN rows in an organized cloud, so rows and columns are kept.

        Raises
        ------
        TypeError
            If a limit is not a real number.
        ValueError
            If a limit is not finite (or ``min_range_m`` is negative).
        ScanFormatError
            If no point is left.
        """
        keep = self.valid.copy()
        if min_range_m is not None:
            lo = real("min_range_m", min_range_m, lo=0.0)
            with np.errstate(invalid="ignore"):
                keep &= self.ranges_m() >= lo
        if max_height_m is not None:
            hi = real("max_height_m", max_height_m)
            with np.errstate(invalid="ignore"):
                keep &= self.xyz_m[:, 2] <= hi
        if not keep.any():
            msg = (
                f"{self.source}: expected points left after the filters (min_range_m="
                f"{min_range_m}, max_height_m={max_height_m}), got none of {self.n_valid}."
            )
            raise ScanFormatError(msg)
        xyz = np.array(self.xyz_m)
        xyz[~keep] = np.nan
        return replace(self, xyz_m=xyz)


def checked_cloud(value: object, name: str = "cloud") -> PointCloud:
    """``value`` if it is a :class:`PointCloud`, else ``TypeError`` naming ``name`` (an array of
    points is wrapped as ``PointCloud(xyz_m, origin_m=...)``)."""
    if not isinstance(value, PointCloud):
        hint = (
            ": wrap the points as PointCloud(xyz_m, origin_m=...)"
            if isinstance(value, np.ndarray)
            else ""
        )
        msg = f"{name} must be a PointCloud, got {type(value).__name__}{hint}."
        raise TypeError(msg)
    return value
