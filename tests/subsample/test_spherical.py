from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from scipy.spatial import cKDTree

from fuzzyterrain.scan import RangeScan
from fuzzyterrain.subsample.spherical import (
    angular_step_rad,
    spherical_subsample,
    spherical_targets,
)


def _in_universe(pts: np.ndarray) -> np.ndarray:
    return (np.abs(pts[:, 0]) <= 10) & (pts[:, 1] >= 0) & (pts[:, 1] <= 10)


def test_spherical__p1_equal_steps_keeps_every_beam_at_phi0_and_cos_phi_elsewhere() -> None:
    step = np.deg2rad(0.5)
    phi = np.arange(-170, 171) * step  # ±85°
    psi = np.arange(-90, 91) * step  # ±45°
    scan = RangeScan(
        range_m=np.full((psi.size, phi.size), 5.0, np.float32), phi_rad=phi, psi_rad=psi
    )
    sample = spherical_subsample(scan, 1.0)
    per_col = np.bincount(sample.cols, minlength=phi.size)
    assert per_col[170] == psi.size  # phi = 0: every beam
    np.testing.assert_allclose(per_col / psi.size, np.cos(phi), atol=2.5 / psi.size)
    assert sample.n_points == np.unique(sample.index).size


def test_spherical__counts_scale_with_p_squared(make_ground_scan: Callable[..., RangeScan]) -> None:
    scan = make_ground_scan(dphi_deg=0.25, dpsi_deg=0.25)
    n1 = spherical_targets(scan, 1.0)[0].size
    for p in (0.75, 0.5, 0.25):
        n = spherical_targets(scan, p)[0].size
        assert n / n1 == pytest.approx(p**2, rel=0.06)


def test_spherical__output_is_a_subset_without_no_returns(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    scan = make_ground_scan(dpsi_deg=1.0)
    sample = spherical_subsample(scan, 0.5)
    rows, cols = sample.rows, sample.cols
    assert np.all(np.isfinite(scan.range_m[rows, cols]))
    assert np.unique(sample.index).size == sample.n_points
    all_pts = scan.points()
    flat = np.flatnonzero(~np.isnan(scan.range_m))
    pos = np.searchsorted(flat, sample.index)
    np.testing.assert_array_equal(all_pts[pos], sample.points_m)
    targets = spherical_targets(scan, 0.5)[0].size
    assert sample.n_points < targets  # upward beams have no return and are dropped


def test_spherical__is_deterministic(make_ground_scan: Callable[..., RangeScan]) -> None:
    scan = make_ground_scan(dpsi_deg=1.0)
    a, b = spherical_subsample(scan, 0.3), spherical_subsample(scan, 0.3)
    np.testing.assert_array_equal(a.index, b.index)


def test_spherical__calibration_against_the_papers_table1(full_res_ground_scan: RangeScan) -> None:
    """Agreement with the paper's Table 1 counts on flat ground, within 10 %.

    A calibration against the paper, not a correctness check (the paper's scene is not ours):
    the exact checks are the oracle and hand-worked tests below.
    """
    scan = full_res_ground_scan
    raw = int(_in_universe(scan.points()).sum())
    assert 150_000 < raw < 210_000
    expected = {1.0: 0.62, 0.75: 0.35, 0.5: 0.155, 0.1: 0.006}  # paper: 115k, 65k, 29k, 1.2k / 187k
    for p, share in expected.items():
        n = int(_in_universe(spherical_subsample(scan, p).points_m).sum())
        assert n / raw == pytest.approx(share, rel=0.1), p


def test_spherical__rejects_bad_p(make_ground_scan: Callable[..., RangeScan]) -> None:
    scan = make_ground_scan(dpsi_deg=2.0)
    for p in (0.0, -0.5, 1.5, float("nan")):
        with pytest.raises(
            ValueError, match=r"p \(equalisation factor\) must be a finite number > 0 and <= 1"
        ):
            spherical_subsample(scan, p)
    with pytest.raises(TypeError, match=r"got 'half' \(str\)"):
        spherical_subsample(scan, "half")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="too small for this scan"):
        spherical_subsample(scan, 5e-324)
    assert spherical_subsample(scan, np.int64(1)).n_points > 0
    with pytest.raises(TypeError, match="RangeScan"):
        spherical_subsample(np.zeros((3, 3)), 0.5)  # type: ignore[arg-type]
    assert angular_step_rad(scan, 0.5) == pytest.approx(np.deg2rad(4.0))


