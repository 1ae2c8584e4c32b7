"""The paper's 3D scanner: a Hokuyo UTM-30LX 2D rangefinder pitched about its optical centre.

Geometry (paper section 3.1 and the UTM-30LX data sheet):

* in-plane angles ``phi`` from -135 deg to 135 deg at 0.25 deg (1081 beams per line);
* pitch angles ``psi`` from ``psi_min_deg`` (default -90 deg) to ``psi_max_deg`` (default 45 deg)
  at ``dpsi_deg`` (default 0.278 deg, adjustable 0.067 deg to 4.24 deg): 486 lines by default;
* optical centre ``sensor_height_m`` (1.0 m) above the ground under it; ranges 0.1 m to 30 m,
  no return (NaN) beyond.

Range noise. The data sheet states an accuracy of +-30 mm up to 10 m and +-50 mm up to 30 m. We
read these bounds as 3 sigma of a zero-mean Gaussian: ``sigma = 10 mm`` for true ranges <= 10 m and
``sigma = 50/3 mm`` (16.7 mm) beyond, so that about 99.7 % of the simulated errors stay within
the stated bounds. Both are configurable; zero gives noise-free ranges.

Scan time. The paper gives 1.54 s at the coarsest step (4.24 deg, 32 lines over 135 deg),
12.43 s at 0.278 deg (486 lines) and 95.75 s at the finest (0.067 deg, 2015 lines). The full
135 deg scan time is interpolated piecewise linearly in the number of lines through these three
points (about 24 ms per extra line, one 25 ms rangefinder period, up to 486 lines; about 54.5 ms
per extra line beyond, i.e. two periods at the fine steps); a narrower pitch range takes the same
time per line, so ``scan_time_s = n_lines * T_full(dpsi) / n_full(dpsi)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import checked_field, integer, real, validate_fields
from fuzzyterrain._constraints import Real
from fuzzyterrain._limits import DEFAULT_DPSI_DEG, DPSI_MAX_DEG, DPSI_MIN_DEG

__all__ = [
    "DPSI_MAX_DEG",
    "DPSI_MIN_DEG",
    "PAPER_SCAN_TIMES_S",
    "ScannerConfig",
    "beam_directions",
    "n_angles",
    "scan_time_s",
]

FULL_PITCH_FOV_DEG = 135.0
"""Pitch field of view the paper's scan times refer to (degrees)."""

#: (dpsi_deg, full 135-degree scan time in s) as reported in the paper.
PAPER_SCAN_TIMES_S: tuple[tuple[float, float], ...] = ((4.24, 1.54), (0.278, 12.43), (0.067, 95.75))

_ANGLE_EPS = 1e-9


MAX_BEAMS = 20_000_000
"""Most beams a simulated scan may have (38x the full-resolution scan's 525,366; its float32
ranges and float64 directions then take about 0.6 GB)."""


def n_angles(lo_deg: float, hi_deg: float, step_deg: float) -> int:
    """Number of angles ``lo, lo + step, ...`` not exceeding ``hi`` (tolerant to rounding)."""
    return math.floor((hi_deg - lo_deg) / step_deg + _ANGLE_EPS) + 1


def scan_time_s(dpsi_deg: float, n_lines: int | None = None) -> float:
    """Scan time of the pitching scanner (see the module docstring for the model).

    Parameters
    ----------
    dpsi_deg : float
        Pitch step, in ``[DPSI_MIN_DEG, DPSI_MAX_DEG]``.
    n_lines : int, optional
        Lines actually scanned; default the full 135 deg field at ``dpsi_deg``.

    Returns
    -------
    float
        Seconds; reproduces the paper's 1.54 s, 12.43 s and 95.75 s for the full field.
    """
    dpsi_deg = real("dpsi_deg", dpsi_deg)
    if not DPSI_MIN_DEG - 1e-12 <= dpsi_deg <= DPSI_MAX_DEG + 1e-12:
        msg = f"dpsi_deg must be in [{DPSI_MIN_DEG}, {DPSI_MAX_DEG}] degrees, got {dpsi_deg!r}."
        raise ValueError(msg)
    anchors = sorted((n_angles(0.0, FULL_PITCH_FOV_DEG, d), t) for d, t in PAPER_SCAN_TIMES_S)
    n_full = n_angles(0.0, FULL_PITCH_FOV_DEG, dpsi_deg)
    t_full = float(np.interp(n_full, [a[0] for a in anchors], [a[1] for a in anchors]))
    lines = n_full if n_lines is None else integer("n_lines", n_lines, lo=1)  # was: NaN, 2.5 in
    return t_full * lines / n_full


