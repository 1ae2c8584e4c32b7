"""Read a map.json and query elevation H, reliability V, the masked elevation and the slope."""

import sys

import numpy as np

import fuzzyterrain as ft

fmap = ft.load_map(sys.argv[1] if len(sys.argv) > 1 else "map.json")
x_m = np.array([0.0, 3.0, -6.0, 9.0, 12.0])  # the last point lies outside the universe
y_m = np.array([1.0, 2.5, 8.0, 9.5, 5.0])

z_m = fmap.elevation(x_m, y_m)  # NaN outside the universe
v = fmap.reliability(x_m, y_m)  # in [0, 1]
masked_m = fmap.masked_elevation(x_m, y_m)  # NaN where V < v_min or H is implausible
dzdx, dzdy = fmap.gradient(x_m, y_m)  # analytic partial derivatives, m/m
slope_deg = np.degrees(np.arctan(np.hypot(dzdx, dzdy)))

print(f"{'x m':>6} {'y m':>6} {'H m':>8} {'V':>6} {'masked m':>9} {'slope °':>8}")
for row in zip(x_m, y_m, z_m, v, masked_m, slope_deg, strict=True):
    print("{:6.1f} {:6.1f} {:8.3f} {:6.2f} {:9.3f} {:8.1f}".format(*row))
