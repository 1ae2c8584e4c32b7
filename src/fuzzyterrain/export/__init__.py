"""Export of fitted maps: JSON, grids, images, GeoTIFF, GridMap, meshes."""
