"""Realism: against the sensor model (noise, angles, occlusion), and against the paper (Table 1).

The paper comparisons are regression checks only: the terrain's roughness was tuned so that the
map RMSE lands near the paper's, so agreeing with the paper there proves nothing about the
simulator. The sensor-model checks use the data sheet's numbers, not the paper's.
"""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.scan import RangeScan
from fuzzyterrain.simulate import (
    GroundTruth,
    ScannerConfig,
    SimulationConfig,
    list_scenes,
    simulate_scan,
)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def paper_scans() -> dict[str, RangeScan]:
    """The four scenes at the paper's resolution (dpsi = 0.278 deg), seed 0."""
    out = {}
    for name in list_scenes():
        scan, truth = simulate_scan(SimulationConfig(scene=name))
        assert scan.shape == (486, 1081) and truth.info.scan_time_s == pytest.approx(12.43)
        out[name] = scan
    return out


def test_realism__raw_points_in_universe_match_the_paper(paper_scans: dict[str, RangeScan]) -> None:
    counts = {}
    for name, scan in paper_scans.items():
        p = scan.points()
        inside = (np.abs(p[:, 0]) <= 10) & (p[:, 1] >= 0) & (p[:, 1] <= 10)
        counts[name] = int(np.count_nonzero(inside))
    assert all(160_000 <= c <= 210_000 for c in counts.values()), counts  # paper: 185k-190k
    # as in the paper, a close person adds its own points to the universe
    assert counts["close-front"] > counts["none"] and counts["close-side"] > counts["none"]


def test_realism__fuzzy_map_rmse_is_centimetres_without_and_more_with_a_close_person(
    paper_scans: dict[str, RangeScan],
) -> None:
    """Regression check, circular by design: the roughness was tuned to give these RMSEs."""
    from fuzzyterrain.mapping.config import MapConfig
    from fuzzyterrain.mapping.pipeline import build_map

    rmse = {
        name: build_map(scan, MapConfig.paper(p=0.5)).summary()["rmse_m"]
        for name, scan in paper_scans.items()
    }
    # paper (15 x 8, p = 0.5): none 0.0238, far 0.0370, close-side 0.0956, close-front 0.0872
    assert 0.01 <= rmse["none"] <= 0.04, rmse
    assert rmse["none"] < rmse["far"] < 0.06, rmse
    assert min(rmse["close-front"], rmse["close-side"]) > 2.5 * rmse["none"], rmse
    assert 0.06 <= rmse["close-front"] <= 0.12 and 0.06 <= rmse["close-side"] <= 0.12, rmse


@pytest.fixture(scope="module")
def close_front_pair() -> tuple[RangeScan, RangeScan, GroundTruth]:
    """close-front at a 1° pitch step, seed 3: noisy scan, noise-free scan, truth."""
    noisy, truth = simulate_scan(
        SimulationConfig(scene="close-front", scanner=ScannerConfig(dpsi_deg=1.0), seed=3)
    )
    quiet = ScannerConfig(dpsi_deg=1.0, noise_sigma_near_m=0.0, noise_sigma_far_m=0.0)
    exact, _ = simulate_scan(SimulationConfig(scene="close-front", scanner=quiet, seed=3))
    return noisy, exact, truth


def test_realism__range_noise_is_the_data_sheets_in_both_range_bands(
    close_front_pair: tuple[RangeScan, RangeScan, GroundTruth],
) -> None:
    """Noisy minus noise-free ranges, standardised by the data sheet's ±30 mm (≤ 10 m) and
    ±50 mm (to 30 m) read as 3 σ: mean 0 and σ 1 in each band, and at most 0.4 % beyond 3 σ.

    Fails if one σ is used for both bands, if the band switches at 5 m, or if σ is 10 % off.
    """
    noisy, exact, _ = close_front_pair
    r = exact.range_m.astype(np.float64)
    both = np.isfinite(r) & np.isfinite(noisy.range_m)
    err = (noisy.range_m.astype(np.float64) - r)[both]
    true_r = r[both]
    for near, sigma_m in ((True, 0.030 / 3), (False, 0.050 / 3)):
        band = true_r <= 10.0 if near else true_r > 10.0
        assert np.count_nonzero(band) > 5000
        u = err[band] / sigma_m
        assert abs(float(np.mean(u))) < 0.05, near
        assert float(np.std(u)) == pytest.approx(1.0, abs=0.03), near
        assert np.mean(np.abs(u) > 3) < 0.004, near


def test_realism__every_return_lies_along_its_beam(
    close_front_pair: tuple[RangeScan, RangeScan, GroundTruth],
) -> None:
    """Each point's direction is that of its beam on the 0.25° × 1° grid written out here
    (-135°..135° in plane, -90°..45° in pitch). Fails for a wrong angular step or origin."""
    noisy, _, _ = close_front_pair
    phi = np.deg2rad(-135.0 + 0.25 * np.arange(1081))
    psi = np.deg2rad(-90.0 + 1.0 * np.arange(136))
    assert noisy.shape == (136, 1081)
    rows, cols = np.nonzero(np.isfinite(noisy.range_m))
    pts = noisy.points()
    d = np.column_stack(
        [
            np.sin(phi[cols]),
            np.cos(phi[cols]) * np.cos(psi[rows]),
            np.cos(phi[cols]) * np.sin(psi[rows]),
        ]
    )
    np.testing.assert_allclose(pts / np.linalg.norm(pts, axis=1)[:, None], d, rtol=0, atol=1e-9)


def test_realism__beams_stop_at_the_first_terrain_crossing(
    close_front_pair: tuple[RangeScan, RangeScan, GroundTruth],
) -> None:
    """Noise-free ground returns lie on the true terrain (0.5 mm), obstacle returns above it,
    and no beam passes below the terrain before its return (50 samples along every 5th ray,
    to 2 cm short of the hit). Fails for hits beyond the first crossing (e.g. 1 % long)."""
    _, exact, truth = close_front_pair
    ok = np.isfinite(exact.range_m)
    pts = exact.points()
    sid = truth.surface_id[ok]
    ground = truth.ground_z_m(pts[:, 0], pts[:, 1])
    np.testing.assert_allclose(pts[sid == 0, 2], ground[sid == 0], rtol=0, atol=5e-4)
    assert np.all(pts[sid > 0, 2] > ground[sid > 0] - 1e-3)
    rays = pts[::5]
    r = np.linalg.norm(rays, axis=1)
    f = np.linspace(0.02, 1.0, 50)[None, :, None] * (1.0 - 0.02 / r)[:, None, None]
    along = (rays[:, None, :] * f).reshape(-1, 3)
    below = along[:, 2] < truth.ground_z_m(along[:, 0], along[:, 1]) - 1e-4
    assert not np.any(below), int(np.count_nonzero(below))
