"""The σ calibration of a map against a ground truth."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from fuzzyterrain.evaluation.extra_checks import sigma_calibration
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan.cloud import PointCloud


def _map(train: str) -> Any:
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-10, 10, 20000), rng.uniform(0, 10, 20000)
    pts = np.c_[x, y, 0.02 * y + rng.normal(0, 0.01, x.size)]
    config = MapConfig.paper(k=3, p=None, train=train, cell_m=0.5, smoothing=0.01)
    return build_map(PointCloud(pts), config, evaluate=False).map


class _Truth:
    """The ground 0.5, 1.5 and 2.5 std below (y < 5) or above ``H`` for x < −5, x < 0 and x > 0;
    unknown for y > 9; an obstacle of radius 0.5 m at (5, 5)."""

    def __init__(self, fuzzy_map: Any) -> None:
        self.fuzzy_map = fuzzy_map

    def ground_z_m(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        layers = self.fuzzy_map.sample(x, y)
        k = np.where(x < -5, 0.5, np.where(x < 0, 1.5, 2.5)) * np.where(y < 5, 1, -1)
        g = layers["elevation_m"] - k * layers["elevation_std_m"]
        return np.asarray(np.where(y > 9, np.nan, g))

    def obstacle_mask(self, x: np.ndarray, y: np.ndarray, *, margin_m: float = 0.0) -> np.ndarray:
        return np.asarray(np.hypot(x - 5, y - 5) < 0.5 + margin_m)


def test_sigma_calibration__shares_over_the_kept_nodes() -> None:
    """Nodes of a 1 m grid: 20 × 10, less the row y = 9.5 (no truth) and the 4 nodes 0.71 m from
    the obstacle (within its radius plus the 0.3 m margin): 176; 45 within ±1 std (x < −5), 90
    within ±2 std (x < 0). Catches the margin left out (180 nodes), NaN truth kept, errors signed
    (the nodes above the ground counted within), and the two levels swapped."""
    fmap = _map("robust")
    assert np.all(fmap.reliability(*np.meshgrid(np.arange(-9.5, 10), np.arange(0.5, 10))) > 0.5)
    got = sigma_calibration(fmap, _Truth(fmap), step_m=1.0)
    assert got == {"within_1sd": 45 / 176, "within_2sd": 90 / 176, "calibration_nodes": 176}


def test_sigma_calibration__validation() -> None:
    fmap = _map("robust")
    with pytest.raises(ValueError, match="step_m must be"):
        sigma_calibration(fmap, _Truth(fmap), step_m=0.0)
    paper = _map("lse")
    with pytest.raises(ValueError, match="must have the layer elevation_std_m"):
        sigma_calibration(paper, _Truth(paper), step_m=1.0)
