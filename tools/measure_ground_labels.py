"""Obstacle labels of the robust ground fit against the simulator's surface ids.

``python tools/measure_ground_labels.py [--seeds 3]`` maps the three scenes with a person
(15 × 8, p = 0.5, ``train="robust"``) and prints, per seed and scene, the share of the person's
beams and of the ground's beams labelled obstacle (training points and all raw points in the
universe; a raw point is labelled when it lies more than (band + taper) σ above H).
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

from fuzzyterrain.fuzzy.robust import RobustSettings
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.simulate.simulate import SimulationConfig, simulate_scan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3)
    seeds = parser.parse_args().seeds
    limit = RobustSettings().band + RobustSettings().taper
    warnings.simplefilter("ignore")
    for seed in range(seeds):
        for scene in ("far", "close-side", "close-front"):
            scan, truth = simulate_scan(SimulationConfig(scene=scene, seed=seed))
            result = build_map(scan, MapConfig(train="robust"), evaluate=False)
            ground = result.ground
            assert ground is not None
            part = result.map.partition
            pts = result.sample.points_m
            inside = part.contains(pts[:, 0], pts[:, 1])
            sid = truth.surface_id.ravel()[result.sample.index[inside]]
            raw = scan.points()
            raw_sid = truth.surface_id.ravel()[np.flatnonzero(~np.isnan(scan.range_m.ravel()))]
            keep = part.contains(raw[:, 0], raw[:, 1])
            above = raw[keep, 2] - result.map.elevation(raw[keep, 0], raw[keep, 1])
            labelled = above > limit * ground.scale_m
            print(
                f"seed {seed} {scene:11s} training: person {ground.obstacle[sid >= 1].mean():6.1%}"
                f" ground {ground.obstacle[sid == 0].mean():6.2%} | all raw: person "
                f"{labelled[raw_sid[keep] >= 1].mean():6.1%} ground "
                f"{labelled[raw_sid[keep] == 0].mean():6.2%} | sigma {ground.scale_m:.4f} m"
            )


if __name__ == "__main__":
    main()
