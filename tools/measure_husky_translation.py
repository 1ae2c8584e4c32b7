"""Issue 8 items 8 and 9 on the real husky scan (paper preset, p = 0.5).

``python tools/measure_husky_translation.py`` (with ``../shared/data`` beside the repository):
the masked-elevation shift on every grid node when the transform's z translation is set to
1000 m, and what 30 % / 50 % of the points replaced by N(0, 1e4 m) (seed 0) give.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np

from fuzzyterrain.export.grid import sample_grid
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers import read_point_cloud

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "ouster-offroad"
TF = np.loadtxt(DATA / "husky.base_link_from_sensor.txt")
CONFIG = MapConfig.paper(p=0.5)


def cloud(z_m: float | None = None) -> PointCloud:
    tf = TF.copy()
    if z_m is not None:
        tf[2, 3] = z_m
    return read_point_cloud(DATA / "husky.pcd", transform=tf, frame="rep103", min_range_m=0.5)


def main() -> None:
    shift = 1000.0 - TF[2, 3]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base, up = build_map(cloud(), CONFIG), build_map(cloud(1000.0), CONFIG)
    g0, g1 = sample_grid(base.map, step_m=0.1), sample_grid(up.map, step_m=0.1)
    d = g1.masked_elevation_m - g0.masked_elevation_m
    same_nan = np.array_equal(np.isnan(g0.masked_elevation_m), np.isnan(g1.masked_elevation_m))
    assert base.evaluation is not None
    assert up.evaluation is not None
    rmse = (base.evaluation.rmse_m * 100, up.evaluation.rmse_m * 100)
    print(
        f"z translation 1000 m (+{shift:.3f} m): masked shift {np.nanmin(d):.4f} .. "
        f"{np.nanmax(d):.4f} m, max error {np.nanmax(np.abs(d - shift)):.3g} m, same NaN pattern "
        f"{same_nan}; RMSE {rmse[0]:.2f} -> {rmse[1]:.2f} cm"
    )
    for frac in (0.3, 0.5):
        c = cloud()
        rng = np.random.default_rng(0)
        xyz = c.xyz_m.copy()
        valid = np.flatnonzero(c.valid)
        pick = rng.choice(valid, int(frac * valid.size), replace=False)
        xyz[pick] = rng.normal(0.0, 1e4, (pick.size, 3))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                r = build_map(dataclasses.replace(c, xyz_m=xyz), CONFIG)
                print(f"{frac:.0%} outliers: {r.map.training_points} training points")
            except ValueError as exc:
                print(f"{frac:.0%} outliers: {type(exc).__name__}: {exc}")
        for w in caught:
            print(f"  {w.category.__name__}: {w.message}")


if __name__ == "__main__":
    main()
