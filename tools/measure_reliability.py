"""Issue 9 section 5: does ``V`` mean "seen"? Seen (default) vs paper ``V`` on the simulated scenes.

``python tools/measure_reliability.py`` (seeds 0–4, p = 0.5 and 0.1, the defaults with
``reliability="seen"`` and ``"paper"``): on the 0.1 m grid of nodes (cell centres) of the universe,
the share of nodes with a raw return within 0.15 m (XY, ``scipy.spatial.cKDTree``) that are
reliable (``V >= v_min``) on scene ``none``, and the share of nodes with no return within 0.3 m
that are unreliable on ``close-front`` and ``close-side``; median and mean ± sd over the seeds.
"""

import warnings

import numpy as np
from scipy.spatial import cKDTree

from fuzzyterrain.errors import FitWarning
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map, universe_points
from fuzzyterrain.simulate import SimulationConfig, simulate_scan

SEEDS = range(5)


def shares(scene: str, seed: int, p: float, reliability: str) -> tuple[float, float]:
    """(reliable share of seen nodes, unreliable share of empty nodes) of one map."""
    scan, _ = simulate_scan(SimulationConfig(scene=scene, seed=seed))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        fmap = build_map(scan, MapConfig(p=p, reliability=reliability), evaluate=False).map
    x0, x1, y0, y1 = fmap.partition.bounds_m
    xs, ys = np.arange(x0 + 0.05, x1, 0.1), np.arange(y0 + 0.05, y1, 0.1)
    X, Y = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))
    raw = universe_points(scan, fmap.partition)
    dist, _ = cKDTree(raw[:, :2]).query(np.c_[X, Y], distance_upper_bound=0.3)
    v = fmap.reliability(X, Y)
    seen, empty = dist <= 0.15, ~np.isfinite(dist)
    return float(np.mean(v[seen] >= fmap.v_min)), float(np.mean(v[empty] < fmap.v_min))


def main() -> None:
    for p in (0.5, 0.1):
        for reliability in ("seen", "paper"):
            rows = {
                "none: seen nodes reliable": [shares("none", s, p, reliability)[0] for s in SEEDS],
                **{
                    f"{scene}: empty nodes unreliable": [
                        shares(scene, s, p, reliability)[1] for s in SEEDS
                    ]
                    for scene in ("close-front", "close-side")
                },
            }
            for what, values in rows.items():
                a = 100 * np.array(values)
                print(
                    f"p={p} {reliability:5s} {what:34s} median {np.median(a):5.1f} % "
                    f"mean {a.mean():5.1f} ± {a.std(ddof=1):.1f} % (min {a.min():.1f})"
                )


if __name__ == "__main__":
    main()
