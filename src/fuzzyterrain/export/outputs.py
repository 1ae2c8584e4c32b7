"""The output formats of ``fuzzyterrain map --format …`` and the one function that writes them."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fuzzyterrain.errors import FuzzyTerrainError
from fuzzyterrain.export.grid import MapGrid, write_grid
from fuzzyterrain.export.gridmap import bag_files
from fuzzyterrain.export.map_json import save_map, write_json_atomic
from fuzzyterrain.export.outdir import OutputLayout
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap

__all__ = [
    "DEFAULT_FORMATS",
    "FORMATS",
    "MAP_LAYOUT",
    "SUMMARY_FILE",
    "SUMMARY_FORMAT",
    "check_formats",
    "describe_formats",
    "write_outputs",
    "write_summary",
]

#: format name -> (file or folder written in the output folder, what it is)
FORMATS: dict[str, tuple[str, str]] = {
    "json": ("map.json", "the model (peaks and consequents), the contract other tools read"),
    "grid": ("grid.npz", "elevation, reliability, masked elevation on a regular grid"),
    "png": ("map.png", "3D fuzzy surface, reliability mask and masked map (needs matplotlib)"),
    "geotiff": ("map.tif", "three float32 bands, north = +Y (needs rasterio)"),
    "gridmap": ("map_gridmap", "ROS 2 bag with one grid_map_msgs/GridMap (needs rosbags)"),
    "ply": ("map.ply", "mesh of the reliable surface, reliability per vertex"),
    "obj": ("map.obj", "mesh of the reliable surface"),
}
DEFAULT_FORMATS = ("json", "grid", "png")
SUMMARY_FILE = "summary.json"
SUMMARY_FORMAT = "fuzzyterrain-summary/1"
"""The ``"format"`` of ``summary.json``: what makes a folder an earlier ``map`` output."""

MAP_LAYOUT = OutputLayout(
    marker=SUMMARY_FILE,
    tag=SUMMARY_FORMAT,
    files=frozenset(
        {
            SUMMARY_FILE,
            *(entry for name, (entry, _) in FORMATS.items() if name != "gridmap"),
            *(f"{FORMATS['gridmap'][0]}/{f}" for f in bag_files(FORMATS["gridmap"][0])),
        }
    ),
)
"""Everything ``fuzzyterrain map`` writes into its folder (``force=True`` replaces only that)."""


def check_formats(formats: Sequence[str]) -> tuple[str, ...]:
    """Validate format names and that their optional libraries import (before any work is done).

    Raises
    ------
    ValueError
        For an unknown name (the message lists the known ones).
    FuzzyTerrainError
        When a format's library is missing (with the ``pip install`` hint).
    """
    chosen = tuple(dict.fromkeys(f.strip().lower() for f in formats if f.strip()))
    unknown = [f for f in chosen if f not in FORMATS]
    if unknown or not chosen:
        msg = f"unknown output format(s) {unknown or list(formats)}; choose from {list(FORMATS)}."
        raise ValueError(msg)
    from fuzzyterrain.export.geotiff import geotiff_available
    from fuzzyterrain.export.gridmap import gridmap_available
    from fuzzyterrain.export.plot import plot_available

    needs = {
        "png": (plot_available, "plot"),
        "geotiff": (geotiff_available, "export"),
        "gridmap": (gridmap_available, "export"),
    }
    for name in chosen:
        if name in needs and not needs[name][0]():
            extra = needs[name][1]
            msg = f"format {name!r} needs an optional library: pip install 'fuzzyterrain[{extra}]'."
            raise FuzzyTerrainError(msg)
    return chosen


def write_outputs(
    folder: Path,
    fuzzy_map: FuzzyElevationMap,
    grid: MapGrid,
    formats: Sequence[str],
    *,
    title: str = "",
    frame_id: str = "map",
) -> list[str]:
    """Write the chosen formats into ``folder`` (names from :data:`FORMATS`); returns the names."""
    written = []
    for name in check_formats(formats):
        target = folder / FORMATS[name][0]
        if name == "json":
            save_map(target, fuzzy_map)
        elif name == "grid":
            write_grid(target, grid)
        elif name == "png":
            from fuzzyterrain.export.plot import plot_map

            plot_map(target, grid, title=title)
        elif name == "geotiff":
            from fuzzyterrain.export.geotiff import write_geotiff

            write_geotiff(target, grid, fuzzy_map)
        elif name == "gridmap":
            from fuzzyterrain.export.gridmap import write_gridmap_bag

            write_gridmap_bag(target, grid, frame_id=frame_id)
        else:
            from fuzzyterrain.export.mesh import write_mesh

            write_mesh(target, grid)
        written.append(target.name)
    return written


def write_summary(folder: Path, summary: dict[str, Any]) -> str:
    """Write ``summary.json``, tagged :data:`SUMMARY_FORMAT`, into ``folder``; returns its name."""
    write_json_atomic(folder / SUMMARY_FILE, {"format": SUMMARY_FORMAT, **summary})
    return SUMMARY_FILE


def describe_formats() -> str:
    """One line per format, for ``--help``."""
    return "; ".join(f"{k} ({v[0]})" for k, v in FORMATS.items())