_TIE = 1e-12
"""Squared chords closer than this are ties (a target midway between two beams, up to rounding)."""


def _directions(phi_rad: np.ndarray, psi_rad: np.ndarray) -> np.ndarray:
    """Unit directions ``(sin phi, cos phi cos psi, cos phi sin psi)``, shape ``(..., 3)``."""
    phi, psi = np.broadcast_arrays(phi_rad, psi_rad)
    return np.stack([np.sin(phi), np.cos(phi) * np.cos(psi), np.cos(phi) * np.sin(psi)], axis=-1)


def _eq1_targets(scan: RangeScan, p: float) -> np.ndarray:
    """``(n, 2)`` (latitude, longitude) of the targets of eq. 1, written out band by band.

    ``Δθs = max(Δψ, Δφ) / p``; bands at latitudes ``b Δθs`` (integer ``b``) inside the in-plane
    field; in a band, targets every ``Δθs / |cos λ|`` of pitch, centred in the pitch field (one
    in the middle at the pole). Ordered by band, then by pitch.
    """
    phi, psi = scan.phi_rad, scan.psi_rad
    step = max(abs(phi[-1] - phi[0]) / (phi.size - 1), abs(psi[-1] - psi[0]) / (psi.size - 1)) / p
    phi_lo, phi_hi = sorted((phi[0], phi[-1]))
    psi_lo, psi_hi = sorted((psi[0], psi[-1]))
    span = psi_hi - psi_lo
    out = []
    for b in range(math.ceil(phi_lo / step - 1e-9), math.floor(phi_hi / step + 1e-9) + 1):
        lat = b * step
        if abs(math.cos(lat)) < 1e-12:
            out.append((lat, psi_lo + span / 2))
            continue
        lon_step = step / abs(math.cos(lat))
        n = math.floor(span / lon_step + 1e-9) + 1
        first = psi_lo + (span - (n - 1) * lon_step) / 2
        out += [(lat, first + t * lon_step) for t in range(n)]
    return np.array(out)


def _assert_each_target_takes_a_nearest_beam(scan: RangeScan, p: float) -> int:
    """Brute force: the beam nearest each target direction on the sphere, among all beams.

    ``spherical_targets`` must choose exactly that beam (flat index), with two documented
    exceptions:

    * ties (two beams within ``_TIE`` in squared chord, e.g. a target midway between two lines):
      the chosen beam must be one of the nearest;
    * targets less than one in-plane step from a pole (|λ| > 90° − Δφ): there the beams of every
      pitch line lie close together, and index rounding takes the nearer column where the nearest
      beam may sit across the pole; these must be at most 0.1 % of the targets (2 here).

    Returns the number of targets not compared exactly (ties and near the poles).
    """
    lat_lon = _eq1_targets(scan, p)
    rows, cols = spherical_targets(scan, p)
    assert rows.size == lat_lon.shape[0]
    flat = rows * scan.shape[1] + cols
    assert np.unique(flat).size == flat.size
    targets = _directions(lat_lon[:, 0], lat_lon[:, 1])
    beams = _directions(scan.phi_rad[None, :], scan.psi_rad[:, None]).reshape(-1, 3)
    dist, nearest = cKDTree(beams).query(targets, k=2)  # chord: nearest = largest dot product
    dphi = abs(scan.phi_rad[1] - scan.phi_rad[0])
    near_pole = np.abs(np.pi / 2 - np.abs(lat_lon[:, 0])) < dphi
    assert np.count_nonzero(near_pole) <= 0.001 * flat.size
    tie = (dist[:, 1] ** 2 - dist[:, 0] ** 2 < _TIE) & ~near_pole
    exact = ~tie & ~near_pole
    np.testing.assert_array_equal(flat[exact], nearest[exact, 0])
    chosen = np.sum((targets - beams[flat]) ** 2, axis=1)
    assert np.all(chosen[tie] <= dist[tie, 0] ** 2 + _TIE)
    return int(np.count_nonzero(~exact))


