"""Fixtures of the simulator tests: flat or small terrains and coarse pitch steps keep them fast."""

from __future__ import annotations

import pytest

from fuzzyterrain.scan import RangeScan
from fuzzyterrain.simulate import (
    GroundTruth,
    ScannerConfig,
    SimulationConfig,
    TerrainConfig,
    simulate_scan,
)


@pytest.fixture(scope="session")
def small_terrain() -> TerrainConfig:
    """A 24 m x 24 m terrain (5x fewer nodes than the default 62 m x 62 m)."""
    return TerrainConfig(half_extent_m=12.0)


@pytest.fixture(scope="session")
def flat_noise_free() -> tuple[RangeScan, GroundTruth]:
    """Flat level ground, no obstacle, noise-free, 2.12 deg pitch step (64 lines)."""
    scanner = ScannerConfig(dpsi_deg=2.12, noise_sigma_near_m=0.0, noise_sigma_far_m=0.0)
    return simulate_scan(
        SimulationConfig(scene="none", terrain=TerrainConfig.flat(), scanner=scanner)
    )


@pytest.fixture(scope="session")
def flat_noisy() -> tuple[RangeScan, GroundTruth]:
    """Flat level ground, no obstacle, data-sheet noise, 1 deg pitch step."""
    scanner = ScannerConfig(dpsi_deg=1.0)
    return simulate_scan(
        SimulationConfig(scene="none", terrain=TerrainConfig.flat(), scanner=scanner)
    )


@pytest.fixture(scope="session")
def small_close_front(small_terrain: TerrainConfig) -> tuple[RangeScan, GroundTruth]:
    """Close-front scene on the small terrain at a 0.5 deg pitch step."""
    scanner = ScannerConfig(dpsi_deg=0.5)
    return simulate_scan(
        SimulationConfig(scene="close-front", terrain=small_terrain, scanner=scanner)
    )
