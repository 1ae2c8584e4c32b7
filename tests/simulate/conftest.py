"""Fixtures of the simulator tests: small terrains and coarse scanners keep the suite fast."""

from __future__ import annotations

import pytest

from fuzzyterrain.simulate import GroundTruth, ScannerConfig, SimulationConfig, TerrainConfig
from fuzzyterrain.simulate import simulate_scan as _simulate
from fuzzyterrain.scan import RangeScan

#: A 24 m x 24 m terrain (returns beyond 12 m in X or Y are lost): 5x fewer nodes than default.
SMALL_TERRAIN = TerrainConfig(half_extent_m=12.0)
#: 16 pitch lines instead of 486.
COARSE = ScannerConfig(dpsi_deg=2.12)
NOISE_FREE = ScannerConfig(dpsi_deg=2.12, noise_sigma_near_m=0.0, noise_sigma_far_m=0.0)


@pytest.fixture(scope="session")
def flat_noise_free() -> tuple[RangeScan, GroundTruth]:
    """Flat level ground, no obstacle, noise-free, coarse pitch step."""
    return _simulate(
        SimulationConfig(scene="none", terrain=TerrainConfig.flat(), scanner=NOISE_FREE)
    )


@pytest.fixture(scope="session")
def flat_noisy() -> tuple[RangeScan, GroundTruth]:
    """Flat level ground, no obstacle, data-sheet noise, 1 deg pitch step."""
    return _simulate(
        SimulationConfig(
            scene="none", terrain=TerrainConfig.flat(), scanner=ScannerConfig(dpsi_deg=1.0)
        )
    )


@pytest.fixture(scope="session")
def small_close_front() -> tuple[RangeScan, GroundTruth]:
    """Close-front scene on the small terrain at a 0.5 deg pitch step."""
    return _simulate(
        SimulationConfig(
            scene="close-front", terrain=SMALL_TERRAIN, scanner=ScannerConfig(dpsi_deg=0.5)
        )
    )
