"""Shared fixtures: synthetic range images with a known ground truth, and the independent
ground filter (CSF) of the ground checks."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from fuzzyterrain.scan import RangeScan


def ground_scan(
    *,
    dphi_deg: float = 0.25,
    dpsi_deg: float = 0.278,
    phi_deg: tuple[float, float] = (-135.0, 135.0),
    psi_deg: tuple[float, float] = (-90.0, 45.0),
    height_m: float = 1.0,
    slope: tuple[float, float] = (0.0, 0.0),
    noise_m: float = 0.0,
    seed: int = 0,
) -> RangeScan:
    """Range image of a pitching scanner over the plane z = -height + sx x + sy y (exact hits)."""
    phi = np.deg2rad(np.arange(phi_deg[0], phi_deg[1] + 1e-9, dphi_deg))
    psi = np.deg2rad(np.arange(psi_deg[0], psi_deg[1] + 1e-9, dpsi_deg))
    dx = np.broadcast_to(np.sin(phi)[None, :], (psi.size, phi.size))
    dy = np.cos(phi)[None, :] * np.cos(psi)[:, None]
    dz = np.cos(phi)[None, :] * np.sin(psi)[:, None]
    sx, sy = slope
    denom = dz - sx * dx - sy * dy  # ray o + t d hits z = -h + sx x + sy y at t = -h / denom
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(denom < -1e-12, -height_m / denom, np.nan)
    if noise_m:
        t = t + np.random.default_rng(seed).normal(0.0, noise_m, t.shape)
    return RangeScan(
        range_m=t.astype(np.float32), phi_rad=phi, psi_rad=psi, sensor_height_m=height_m
    )


@pytest.fixture
def make_ground_scan() -> Callable[..., RangeScan]:
    """Factory of synthetic ground scans (see :func:`ground_scan`)."""
    return ground_scan


@pytest.fixture(scope="session")
def full_res_ground_scan() -> RangeScan:
    """A full-resolution (486 × 1081 beams) noisy scan of flat ground 1 m below the sensor."""
    return ground_scan(noise_m=0.01)


def csf_ground_mask(points_m: np.ndarray) -> np.ndarray:
    """The returns that the cloth simulation filter (Zhang et al. 2016, the authors' library)
    classes as ground, ``(n,)`` bool, with its R wrapper's defaults (RCSF, lidR ``csf()``: cloth
    0.5 m, rigidness 1 for rugged terrain, class threshold 0.5 m, no slope post-processing).
    On one OpenMP thread: CSF's parallel loops classify a few hundred returns differently from
    one thread count to another (husky.pcd: 54,982 ground returns on one thread, 54,287 or
    another count on two), on one thread it is repeatable."""
    import CSF
    from threadpoolctl import threadpool_limits

    csf = CSF.CSF()
    csf.params.cloth_resolution, csf.params.rigidness = 0.5, 1
    csf.params.class_threshold, csf.params.bSloopSmooth = 0.5, False
    csf.setPointCloud(np.ascontiguousarray(points_m, dtype=np.float64))
    ground, other = CSF.VecInt(), CSF.VecInt()
    with threadpool_limits(1, user_api="openmp"):
        csf.do_filtering(ground, other, exportCloth=False)
    out = np.zeros(points_m.shape[0], dtype=bool)
    out[np.asarray(ground, dtype=np.intp)] = True
    return out


@pytest.fixture(scope="session")
def csf_ground() -> Callable[[np.ndarray], np.ndarray]:
    """The independent ground filter of the ground's-range checks (:func:`csf_ground_mask`)."""
    return csf_ground_mask
