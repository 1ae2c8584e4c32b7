"""Issue 10's targets: ``--structure auto`` against the fixed 15 × 8 on the simulated scenes.

``python tools/measure_structure.py [SEEDS]`` (default ``0,1,2,3,4``) builds, per scene and seed,
the paper preset's fixed 15 × 8 map and its ``structure="auto", max_parameters=143`` map and
prints their raw-point RMSE and parameters, the search time, and the same for the default
(robust) settings against the true ground (reliable nodes 0.3 m or more from an obstacle).
The closing lines say whether each target is met, with the numbers:

- paper preset: the mean raw RMSE over the seeds is at least 5 % lower than 15 × 8's on at least
  3 of the 4 scenes, with at most 143 parameters;
- the search costs at most 2 s per scan (the largest ``structure_time_s``, wall time; also the
  CPU time of the auto map minus the fixed map's, which a machine loaded by other jobs inflates
  less).
"""

import sys
import time
import warnings

import numpy as np

from fuzzyterrain.errors import FitWarning
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.simulate import SimulationConfig, simulate_scan
from fuzzyterrain.simulate.scenes import list_scenes

BUDGET = 143
seeds = [int(s) for s in (sys.argv[1] if len(sys.argv) > 1 else "0,1,2,3,4").split(",")]
settings = {
    "paper fixed": MapConfig.paper(),
    "paper auto": MapConfig.paper(structure="auto", max_parameters=BUDGET),
    "default fixed": MapConfig(),
    "default auto": MapConfig(structure="auto", max_parameters=BUDGET),
}
rows = []
for scene in list_scenes():
    for seed in seeds:
        scan, truth = simulate_scan(SimulationConfig(scene=scene, seed=seed))
        out: dict[str, object] = {"scene": scene, "seed": seed}
        for name, cfg in settings.items():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", FitWarning)
                cpu = time.process_time()
                res = build_map(scan, cfg)
                out[name + " cpu_s"] = time.process_time() - cpu
            m = res.map
            x0, x1, y0, y1 = m.partition.bounds_m
            xs, ys = np.arange(x0 + 0.05, x1, 0.1), np.arange(y0 + 0.05, y1, 0.1)
            X, Y = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))
            g = truth.ground_z_m(X, Y)
            keep = ~truth.obstacle_mask(X, Y, margin_m=0.3) & np.isfinite(g)
            s = m.sample(X[keep], Y[keep])
            ok = (s["reliability"] >= m.v_min) & np.isfinite(s["elevation_m"])
            out[name + " raw"] = res.evaluation.rmse_m if res.evaluation else float("nan")
            out[name + " truth"] = float(
                np.sqrt(np.mean((s["elevation_m"][ok] - g[keep][ok]) ** 2))
            )
            out[name + " params"] = m.partition.n_parameters
            out[name + " grid"] = "x".join(map(str, m.partition.shape))
            out[name + " search_s"] = res.timings_s["structure_time_s"]
        print(out, flush=True)
        rows.append(out)


def mean(scene: str, key: str) -> tuple[float, float]:
    v = np.array([o[key] for o in rows if o["scene"] == scene], dtype=float)
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0


print(f"\nSUMMARY over seeds {seeds} (mean ± sd)")
met = 0
for scene in list_scenes():
    for kind, metric in (("paper", "raw"), ("default", "truth")):
        f, a = mean(scene, f"{kind} fixed {metric}"), mean(scene, f"{kind} auto {metric}")
        gain = 1 - a[0] / f[0]
        if kind == "paper" and gain >= 0.05:
            met += 1
        params = max(o[f"{kind} auto params"] for o in rows if o["scene"] == scene)
        print(
            f"{scene:12} {kind:8} {metric:5} RMSE fixed 15x8 {f[0] * 100:.3f}±{f[1] * 100:.3f} cm, "
            f"auto {a[0] * 100:.3f}±{a[1] * 100:.3f} cm ({gain:+.1%} lower), at most {params} "
            f"parameters"
        )
search = max(float(o[k]) for o in rows for k in o if str(k).endswith("auto search_s"))
cpu = max(
    float(o[f"{kind} auto cpu_s"]) - float(o[f"{kind} fixed cpu_s"])
    for o in rows
    for kind in ("paper", "default")
)
print(
    f"TARGET raw RMSE >= 5 % lower on >= 3 of 4 scenes (paper preset, <= {BUDGET} parameters): "
    f"{'MET' if met >= 3 else 'NOT MET'} ({met} of 4)"
)
print(
    f"TARGET search <= 2 s per scan: {'MET' if search <= 2 else 'NOT MET'} (max {search:.2f} s "
    f"wall; max extra CPU time of an auto map {cpu:.2f} s)"
)
