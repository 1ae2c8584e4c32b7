"""Default (robust, REML, universe from the data) vs paper preset on the simulated scenes.

``python tools/measure_defaults.py SEEDS P``, e.g. ``0,1,2,3,4 0.5,0.1``: per scene, seed and p the
raw RMSE, the true-ground RMSE at reliable nodes away from obstacles, wild consequents, the share
of true-ground errors within ±1σ / ±2σ of ``elevation_std_m`` and the time of both settings.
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

if len(sys.argv) != 3:
    sys.exit("usage: python tools/measure_defaults.py SEEDS P (e.g. 0,1,2,3,4 0.5,0.1)")
seeds = [int(s) for s in sys.argv[1].split(",")]
ps = [float(p) for p in sys.argv[2].split(",")]
rows = []
for scene in list_scenes():
    for seed in seeds:
        scan, truth = simulate_scan(SimulationConfig(scene=scene, seed=seed))
        for p in ps:
            res = {}
            for name, cfg in (("default", MapConfig(p=p)), ("paper", MapConfig.paper(p=p))):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", FitWarning)
                    t0 = time.perf_counter()
                    res[name] = build_map(scan, cfg)
                    res[name + "_t"] = time.perf_counter() - t0
            ref = res["paper"].map
            x0, x1, y0, y1 = ref.partition.bounds_m
            xs, ys = np.arange(x0 + 0.05, x1, 0.1), np.arange(y0 + 0.05, y1, 0.1)
            X, Y = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))
            keep = ~truth.obstacle_mask(X, Y, margin_m=0.3)
            g = truth.ground_z_m(X, Y)
            keep &= np.isfinite(g)
            X, Y, g = X[keep], Y[keep], g[keep]
            out = {"scene": scene, "seed": seed, "p": p}
            for name in ("default", "paper"):
                m = res[name].map
                s = m.sample(X, Y)
                ok = (s["reliability"] >= m.v_min) & np.isfinite(s["elevation_m"])
                e = s["elevation_m"][ok] - g[ok]
                out[name + "_truth"] = float(np.sqrt(np.mean(e**2)))
                out[name + "_nodes"] = int(ok.sum())
                out[name + "_raw"] = res[name].evaluation.rmse_m
                out[name + "_wild"] = res[name].wild_consequents
                out[name + "_time"] = res[name + "_t"]
                if "elevation_std_m" in s:
                    sd = s["elevation_std_m"][ok]
                    out["in1"] = float(np.mean(np.abs(e) <= sd))
                    out["in2"] = float(np.mean(np.abs(e) <= 2 * sd))
                    pred = np.sqrt(sd**2 + res[name].ground.scale_m ** 2)  # + one point's noise
                    out["pred1"] = float(np.mean(np.abs(e) <= pred))
                    out["pred2"] = float(np.mean(np.abs(e) <= 2 * pred))
                    out["lam"] = res[name].smoothing
                    out["universe"] = res[name].universe.split(":")[0]
            print(out, flush=True)
            rows.append(out)

print("SUMMARY mean ± sd over seeds")
for scene in list_scenes():
    for p in ps:
        r = [o for o in rows if o["scene"] == scene and o["p"] == p]

        def ms(k, r=r):
            v = np.array([o[k] for o in r], dtype=float)
            return f"{v.mean():.4f}±{v.std(ddof=1) if v.size > 1 else 0:.4f}"

        print(
            f"{scene:12} p={p}: truth default {ms('default_truth')} paper {ms('paper_truth')}; "
            f"raw default {ms('default_raw')} paper {ms('paper_raw')}; wild default "
            f"{ms('default_wild')} paper {ms('paper_wild')}; ±1σ {ms('in1')} ±2σ {ms('in2')} "
            f"(with the point noise: {ms('pred1')}, {ms('pred2')}); "
            f"time default {ms('default_time')} paper {ms('paper_time')}"
        )