def _unit_scan(phi_deg: np.ndarray, psi_deg: np.ndarray) -> RangeScan:
    return RangeScan(
        range_m=np.ones((psi_deg.size, phi_deg.size), np.float32),
        phi_rad=np.deg2rad(phi_deg),
        psi_rad=np.deg2rad(psi_deg),
    )


@pytest.mark.parametrize(
    ("dphi_deg", "dpsi_deg", "p"),
    [(0.7, 1.1, 0.6), (1.1, 0.7, 0.45), (1.0, 1.0, 1.0), (0.25, 0.278, 0.5)],
)
def test_spherical_targets__each_target_takes_the_nearest_beam_on_the_sphere(
    dphi_deg: float, dpsi_deg: float, p: float
) -> None:
    """Brute-force oracle over ±135° in plane (behind the sensor and both poles included).

    Fails if the nearest beam is found by ``floor`` instead of rounding, if the band spacing is
    off by 10 %, if the pitch step of a band is ``Δθs`` without ``1 / |cos λ|``, or if it uses the
    signed ``cos λ`` behind the sensor.
    """
    scan = _unit_scan(np.arange(-135.0, 135.0 + 1e-9, dphi_deg), np.arange(-90.0, 30.0, dpsi_deg))
    _assert_each_target_takes_a_nearest_beam(scan, p)


def test_spherical_targets__exact_band_spacing_worked_by_hand() -> None:
    """Δφ = Δψ = 0.5°, p = 0.5: Δθs = 1°, so bands fall on every second column (φ = whole degrees).

    Pitch field -90°..45° (135°, rows ``ψ = -90° + 0.5° r``):

    * φ = 0: targets every 1° from -90°: rows 0, 2, ..., 270 (136 targets);
    * φ = ±60° and, behind the sensor, ±120° (|cos| = 1/2): every 2°, 68 targets centred in the
      field, from -89.5°: rows 1, 5, ..., 269;
    * φ = ±90° (the poles): one target in the middle, ψ = -22.5°: row 135.

    Fails if the band spacing is scaled (× 0.9 gives other columns), if the pitch step of a band
    ignores ``1 / |cos λ|``, or if behind the sensor the signed ``cos λ`` is used.
    """
    scan = _unit_scan(np.arange(-135.0, 135.0 + 1e-9, 0.5), np.arange(-90.0, 45.0 + 1e-9, 0.5))
    assert scan.shape == (271, 541)
    rows, cols = spherical_targets(scan, 0.5)
    np.testing.assert_array_equal(np.unique(cols), np.arange(0, 541, 2))

    def band(phi_deg: float) -> np.ndarray:
        return rows[cols == round((phi_deg + 135.0) / 0.5)]

    np.testing.assert_array_equal(band(0.0), np.arange(0, 271, 2))
    for phi_deg in (-120.0, -60.0, 60.0, 120.0):
        np.testing.assert_array_equal(band(phi_deg), np.arange(1, 270, 4), err_msg=str(phi_deg))
    for phi_deg in (-90.0, 90.0):
        np.testing.assert_array_equal(band(phi_deg), [135], err_msg=str(phi_deg))


def test_spherical_targets__decreasing_and_nonuniform_angles_take_the_nearest_beams() -> None:
    """Every branch of the nearest-index search against the oracle: uniform and jittered pitch
    angles (interpolated index), each increasing and decreasing.

    Flipping both axes must select the same beams except at ties (which go to the greater index,
    so to the other of the two beams) and near the poles. Fails if the interpolated index of decreasing angles is
    read in increasing order, or if it is truncated instead of rounded.
    """
    phi = np.arange(-135.0, 135.0 + 1e-9, 0.7)
    psi = np.arange(-90.0, 30.0, 1.1)
    jittered = psi + np.random.default_rng(0).uniform(-0.3, 0.3, psi.size)  # stays monotonic
    for pitch in (psi, jittered):
        base, flipped = _unit_scan(phi, pitch), _unit_scan(phi[::-1], pitch[::-1])
        _assert_each_target_takes_a_nearest_beam(base, 0.6)
        inexact = _assert_each_target_takes_a_nearest_beam(flipped, 0.6)
        r0, c0 = spherical_targets(base, 0.6)
        r1, c1 = spherical_targets(flipped, 0.6)
        moved = (r0 != psi.size - 1 - r1) | (c0 != phi.size - 1 - c1)
        assert np.count_nonzero(moved) <= inexact
