"""Sample a map.json on a 0.1 m grid and export it as a GeoTIFF (needs the export extra)."""

import sys

import rasterio

import fuzzyterrain as ft
from fuzzyterrain.export.geotiff import write_geotiff
from fuzzyterrain.export.grid import write_grid

fmap = ft.load_map(sys.argv[1] if len(sys.argv) > 1 else "map.json")
grid = ft.sample_grid(fmap, step_m=0.1)  # MapGrid: x_m (n_x,), y_m (n_y,), layers (n_x, n_y)
write_grid("grid.npz", grid)  # the same layers as NPZ
write_geotiff("map.tif", grid, fmap)  # bands: elevation, reliability, masked_elevation

with rasterio.open("map.tif") as tif:
    print(f"map.tif: {tif.width} x {tif.height} pixels, {tif.count} bands {tif.descriptions}")
