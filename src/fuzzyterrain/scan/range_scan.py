"""Range images of a 2D rangefinder pitched about its optical centre.

Frame (the paper's): X right, Y forward, Z up, origin at the optical centre. A beam at in-plane
angle ``phi`` (0 = forward, + toward +X) on the scan plane pitched by ``psi`` (+ = up) points along

    d = (sin phi, cos phi cos psi, cos phi sin psi).

Range images are stored with one row per pitch line (``psi``) and one column per in-plane beam
(``phi``); no return is NaN.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import real, rectangle
from fuzzyterrain.errors import ScanFormatError

__all__ = [
    "DEFAULT_MAX_RANGE_M",
    "DEFAULT_MIN_RANGE_M",
    "MAX_RANGE_LIMIT_M",
    "RangeScan",
    "beam_points",
    "checked_scan",
    "drop_above",
    "points_in_box",
]

DEFAULT_MIN_RANGE_M = 0.1
"""Returns closer than this are no-returns (Hokuyo UTM-30LX minimum range)."""
DEFAULT_MAX_RANGE_M = 30.0
"""Returns farther than this are no-returns (Hokuyo UTM-30LX maximum range)."""
MAX_RANGE_LIMIT_M = 1e6
"""Largest ``max_range_m`` accepted (every valid range then fits float32 with room to square)."""


def _angles(name: str, values: ArrayLike, source: str) -> NDArray[np.float64]:
    arr = np.asarray(values)
    if arr.ndim != 1 or arr.size < 1:
        msg = (
            f"{source}: {name} must be a 1-D array with at least one angle, got shape {arr.shape}."
        )
        raise ScanFormatError(msg)
    if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        msg = f"{source}: {name} must be a real floating-point array, got dtype {arr.dtype}."
        raise ScanFormatError(msg)
    out = np.array(arr, dtype=np.float64)
    if not np.all(np.isfinite(out)):
        msg = f"{source}: {name} must be finite, got {int(np.sum(~np.isfinite(out)))} non-finite."
        raise ScanFormatError(msg)
    if out.size > 1:
        step = np.diff(out)
        if not (np.all(step > 0) or np.all(step < 0)):
            msg = f"{source}: {name} must be strictly monotonic (increasing or decreasing)."
            raise ScanFormatError(msg)
    if np.any(np.abs(out) > 2 * math.pi + 1e-9):
        msg = (
            f"{source}: {name} must be in radians (|angle| <= 2 pi), got max {np.abs(out).max():g}."
        )
        raise ScanFormatError(msg)
    if abs(out[-1] - out[0]) > 2 * math.pi + 1e-9:
        msg = f"{source}: {name} must span at most 2 pi, got {abs(out[-1] - out[0]):g} rad."
        raise ScanFormatError(msg)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, slots=True, eq=False)
class RangeScan:
    """One 3D scan as a range image.

    Parameters
    ----------
    range_m : (n_psi, n_phi) array_like of float
        Ranges in metres; NaN, zero, negative, infinite values and values outside
        ``[min_range_m, max_range_m]`` are no-returns (stored as NaN).
    phi_rad : (n_phi,) array_like of float
        In-plane beam angles, strictly monotonic, radians (0 = forward, + toward +X).
    psi_rad : (n_psi,) array_like of float
        Pitch angle of each scan line, strictly monotonic, radians (+ = up).
    sensor_height_m : float, optional
        Height of the optical centre above the ground under it (NaN = unknown). Metadata only.
    min_range_m, max_range_m : float
        Valid range interval, ``0 <= min_range_m < max_range_m <= MAX_RANGE_LIMIT_M``; returns
        outside it become no-returns.
    source : str
        Where the scan came from, used in error messages.
    """

    range_m: NDArray[np.float32]
    phi_rad: NDArray[np.float64]
    psi_rad: NDArray[np.float64]
    sensor_height_m: float = math.nan
    min_range_m: float = DEFAULT_MIN_RANGE_M
    max_range_m: float = DEFAULT_MAX_RANGE_M
    source: str = field(default="<array>")
    _trig: tuple[NDArray[np.float64], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        src = self.source
        if not isinstance(src, str):
            msg = f"source must be a str (where the scan came from), got {type(src).__name__}."
            raise TypeError(msg)
        phi = _angles("phi_rad", self.phi_rad, src)
        psi = _angles("psi_rad", self.psi_rad, src)
        raw = np.asarray(self.range_m)
        if raw.ndim != 2:
            msg = f"{src}: range_m must be 2-D (n_psi, n_phi), got shape {raw.shape}."
            raise ScanFormatError(msg)
        if raw.shape != (psi.size, phi.size):
            msg = (
                f"{src}: range_m must have shape (n_psi, n_phi) = ({psi.size}, {phi.size}), "
                f"got {raw.shape}."
            )
            raise ScanFormatError(msg)
        if not np.issubdtype(raw.dtype, np.floating):
            msg = f"{src}: range_m must be floating point (NaN = no return), got dtype {raw.dtype}."
            raise ScanFormatError(msg)
        lo = real("min_range_m", self.min_range_m, lo=0.0)
        hi = real("max_range_m", self.max_range_m, lo=0.0, hi=MAX_RANGE_LIMIT_M)
        if not lo < hi:
            msg = f"{src}: need 0 <= min_range_m < max_range_m (finite), got {lo!r}, {hi!r}."
            raise ScanFormatError(msg)
        with np.errstate(invalid="ignore"):  # masked in the file's dtype: no float32 overflow
            valid = (raw >= lo) & (raw <= hi) & (raw > 0)
        rng = np.where(valid, raw, np.nan).astype(np.float32)
        rng.setflags(write=False)
        height = self.sensor_height_m
        if isinstance(height, np.ndarray) and height.ndim == 0:  # as read from an .npz
            height = height[()]
        if isinstance(height, float | np.floating) and np.isnan(height):  # NaN: unknown
            height = math.nan
        else:
            try:
                height = real("sensor_height_m", height)
            except TypeError as exc:
                raise TypeError(f"{src}: {str(exc).rstrip('.')}; NaN means unknown.") from None
            except ValueError as exc:
                msg = f"{src}: {str(exc).rstrip('.')}; NaN means unknown."
                raise ScanFormatError(msg) from None
        object.__setattr__(self, "range_m", rng)
        object.__setattr__(self, "phi_rad", phi)
        object.__setattr__(self, "psi_rad", psi)
        object.__setattr__(self, "sensor_height_m", height)
        object.__setattr__(self, "min_range_m", lo)
        object.__setattr__(self, "max_range_m", hi)
        # sin/cos tables so beam coordinates cost a few gathers (sin phi, cos phi, sin psi, cos psi)
        object.__setattr__(self, "_trig", (np.sin(phi), np.cos(phi), np.sin(psi), np.cos(psi)))

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_psi, n_phi)``."""
        return (self.psi_rad.size, self.phi_rad.size)

    @property
    def n_returns(self) -> int:
        """Number of beams with a valid return."""
        return int(np.count_nonzero(~np.isnan(self.range_m)))

    def points(self) -> NDArray[np.float64]:
        """Cartesian coordinates of every valid return.

        Returns
        -------
        (n, 3) float64
            Points in metres, rows in range-image (row-major) order.
        """
        rows, cols = np.divmod(np.flatnonzero(~np.isnan(self.range_m)), self.shape[1])
        return _beam_points(self, rows, cols)


