"""Simulated scans: terrain, obstacles and a pitching 2D rangefinder (the paper's four scenes).

>>> from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan
>>> config = SimulationConfig(scene="none", scanner=ScannerConfig(dpsi_deg=4.24))
>>> scan, truth = simulate_scan(config)
>>> scan.shape
(32, 1081)
"""

from fuzzyterrain.simulate.heightfield import HeightField
from fuzzyterrain.simulate.obstacles import (
    Obstacle,
    Person,
    Rock,
    TreeTrunk,
    obstacle_from_dict,
    obstacle_to_dict,
    place_obstacle,
)
from fuzzyterrain.simulate.scanner import (
    DPSI_MAX_DEG,
    DPSI_MIN_DEG,
    PAPER_SCAN_TIMES_S,
    ScannerConfig,
    beam_directions,
    scan_time_s,
)
from fuzzyterrain.simulate.scenes import Scene, get_scene, list_scenes
from fuzzyterrain.simulate.simulate import (
    SimulationConfig,
    default_demo_scan,
    simulate_scan,
    simulation_extras,
    write_simulation,
)
from fuzzyterrain.simulate.terrain import TerrainConfig, make_terrain
from fuzzyterrain.simulate.truth import (
    GroundTruth,
    SimulationInfo,
    read_ground_truth,
    truth_path_for,
    write_ground_truth,
)

__all__ = [
    "DPSI_MAX_DEG",
    "DPSI_MIN_DEG",
    "PAPER_SCAN_TIMES_S",
    "GroundTruth",
    "HeightField",
    "Obstacle",
    "Person",
    "Rock",
    "ScannerConfig",
    "Scene",
    "SimulationConfig",
    "SimulationInfo",
    "TerrainConfig",
    "TreeTrunk",
    "beam_directions",
    "default_demo_scan",
    "get_scene",
    "list_scenes",
    "make_terrain",
    "obstacle_from_dict",
    "obstacle_to_dict",
    "place_obstacle",
    "read_ground_truth",
    "scan_time_s",
    "simulate_scan",
    "simulation_extras",
    "truth_path_for",
    "write_ground_truth",
    "write_simulation",
]
