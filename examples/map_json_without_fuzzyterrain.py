"""Evaluate a map.json with numpy alone, as another tool would (the format's contract)."""

import json
import sys

import numpy as np


def elevation(doc: dict, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """H(x, y): bilinear interpolation of the consequents between the peaks; NaN outside."""
    xp, yp = np.asarray(doc["x_peaks_m"]), np.asarray(doc["y_peaks_m"])
    a = np.asarray(doc["elevation_consequents_m"])  # (len(xp), len(yp)); row i = x-MF i
    i = np.clip(np.searchsorted(xp, x_m, side="right") - 1, 0, xp.size - 2)
    j = np.clip(np.searchsorted(yp, y_m, side="right") - 1, 0, yp.size - 2)
    tx = (x_m - xp[i]) / (xp[i + 1] - xp[i])  # membership of the right MF
    ty = (y_m - yp[j]) / (yp[j + 1] - yp[j])
    z = (
        (1 - tx) * (1 - ty) * a[i, j]
        + tx * (1 - ty) * a[i + 1, j]
        + (1 - tx) * ty * a[i, j + 1]
        + tx * ty * a[i + 1, j + 1]
    )
    inside = (xp[0] <= x_m) & (x_m <= xp[-1]) & (yp[0] <= y_m) & (y_m <= yp[-1])
    return np.where(inside, z, np.nan)


with open(sys.argv[1] if len(sys.argv) > 1 else "map.json") as fh:
    doc = json.load(fh)
if doc.get("format") != "fuzzyterrain.map" or doc.get("version") not in (1, 2):
    got = f"{doc.get('format')!r} {doc.get('version')!r}"
    msg = f"expected fuzzyterrain.map version 1 or 2, got {got}"
    raise ValueError(msg)

x_m, y_m = np.meshgrid(np.linspace(-10, 10, 81), np.linspace(0, 10, 41), indexing="ij")
z_m = elevation(doc, x_m, y_m)
print(f"H over the universe: {np.nanmin(z_m):.3f} … {np.nanmax(z_m):.3f} m")
