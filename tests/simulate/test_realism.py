"""Realism against the paper (Table 1): raw points in the universe and the 15 x 8 map's RMSE."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.scan import RangeScan
from fuzzyterrain.simulate import SimulationConfig, list_scenes, simulate_scan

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
    from fuzzyterrain.mapping.config import MapConfig
    from fuzzyterrain.mapping.pipeline import build_map

    rmse = {
        name: build_map(scan, MapConfig(p=0.5)).summary()["rmse_m"]
        for name, scan in paper_scans.items()
    }
    # paper (15 x 8, p = 0.5): none 0.0238, far 0.0370, close-side 0.0956, close-front 0.0872
    assert 0.01 <= rmse["none"] <= 0.04, rmse
    assert rmse["none"] < rmse["far"] < 0.06, rmse
    assert min(rmse["close-front"], rmse["close-side"]) > 2.5 * rmse["none"], rmse
    assert 0.06 <= rmse["close-front"] <= 0.12 and 0.06 <= rmse["close-side"] <= 0.12, rmse