@dataclass(frozen=True, slots=True, kw_only=True)
class ScannerConfig:
    """The pitching rangefinder (angles in degrees, lengths in metres).

    Parameters
    ----------
    dphi_deg, phi_min_deg, phi_max_deg : float
        In-plane step and field (default 0.25 deg over -135..135 deg).
    dpsi_deg, psi_min_deg, psi_max_deg : float
        Pitch step (0.067..4.24 deg, default 0.278) and pitch field (default -90..45 deg,
        within -90..90 deg).
    sensor_height_m : float
        Optical centre above the ground under it (default 1.0 m).
    min_range_m, max_range_m : float
        Valid ranges (default 0.1 m, 30 m); other returns are NaN.
    noise_sigma_near_m, noise_sigma_far_m : float
        Gaussian range noise sigma for true ranges up to / beyond ``noise_switch_range_m``
        (default 10 mm and 16.7 mm, from the data sheet's +-30 mm / +-50 mm read as 3 sigma).
        Both 0 gives noise-free ranges.
    noise_switch_range_m : float
        Range where the sigma changes (default 10 m).
    """

    dphi_deg: float = checked_field(0.25, Real(lo=0.0, lo_open=True, hi=10.0))
    phi_min_deg: float = checked_field(-135.0, Real(lo=-180.0, hi=180.0))
    phi_max_deg: float = checked_field(135.0, Real(lo=-180.0, hi=180.0))
    dpsi_deg: float = checked_field(
        DEFAULT_DPSI_DEG, Real(lo=DPSI_MIN_DEG - 1e-12, hi=DPSI_MAX_DEG + 1e-12)
    )
    psi_min_deg: float = checked_field(-90.0, Real(lo=-90.0, hi=90.0))
    psi_max_deg: float = checked_field(45.0, Real(lo=-90.0, hi=90.0))
    sensor_height_m: float = checked_field(1.0, Real(lo=0.0, lo_open=True))
    min_range_m: float = checked_field(0.1, Real(lo=0.0, lo_open=True))
    max_range_m: float = checked_field(30.0, Real(lo=0.0, lo_open=True))
    noise_sigma_near_m: float = checked_field(0.010, Real(lo=0.0, hi=1.0))
    noise_sigma_far_m: float = checked_field(0.050 / 3.0, Real(lo=0.0, hi=1.0))
    noise_switch_range_m: float = checked_field(10.0, Real(lo=0.0, lo_open=True))

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.phi_min_deg > self.phi_max_deg:
            msg = (
                "need -180 <= phi_min_deg <= phi_max_deg <= 180, got "
                f"{self.phi_min_deg!r}, {self.phi_max_deg!r}."
            )
            raise ValueError(msg)
        if self.psi_min_deg > self.psi_max_deg:
            msg = (
                "need -90 <= psi_min_deg <= psi_max_deg <= 90, got "
                f"{self.psi_min_deg!r}, {self.psi_max_deg!r}."
            )
            raise ValueError(msg)
        if not self.min_range_m < self.max_range_m:
            msg = (
                "need 0 < min_range_m < max_range_m, got "
                f"{self.min_range_m!r}, {self.max_range_m!r}."
            )
            raise ValueError(msg)
        beams = self.n_phi * self.n_psi
        if beams > MAX_BEAMS:  # was: accepted, then gigabytes allocated by simulate_scan
            msg = (
                f"the scan would have {beams:,} beams ({self.n_psi:,} lines of {self.n_phi:,}), "
                f"more than {MAX_BEAMS:,}: use a larger dphi_deg or dpsi_deg."
            )
            raise ValueError(msg)

    @property
    def n_phi(self) -> int:
        """Beams per line (1081 by default)."""
        return n_angles(self.phi_min_deg, self.phi_max_deg, self.dphi_deg)

    @property
    def n_psi(self) -> int:
        """Pitch lines (486 by default)."""
        return n_angles(self.psi_min_deg, self.psi_max_deg, self.dpsi_deg)

    @property
    def noise_free(self) -> bool:
        """Whether both noise sigmas are zero."""
        return self.noise_sigma_near_m == 0.0 and self.noise_sigma_far_m == 0.0

    def phi_rad(self) -> NDArray[np.float64]:
        """``(n_phi,)`` in-plane angles, increasing, radians."""
        k = np.arange(self.n_phi, dtype=np.float64)
        return np.deg2rad(self.phi_min_deg + k * self.dphi_deg)

    def psi_rad(self) -> NDArray[np.float64]:
        """``(n_psi,)`` pitch angles, increasing, radians."""
        k = np.arange(self.n_psi, dtype=np.float64)
        return np.deg2rad(self.psi_min_deg + k * self.dpsi_deg)

    def scan_time_s(self) -> float:
        """Time the scan takes (see :func:`scan_time_s`)."""
        return scan_time_s(self.dpsi_deg, self.n_psi)

    def range_sigma_m(self, range_m: ArrayLike) -> NDArray[np.float64]:
        """Range-noise sigma for true ranges ``range_m`` (any shape)."""
        r = np.asarray(range_m, dtype=np.float64)
        out: NDArray[np.float64] = np.where(
            r <= self.noise_switch_range_m, self.noise_sigma_near_m, self.noise_sigma_far_m
        )
        return out


def beam_directions(
    phi_rad: NDArray[np.float64], psi_rad: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Unit beam directions of a range image.

    Parameters
    ----------
    phi_rad : (n_phi,) float
    psi_rad : (n_psi,) float

    Returns
    -------
    (n_psi * n_phi, 3) float64
        ``(sin phi, cos phi cos psi, cos phi sin psi)`` in row-major (line, beam) order.
    """
    phi_rad, psi_rad = _angle_axis("phi_rad", phi_rad), _angle_axis("psi_rad", psi_rad)
    sp, cp = np.sin(phi_rad)[None, :], np.cos(phi_rad)[None, :]
    cs, ss = np.cos(psi_rad)[:, None], np.sin(psi_rad)[:, None]
    out = np.empty((psi_rad.size, phi_rad.size, 3), dtype=np.float64)
    out[..., 0] = sp
    out[..., 1] = cp * cs
    out[..., 2] = cp * ss
    return out.reshape(-1, 3)


def _angle_axis(name: str, values: ArrayLike) -> NDArray[np.float64]:
    arr = np.asarray(values)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be real numbers (angles, rad), got dtype {arr.dtype}.")
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array of angles (rad), got shape {arr.shape}.")
    if not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise ValueError(f"{name} must be finite, got {bad} of {arr.size} NaN or infinite.")
    return arr.astype(np.float64, copy=False)
