"""``map.tif``: the sampled map as a float32 GeoTIFF, one band per layer, written through rasterio.

Layout (format ``fuzzyterrain.geotiff``, version 1)
-------------------------------------------------
- Bands: 1 ``elevation`` (m), 2 ``reliability`` (``[0, 1]``), 3 ``masked_elevation`` (m; the
  elevation where ``V >= v_min``), then one band per extra layer of the grid, named as the layer.
  Each band's description is its name; its unit, if any, is set (``m`` on bands 1, 3).
- nodata: NaN on every band (masked cells, and nodes outside the universe if any).
- Axes: the raster's "east" (columns, left to right) is the map's +X (right) and its "north" (rows,
  bottom to top) the map's +Y (forward), so row 0 is the largest ``y``. Pixel centres are the grid
  nodes: pixel ``(row, col)`` holds node ``(ix, iy) = (col, n_y - 1 - row)``; the affine transform
  is ``(step, 0, x_0 - step/2, 0, -step, y_last + step/2)``; the georeferencing is pixel-is-area.
- CRS: the map frame's ``crs`` when it is a projected CRS in metres: the one a georeferenced
  input file declares (a LAS/LAZ WKT or GeoKeys), kept when the map is in the file's
  coordinates (:func:`~fuzzyterrain.mapping.frame.frame_of`). A declared CRS that is not that
  (geographic, in feet, unreadable) gives an :class:`~fuzzyterrain.errors.InputWarning` and
  none: such a raster would sit in the wrong place on the Earth.
  Otherwise none. The raster lives in the map frame (metres; Z up; origin as ``frame`` in the
  ``FUZZYTERRAIN_RASTER`` tag says), which is not on the Earth. A local engineering CRS
  (``LOCAL_CS``) was tried and dropped: rasterio 1.4's
  ``rio info`` fails on it (it computes lon/lat bounds). Without a CRS GDAL tools still read the
  transform (the raster's unit is the metre); the transform is never the identity, so rasterio
  raises no ``NotGeoreferencedWarning``.
- Tags (default metadata domain, each a JSON string): ``FUZZYTERRAIN_RASTER`` (this layout:
  format, version, bands, step_m, axes, and ``map_frame``: the frame as ``map.json`` writes it)
  and, when the model is given, ``FUZZYTERRAIN_MAP`` — the ``map.json`` contract verbatim (peaks,
  consequents, ``v_min``, its format and version).
- Compression: DEFLATE with the floating-point predictor (lossless).
"""

from __future__ import annotations

import json
import math
import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._text import shortened
from fuzzyterrain.errors import InputWarning
from fuzzyterrain.export._common import atomic_file, check_path, missing_library
from fuzzyterrain.export.grid import MapGrid, check_grid
from fuzzyterrain.export.map_json import map_to_dict
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap

__all__ = [
    "BAND_NAMES",
    "GEOTIFF_FORMAT",
    "GEOTIFF_VERSION",
    "band_names",
    "geotiff_available",
    "raster_bands",
    "write_geotiff",
]

GEOTIFF_FORMAT = "fuzzyterrain.geotiff"
GEOTIFF_VERSION = 1
BAND_NAMES = ("elevation", "reliability", "masked_elevation")
"""The first three bands; the extra layers follow under their own names."""
_SUFFIXES = (".tif", ".tiff")
_MAP_BOUNDS_TOL_M = 1e-9


def _crs(grid: MapGrid) -> Any:
    """The rasterio CRS of the grid's frame if it is a projected CRS in metres, else None (with
    a warning when the frame declares another)."""
    from rasterio.crs import CRS  # rasterio is imported by the caller
    from rasterio.errors import CRSError

    declared = grid.frame.crs
    if declared is None:
        return None
    name = shortened(declared)
    try:
        crs = CRS.from_user_input(declared)
    except CRSError as exc:
        why = f"it cannot be read ({exc})"
    else:
        if crs.is_projected and math.isclose(crs.linear_units_factor[1], 1.0, rel_tol=1e-9):
            return crs
        if crs.is_geographic:
            why = "it is geographic"
        elif not crs.is_projected:
            why = "it is not a projected CRS"
        else:
            why = "its unit is not the metre"
        code = crs.to_string()
        if code.startswith("EPSG:") and code != declared:  # the EPSG code of a WKT
            why += f" ({code})"
    msg = (
        f"the input declares the CRS {name!r}, but {why}, while the map's coordinates are "
        "metres: the GeoTIFF has no CRS."
    )
    warnings.warn(msg, InputWarning, stacklevel=3)
    return None


def geotiff_available() -> bool:
    """Whether rasterio can be imported (``pip install 'fuzzyterrain[export]'``)."""
    try:
        import rasterio  # noqa: F401
    except ImportError:
        return False
    return True


def band_names(grid: MapGrid) -> tuple[str, ...]:
    """The band descriptions: :data:`BAND_NAMES`, then the grid's extra layers by name."""
    check_grid(grid)
    return (*BAND_NAMES, *(g.name for g in grid.extra))


def raster_bands(grid: MapGrid) -> NDArray[np.float32]:
    """Every layer as a ``(n_layers, n_y, n_x)`` float32 array, row 0 = largest ``y``."""
    check_grid(grid)
    layers = [g.values for g in grid.layers.values()]
    return np.stack([np.asarray(a, dtype=np.float32).T[::-1, :] for a in layers])


