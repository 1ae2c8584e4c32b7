from __future__ import annotations

import itertools

import numpy as np
import pytest

from fuzzyterrain.simulate import PAPER_SCAN_TIMES_S, ScannerConfig, beam_directions, scan_time_s


def test_scanner__default_geometry_is_the_papers() -> None:
    sc = ScannerConfig()
    assert (sc.n_psi, sc.n_phi) == (486, 1081)
    phi, psi = np.rad2deg(sc.phi_rad()), np.rad2deg(sc.psi_rad())
    np.testing.assert_allclose(phi[[0, 540, -1]], [-135.0, 0.0, 135.0], atol=1e-12)
    np.testing.assert_allclose(np.diff(phi), 0.25, atol=1e-12)
    np.testing.assert_allclose(np.diff(psi), 0.278, atol=1e-12)
    assert psi[0] == -90.0 and psi[-1] == pytest.approx(-90 + 485 * 0.278) and psi[-1] <= 45.0


@pytest.mark.parametrize(
    ("dpsi_deg", "n_psi"), [(4.24, 32), (0.278, 486), (0.067, 2015), (1.0, 136)]
)
def test_scanner__line_counts(dpsi_deg: float, n_psi: int) -> None:
    assert ScannerConfig(dpsi_deg=dpsi_deg).n_psi == n_psi


@pytest.mark.parametrize(("dpsi_deg", "seconds"), PAPER_SCAN_TIMES_S)
def test_scan_time__reproduces_the_paper(dpsi_deg: float, seconds: float) -> None:
    assert scan_time_s(dpsi_deg) == pytest.approx(seconds, abs=1e-9)
    assert ScannerConfig(dpsi_deg=dpsi_deg).scan_time_s() == pytest.approx(seconds, abs=1e-9)


def test_scan_time__monotonic_and_proportional_to_lines() -> None:
    steps = np.geomspace(0.067, 4.24, 60)
    times = [scan_time_s(float(s)) for s in steps]
    assert all(a > b for a, b in itertools.pairwise(times))
    half = ScannerConfig(psi_min_deg=-90.0, psi_max_deg=-90.0 + 242 * 0.278)
    assert half.n_psi == 243
    assert half.scan_time_s() == pytest.approx(12.43 * 243 / 486)


def test_scanner__noise_sigma_from_the_data_sheet() -> None:
    sc = ScannerConfig()
    np.testing.assert_allclose(
        sc.range_sigma_m([0.5, 10.0, 10.01, 29.0]), [0.01, 0.01, 0.05 / 3, 0.05 / 3]
    )
    assert not sc.noise_free
    assert ScannerConfig(noise_sigma_near_m=0.0, noise_sigma_far_m=0.0).noise_free


def test_beam_directions__are_unit_and_follow_the_frame() -> None:
    phi = np.deg2rad([-90.0, 0.0, 90.0])
    psi = np.deg2rad([-90.0, 0.0, 30.0])
    d = beam_directions(phi, psi).reshape(3, 3, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=2), 1.0)
    np.testing.assert_allclose(d[1, 1], [0, 1, 0], atol=1e-15)  # forward
    np.testing.assert_allclose(d[1, 2], [1, 0, 0], atol=1e-15)  # phi + -> +X
    np.testing.assert_allclose(d[0, 1], [0, 0, -1], atol=1e-15)  # pitched down -> -Z
    np.testing.assert_allclose(d[2, 1], [0, np.cos(np.pi / 6), 0.5], atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dpsi_deg": 0.05}, r"dpsi_deg must be a finite number >= 0.067 and <= 4.24"),
        ({"dpsi_deg": 5.0}, r"dpsi_deg must be a finite number >= 0.067 and <= 4.24"),
        ({"psi_min_deg": 10.0, "psi_max_deg": 0.0}, "need -90 <= psi_min_deg <= psi_max_deg"),
        ({"phi_min_deg": -200.0}, "phi_min_deg must be a finite number >= -180 and <= 180"),
        ({"phi_min_deg": 10.0, "phi_max_deg": 0.0}, "need -180 <= phi_min_deg <= phi_max_deg"),
        ({"dphi_deg": 0.0}, "dphi_deg must be a finite number > 0 and <= 10"),
        ({"sensor_height_m": 0.0}, "sensor_height_m must be a finite number > 0"),
        ({"min_range_m": 40.0}, "need 0 < min_range_m < max_range_m"),
        ({"noise_sigma_near_m": -0.01}, "noise_sigma_near_m must be a finite number >= 0 and <= 1"),
        ({"noise_switch_range_m": 0.0}, "noise_switch_range_m must be a finite number > 0"),
        ({"dpsi_deg": float("nan")}, "dpsi_deg must be a finite number"),
    ],
)
def test_scanner_config__rejects_bad_values(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        ScannerConfig(**kwargs)


def test_scan_time__rejects_out_of_range_steps() -> None:
    with pytest.raises(ValueError, match=r"dpsi_deg must be in \[0.067, 4.24\] degrees, got 10"):
        scan_time_s(10)
    with pytest.raises(ValueError, match="n_lines must be an integer >= 1"):
        scan_time_s(1.0, 0)
