"""Calibration of the default map's ``elevation_std_m`` per scene and seed.

``python tools/measure_calibration.py [--seeds 5] [--p 0.5 0.1]``: for each simulated scene (none,
far, close-side, close-front), seed and ``p``, the map ``MapConfig(p=p)`` and the shares of its
true-ground errors within ±1 and ±2 std
(:func:`~fuzzyterrain.evaluation.extra_checks.sigma_calibration`: reliable nodes of a 0.1 m grid,
0.3 m off obstacle footprints), whether both lie in the targets, and the time of the first sampling
of the layer over those nodes (which factorises the fit and fits the local variance).
"""

import argparse
import time
import warnings

import numpy as np

from fuzzyterrain.errors import FitWarning
from fuzzyterrain.evaluation.config import ExperimentConfig
from fuzzyterrain.evaluation.extra_checks import SIGMA_TARGETS, sigma_calibration
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.simulate import SimulationConfig, simulate_scan

SCENES = ("none", "far", "close-side", "close-front")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--p", type=float, nargs="+", default=[0.5, 0.1])
    args = parser.parse_args()
    (lo1, hi1), (lo2, hi2) = SIGMA_TARGETS
    step_m = ExperimentConfig().truth_step_m
    rows: dict[tuple[float, str], list[tuple[float, float]]] = {}
    for seed in range(args.seeds):
        for scene in SCENES:
            scan, truth = simulate_scan(SimulationConfig(scene=scene, seed=seed))
            for p in args.p:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", FitWarning)
                    fmap = build_map(scan, MapConfig(p=p), evaluate=False).map
                t0 = time.perf_counter()
                fmap.sample(np.zeros(1), np.ones(1))  # the lazy fit of the layer
                first_s = time.perf_counter() - t0
                c = sigma_calibration(fmap, truth, step_m=step_m)
                a, b = c["within_1sd"], c["within_2sd"]
                ok = lo1 <= a <= hi1 and lo2 <= b <= hi2
                rows.setdefault((p, scene), []).append((a, b))
                print(
                    f"p={p:g} {scene:11s} seed {seed}: ±1σ {a:6.1%} ±2σ {b:6.1%} "
                    f"{'in target' if ok else 'OUT'} ({c['calibration_nodes']} nodes, layer fit "
                    f"{1e3 * first_s:.0f} ms)",
                    flush=True,
                )
    for (p, scene), values in rows.items():
        v = np.array(values)
        ok = np.sum((v[:, 0] >= lo1) & (v[:, 0] <= hi1) & (v[:, 1] >= lo2) & (v[:, 1] <= hi2))
        print(
            f"p={p:g} {scene:11s}: ±1σ {v[:, 0].min():.1%}–{v[:, 0].max():.1%} (mean "
            f"{v[:, 0].mean():.1%}), ±2σ {v[:, 1].min():.1%}–{v[:, 1].max():.1%} (mean "
            f"{v[:, 1].mean():.1%}); in both targets on {ok} of {len(v)} seeds"
        )


if __name__ == "__main__":
    main()