def _raster_header(grid: MapGrid, crs: Any) -> dict[str, Any]:
    return {
        "format": GEOTIFF_FORMAT,
        "version": GEOTIFF_VERSION,
        "bands": list(band_names(grid)),
        "units": [g.unit for g in grid.layers.values()],
        "step_m": grid.step_m,
        "x_first_m": float(grid.x_m[0]),
        "y_first_m": float(grid.y_m[0]),
        "shape_xy": [int(grid.x_m.size), int(grid.y_m.size)],
        "frame": grid.frame.description,
        "map_frame": grid.frame.as_json(),
        "crs": "none (local map frame, metres)" if crs is None else crs.to_string(),
        "east": "+X (right)",
        "north": "+Y (forward)",
        "pixel_centres": "grid nodes; row 0 = largest y, column 0 = smallest x",
        "nodata": "NaN",
    }


def _check_map_covers(grid: MapGrid, fuzzy_map: object) -> FuzzyElevationMap:
    if not isinstance(fuzzy_map, FuzzyElevationMap):
        msg = f"fuzzy_map must be a FuzzyElevationMap or None, got {type(fuzzy_map).__name__}."
        raise TypeError(msg)
    x0, x1, y0, y1 = fuzzy_map.partition.bounds_m
    tol = _MAP_BOUNDS_TOL_M
    inside = (
        grid.x_m[0] >= x0 - tol
        and grid.x_m[-1] <= x1 + tol
        and grid.y_m[0] >= y0 - tol
        and grid.y_m[-1] <= y1 + tol
    )
    if not inside:
        msg = (
            f"the grid (x in [{grid.x_m[0]:g}, {grid.x_m[-1]:g}] m, y in [{grid.y_m[0]:g}, "
            f"{grid.y_m[-1]:g}] m) is not inside the universe of fuzzy_map "
            f"({x0:g}, {x1:g}, {y0:g}, {y1:g}); pass the map the grid was sampled from."
        )
        raise ValueError(msg)
    return fuzzy_map


def write_geotiff(
    path: str | os.PathLike[str], grid: MapGrid, fuzzy_map: FuzzyElevationMap | None = None
) -> Path:
    """Write the sampled map as a float32 GeoTIFF, one band per layer (layout in the module
    docstring).

    The file is written to a temporary name in the same folder and renamed into place, so a failed
    call leaves no partial file; an existing file at ``path`` is replaced.

    Parameters
    ----------
    path : path-like
        Destination ending in ``.tif`` or ``.tiff``; its folder must exist.
    grid : MapGrid
        The sampled map (:func:`fuzzyterrain.export.grid.sample_grid`); arrays ``(n_x, n_y)``.
    fuzzy_map : FuzzyElevationMap, optional
        The model the grid was sampled from; its parameters go to the ``FUZZYTERRAIN_MAP`` tag.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    TypeError
        If ``grid`` is not a :class:`MapGrid` or ``fuzzy_map`` not a map.
    ValueError
        If the suffix is wrong, the grid is irregular or does not lie inside the map's universe.
    FileNotFoundError
        If the destination folder does not exist.
    FuzzyTerrainError
        If rasterio is not installed.
    OutputWriteError
        If the disk is full or another I/O error stops the write (nothing is left behind).
    """
    p = check_path(path, _SUFFIXES, "GeoTIFF")
    check_grid(grid)
    model = None if fuzzy_map is None else map_to_dict(_check_map_covers(grid, fuzzy_map))
    try:
        from affine import Affine
        from rasterio.io import MemoryFile
    except ImportError as exc:
        raise missing_library("rasterio", "GeoTIFF export", exc) from exc
    crs = _crs(grid)
    tags = {"FUZZYTERRAIN_RASTER": json.dumps(_raster_header(grid, crs), allow_nan=False)}
    if model is not None:
        tags["FUZZYTERRAIN_MAP"] = json.dumps(model, allow_nan=False)

    bands = raster_bands(grid)
    step = float(grid.step_m)
    # Built directly: rasterio.transform.from_origin uses Affine's deprecated ``*`` operator.
    transform = Affine(
        step, 0.0, float(grid.x_m[0]) - step / 2, 0.0, -step, float(grid.y_m[-1]) + step / 2
    )
    profile: dict[str, Any] = {
        "driver": "GTiff",
        "width": bands.shape[2],
        "height": bands.shape[1],
        "count": bands.shape[0],
        "dtype": "float32",
        "crs": crs,
        "transform": transform,
        "nodata": float("nan"),
        "compress": "deflate",
        "predictor": 3,
    }
    # Encoded in memory and written by Python: GDAL reports a failed write to disk (full, file
    # size limit) on stderr only, when the file is closed, and rasterio raises nothing.
    with MemoryFile() as memory:
        with memory.open(**profile) as dst:
            dst.write(bands)
            units = (g.unit for g in grid.layers.values())
            for band, (name, unit) in enumerate(zip(band_names(grid), units, strict=True), 1):
                dst.set_band_description(band, name)
                if unit:
                    dst.set_band_unit(band, unit)
            dst.update_tags(AREA_OR_POINT="Area", **tags)
        encoded = memory.read()
    with atomic_file(p) as tmp:
        tmp.write_bytes(encoded)
    return p