def checked_scan(value: object, name: str = "scan") -> RangeScan:
    """``value`` if it is a :class:`RangeScan`, else ``TypeError`` naming ``name``."""
    if not isinstance(value, RangeScan):
        msg = f"{name} must be a RangeScan, got {type(value).__name__}."
        raise TypeError(msg)
    return value


def drop_above(scan: RangeScan, max_height_m: float) -> RangeScan:
    """A copy of ``scan`` whose returns higher than ``max_height_m`` (z, metres) are no-returns.

    Removes ceilings, canopies and overhangs before mapping (z is measured from the optical centre).
    """
    max_height_m = real("max_height_m", max_height_m)
    _, cos_phi, sin_psi, _ = checked_scan(scan)._trig
    z = scan.range_m * (cos_phi[None, :] * sin_psi[:, None])
    rng = np.where(z > max_height_m, np.float32(np.nan), scan.range_m)
    return dataclasses.replace(scan, range_m=rng)


def points_in_box(
    scan: RangeScan, bounds_m: tuple[float, float, float, float]
) -> NDArray[np.float64]:
    """Cartesian coordinates of every valid return whose XY lies in a rectangle.

    The coordinates of :func:`beam_points` (float64), tested in float64: a point that the universe
    was drawn through (bounds from the points' extent) is inside. (Vectorised in float32, the
    coordinates carried up to ``2e-7 · range`` of rounding, and such a point could fall outside.)

    Parameters
    ----------
    scan : RangeScan
    bounds_m : (x_min, x_max, y_min, y_max)
        Closed rectangle in metres.

    Returns
    -------
    (n, 3) float64
        Points in range-image (row-major) order.

    Raises
    ------
    TypeError
        If ``scan`` is not a :class:`RangeScan` or ``bounds_m`` not a sequence of 4 numbers.
    ValueError
        If a bound is not finite or ``x_min > x_max`` or ``y_min > y_max``.
    """
    checked_scan(scan)
    x0, x1, y0, y1 = rectangle("bounds_m", bounds_m, closed=True)
    sin_phi, cos_phi, sin_psi, cos_psi = scan._trig
    r = scan.range_m
    x = r * sin_phi
    rc = r * cos_phi
    y = rc * cos_psi[:, None]
    inside = x >= x0
    inside &= x <= x1
    inside &= y >= y0
    inside &= y <= y1  # NaN (no return) compares false
    out = np.empty((3, int(np.count_nonzero(inside))), dtype=np.float64)
    out[0] = x[inside]
    out[1] = y[inside]
    out[2] = rc[inside] * sin_psi[np.nonzero(inside)[0]]
    return out.T  # (n, 3) view with contiguous columns (fast per-coordinate passes)


