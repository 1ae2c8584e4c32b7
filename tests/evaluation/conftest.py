"""Shared fixtures: one coarse (Δψ = 2°) run of the experiments on two simulated scenes."""

from __future__ import annotations

import pytest

from fuzzyterrain.evaluation.experiments import ExperimentConfig, run_experiments
from fuzzyterrain.evaluation.results import ExperimentResults
from fuzzyterrain.evaluation.scenes import SimulatedScene

COARSE_DPSI_DEG = 2.0


@pytest.fixture(scope="session")
def coarse_results() -> ExperimentResults:
    """close-front and none at Δψ = 2° (about 3 s), QSlim if pymeshlab is installed."""
    scenes = [SimulatedScene(scene=n, dpsi_deg=COARSE_DPSI_DEG) for n in ("close-front", "none")]
    return run_experiments(scenes, ExperimentConfig())
