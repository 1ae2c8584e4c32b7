from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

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


def test_spherical__behind_the_sensor_uses_abs_cos(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    scan = make_ground_scan(dpsi_deg=0.25, psi_deg=(-45.0, 45.0))
    sample = spherical_subsample(scan, 1.0)
    phi = scan.phi_rad[sample.cols]
    front = np.count_nonzero(np.abs(np.abs(phi) - np.deg2rad(60)) < 0.01)
    back = np.count_nonzero(np.abs(np.abs(phi) - np.deg2rad(120)) < 0.01)
    assert front > 0 and back == pytest.approx(front, rel=0.1)  # cos 60° = |cos 120°|


def test_spherical__calibration_against_the_papers_table1(full_res_ground_scan: RangeScan) -> None:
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


def test_spherical__nonuniform_and_decreasing_angles(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    base = make_ground_scan(dpsi_deg=1.0)
    flipped = RangeScan(
        range_m=base.range_m[::-1, ::-1], phi_rad=base.phi_rad[::-1], psi_rad=base.psi_rad[::-1]
    )
    a, b = spherical_subsample(base, 0.5), spherical_subsample(flipped, 0.5)
    assert abs(a.n_points - b.n_points) <= 0.01 * a.n_points
    psi = np.sort(base.psi_rad + np.random.default_rng(0).uniform(-1e-3, 1e-3, base.psi_rad.size))
    jitter = RangeScan(range_m=base.range_m, phi_rad=base.phi_rad, psi_rad=psi)
    c = spherical_subsample(jitter, 0.5)
    assert abs(c.n_points - a.n_points) <= 0.02 * a.n_points
