"""The method stage by stage: sub-sample, fit H, fit V, combine, evaluate, save and load."""

import numpy as np

import fuzzyterrain as ft

scan = ft.read_scan("scan.npz")  # RangeScan: range_m (n_psi, n_phi), phi_rad, psi_rad
sample = ft.spherical_subsample(scan, p=0.5)  # Subsample: rows, cols, points_m (n, 3)
part = ft.UnevenPartition.geometric(k=7, r=1.3, u_max_m=10.0)  # or UnevenPartition.from_peaks
inside = part.contains(sample.points_m[:, 0], sample.points_m[:, 1])
H = ft.fit_elevation(sample.points_m[inside], part)  # SugenoSurface, consequents (15, 8)
V = ft.fit_reliability(sample.points_m[inside], part, cell_m=0.1)
fmap = ft.FuzzyElevationMap(H, V, v_min=0.1, training_points=int(inside.sum()))

x, y = np.meshgrid(np.linspace(-10, 10, 201), np.linspace(0, 10, 101), indexing="ij")
z = fmap.elevation(x, y)  # any shape; NaN outside the universe
v = fmap.reliability(x, y)  # in [0, 1]
zm = fmap.masked_elevation(x, y)  # NaN where V < v_min
dzdx, dzdy = fmap.gradient(x, y)  # analytic slopes
print(f"reliable share of the universe: {np.mean(v >= fmap.v_min):.2f}")
print(f"RMSE {ft.evaluate(fmap, scan.points()).rmse_m:.4f} m")  # against all raw points

ft.save_map("map.json", fmap)
fmap2 = ft.load_map("map.json")
print(f"exact round trip: {np.array_equal(fmap2.elevation(x, y), z, equal_nan=True)}")
