"""Spherical sub-sampling of a range image (paper section 2.1, eq. 1).

The pitch axis (±X) is the pole of the sphere of measurement directions. A raw range image is then
a latitude (in-plane angle ``phi``) × longitude (pitch ``psi``) grid whose spacing across scan
lines shrinks as ``cos(phi)``, so the raw direction density grows as ``1 / cos(phi)`` toward the
sides. Spherical sub-sampling equalises it with the angular step

    Δθs = max(Δψ, Δφ) / p,    0 < p ≤ 1,

using bands of latitude Δθs wide; in the band at latitude λ the targets lie every ``Δθs / cos λ``
of longitude (one target per band at the pole) and each takes the nearest beam by index rounding.
Beams without return are dropped. Everything is done on indices: the cost is proportional to the
number of targets and Cartesian coordinates are computed for the selected beams only.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import real
from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.range_scan import RangeScan, _beam_points, checked_scan
from fuzzyterrain.subsample.result import Subsample

__all__ = ["angular_step_rad", "spherical_subsample", "spherical_targets"]


def _check_p(p: float) -> float:
    return real("p (equalisation factor)", p, lo=0.0, hi=1.0, lo_open=True)


def _mean_step(angles_rad: NDArray[np.float64]) -> float:
    if angles_rad.size < 2:
        return 0.0
    return abs(float(angles_rad[-1] - angles_rad[0])) / (angles_rad.size - 1)


def angular_step_rad(scan: RangeScan, p: float) -> float:
    """Equalised angular step ``Δθs = max(Δψ, Δφ) / p`` (eq. 1) of a scan, radians.

    ``Δφ`` and ``Δψ`` are the mean spacings of the scan's angles; a single line or single beam
    contributes a spacing of 0.
    """
    p = _check_p(p)
    checked_scan(scan)
    step = max(_mean_step(scan.phi_rad), _mean_step(scan.psi_rad)) / p
    if step <= 0:
        msg = f"{scan.source}: a scan of shape {scan.shape} has no angular resolution."
        raise ScanFormatError(msg)
    if not step <= 2 * math.pi:
        msg = f"p = {p:g} is too small for this scan: the angular step Δθs would exceed 360°."
        raise ValueError(msg)
    return step


def _nearest_index(
    angles_rad: NDArray[np.float64], targets_rad: NDArray[np.float64]
) -> NDArray[np.intp]:
    """Index of the beam nearest each target angle, by rounding the fractional index."""
    n = angles_rad.size
    if n == 1:
        return np.zeros(targets_rad.shape, dtype=np.intp)
    step = (angles_rad[-1] - angles_rad[0]) / (n - 1)
    if np.allclose(np.diff(angles_rad), step, rtol=1e-6, atol=0.0):
        frac = np.clip((targets_rad - angles_rad[0]) / step, 0.0, n - 1)  # uniform: O(1) each
    elif angles_rad[0] < angles_rad[-1]:
        frac = np.interp(targets_rad, angles_rad, np.arange(n, dtype=np.float64))
    else:
        frac = np.interp(targets_rad, angles_rad[::-1], np.arange(n - 1, -1, -1, dtype=np.float64))
    # exact ties (a target midway between two beams) go to the greater index, also after rounding
    nearest = np.floor(frac + (0.5 + 1e-9)).astype(np.intp)
    return np.asarray(np.minimum(nearest, n - 1), dtype=np.intp)


def spherical_targets(scan: RangeScan, p: float) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Range-image indices of the spherical sub-sampling targets (no-returns not yet removed).

    Parameters
    ----------
    scan : RangeScan
    p : float
        Equalisation factor in ``(0, 1]``.

    Returns
    -------
    rows, cols : (n,) intp
        Pitch line and in-plane beam of each target, sorted by column then row; all distinct.
    """
    step = angular_step_rad(scan, p)
    phi, psi = scan.phi_rad, scan.psi_rad
    phi_lo, phi_hi = sorted((float(phi[0]), float(phi[-1])))
    psi_lo, psi_hi = sorted((float(psi[0]), float(psi[-1])))
    # Latitude bands centred on phi = 0 (the forward direction), Δθs apart, inside the field.
    b0 = math.ceil(phi_lo / step - 1e-9)
    b1 = math.floor(phi_hi / step + 1e-9)
    band_phi = np.arange(b0, b1 + 1, dtype=np.float64) * step
    if band_phi.size == 0:
        band_phi = np.array([0.5 * (phi_lo + phi_hi)])
    cols_band = _nearest_index(phi, band_phi)
    # Longitude step in a band: Δθs / cos(latitude), with cos(latitude) = sqrt(1 - (d·a)^2) and
    # d·a = sin(phi) for the pitch axis a = X (valid behind the sensor too, |phi| > 90°).
    cos_lat = np.sqrt(np.maximum(0.0, 1.0 - np.sin(band_phi) ** 2))
    span = psi_hi - psi_lo
    with np.errstate(divide="ignore"):
        lon_step = np.where(cos_lat > 0, step / cos_lat, np.inf)
    counts = np.floor(span / lon_step + 1e-9).astype(np.intp) + 1
    # Targets centred in the pitch range: psi_lo + offset + t * lon_step, t = 0..count-1.
    offset = 0.5 * (span - (counts - 1) * np.where(np.isfinite(lon_step), lon_step, 0.0))
    band = np.repeat(np.arange(band_phi.size), counts)
    first = np.cumsum(counts) - counts
    t = np.arange(band.size) - first[band]
    lon = psi_lo + offset[band] + t * np.where(np.isfinite(lon_step), lon_step, 0.0)[band]
    rows = _nearest_index(psi, lon)
    cols = cols_band[band]
    return rows, cols


def spherical_subsample(scan: RangeScan, p: float) -> Subsample:
    """Spherical sub-sampling of a range image (eq. 1), index-only.

    Parameters
    ----------
    scan : RangeScan
        Range image of a 2D rangefinder pitched about X.
    p : float
        Equalisation factor in ``(0, 1]``; ``p = 1`` equalises the direction density with the
        coarsest raw resolution, smaller ``p`` keeps about ``p²`` as many beams.

    Returns
    -------
    Subsample
        ``method="spherical"``; ``index`` is the flat row-major index into ``scan.range_m``
        (``rows``/``cols`` give the pair), ``points_m`` the Cartesian points of the selected
        beams that have a return.
    """
    rows, cols = spherical_targets(checked_scan(scan), p)
    keep = ~np.isnan(scan.range_m[rows, cols])
    rows, cols = rows[keep], cols[keep]
    return Subsample(
        index=rows * scan.shape[1] + cols,
        source_shape=scan.shape,
        points_m=_beam_points(scan, rows, cols),  # indices of the scan's own shape
        method="spherical",
    )