def beam_points(
    scan: RangeScan, rows: NDArray[np.intp], cols: NDArray[np.intp]
) -> NDArray[np.float64]:
    """Cartesian coordinates of the beams at ``(rows[i], cols[i])`` only.

    Parameters
    ----------
    scan : RangeScan
    rows, cols : (n,) int arrays
        Range-image indices (row = pitch line, column = in-plane beam).

    Returns
    -------
    (n, 3) float64
        ``range * (sin phi, cos phi cos psi, cos phi sin psi)``; NaN rows for no-returns.
    """
    rows, cols = _indices(checked_scan(scan), rows, cols)
    return _beam_points(scan, rows, cols)


def _beam_points(
    scan: RangeScan, rows: NDArray[np.intp], cols: NDArray[np.intp]
) -> NDArray[np.float64]:
    """:func:`beam_points` for indices valid by construction (the sub-sampling's own; 60 µs of
    index checks saved on 37,000 beams)."""
    sin_phi, cos_phi, sin_psi, cos_psi = scan._trig
    r = scan.range_m[rows, cols].astype(np.float64)
    rc = r * cos_phi[cols]
    out = np.empty((3, r.size), dtype=np.float64)
    np.multiply(r, sin_phi[cols], out=out[0])
    np.multiply(rc, cos_psi[rows], out=out[1])
    np.multiply(rc, sin_psi[rows], out=out[2])
    return out.T  # (n, 3) view with contiguous columns


def _indices(
    scan: RangeScan, rows: ArrayLike, cols: ArrayLike
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    r, c = np.asarray(rows), np.asarray(cols)
    got = f"got {r.dtype} {r.shape} and {c.dtype} {c.shape}"
    if r.shape != c.shape or r.ndim != 1:
        raise ValueError(f"rows and cols must be 1-D arrays of one length, {got}.")
    if r.size and (r.dtype.kind not in "iu" or c.dtype.kind not in "iu"):  # [] is float64
        raise TypeError(f"rows and cols must be integer arrays, {got}.")
    n_psi, n_phi = scan.shape
    if r.size and not (r.min() >= 0 and r.max() < n_psi and c.min() >= 0 and c.max() < n_phi):
        msg = (
            f"rows must be in [0, {n_psi}) and cols in [0, {n_phi}) (the range image's shape), "
            f"got rows {r.min()}...{r.max()}, cols {c.min()}...{c.max()}."
        )
        raise ValueError(msg)
    return r.astype(np.intp, copy=False), c.astype(np.intp, copy=False)
