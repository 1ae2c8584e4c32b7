"""Every real file of ``../shared/data`` mapped with defaults, as ``fuzzyterrain map FILE`` does.

``python tools/measure_real_files.py [DATA_DIR]``: per file the wild consequents, the training
points, the universe kind, the masked elevation range (201 × 201 nodes over the universe where the
map is reliable and trusted), the ground range (training points of weight > 0 in the robust fit),
the warnings issued and the time. Files that fail print the error instead.
"""

import sys
import time
import warnings
from pathlib import Path

import numpy as np

from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan.read import read

DATA = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parents[2] / "shared" / "data"
SUFFIXES = {".pcd", ".ply", ".las", ".laz", ".e57", ".xyz", ".npz"}

print(
    "| file | wild | rules | training points | universe | masked z [m] | ground z [m] | time [s] |"
)
print("|---|---|---|---|---|---|---|---|")
for path in sorted(p for p in DATA.rglob("*") if p.suffix in SUFFIXES):
    name = str(path.relative_to(DATA))
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            res = build_map(read(path))
        except Exception as exc:  # a measurement: report it and go on
            print(f"| {name} | {type(exc).__name__}: {exc} |")
            continue
    dt = time.perf_counter() - t0
    fmap = res.map
    x0, x1, y0, y1 = fmap.partition.bounds_m
    gx, gy = (g.ravel() for g in np.meshgrid(np.linspace(x0, x1, 201), np.linspace(y0, y1, 201)))
    z = fmap.masked_elevation(gx, gy)
    z = z[np.isfinite(z)]
    train = res.sample.points_m[fmap.partition.contains(*res.sample.points_m[:, :2].T)]
    ground = train[:, 2] if res.ground is None else train[res.ground.weights > 0, 2]
    masked = f"{z.min():.2f} … {z.max():.2f} ({z.size / gx.size:.0%})" if z.size else "none"
    print(
        f"| {name} | {res.wild_consequents} | {fmap.partition.n_rules} | {fmap.training_points} "
        f"| {res.universe.split(':')[0]} | {masked} | {ground.min():.2f} … {ground.max():.2f} "
        f"| {dt:.1f} |"
    )
    for w in caught:
        print(f"|  | {w.category.__name__}: {str(w.message)[:300]} |")
