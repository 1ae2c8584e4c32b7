"""The output formats of ``fuzzyterrain map --format …``: a registry and the function that writes
them.

Each :class:`Export` names its file, its writer and the optional extra it needs; every writer takes
the map and its grid and writes all their layers, so a new layer needs no change here. The grid is
sampled only if a chosen format writes it (``map.json`` holds the model alone), and then once.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fuzzyterrain.errors import FuzzyTerrainError
from fuzzyterrain.export.grid import MapGrid, write_grid
from fuzzyterrain.export.gridmap import bag_files
from fuzzyterrain.export.layout import OutputLayout
from fuzzyterrain.export.map_json import save_map, write_json_atomic
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap

__all__ = [
    "DEFAULT_FORMATS",
    "EXPORTS",
    "FORMATS",
    "MAP_LAYOUT",
    "SUMMARY_FILE",
    "SUMMARY_FORMAT",
    "Export",
    "check_formats",
    "describe_formats",
    "write_outputs",
    "write_summary",
]

GridSource = Callable[[], MapGrid]
"""``grid()``: the sampled map."""
Writer = Callable[[Path, FuzzyElevationMap, GridSource, str], object]
"""``writer(target, fuzzy_map, grid, title)``; ``grid()`` returns the sampled map (sampled on the
first call)."""


@dataclass(frozen=True, slots=True)
class Export:
    """One output format.

    Attributes
    ----------
    file : str
        File (or folder) written in the output folder.
    write : callable ``(target, fuzzy_map, grid, title)``
        Writes ``target``; ``grid()`` gives the sampled map (a writer that needs no grid does not
        call it, and then no grid is sampled).
    description : str
        What it is, for ``--help``.
    extra : str or None
        The pip extra whose library it needs (``pip install 'fuzzyterrain[extra]'``).
    available : callable ``() -> bool`` or None
        Whether that library imports (None: always).
    samples_grid : bool
        Whether ``write`` samples the map on the grid (the grid step then matters).
    """

    file: str
    write: Writer
    description: str
    extra: str | None = None
    available: Callable[[], bool] | None = None
    samples_grid: bool = True


def _json(target: Path, fuzzy_map: FuzzyElevationMap, grid: GridSource, title: str) -> None:
    save_map(target, fuzzy_map)


def _grid(target: Path, fuzzy_map: FuzzyElevationMap, grid: GridSource, title: str) -> None:
    write_grid(target, grid())


def _png(target: Path, fuzzy_map: FuzzyElevationMap, grid: GridSource, title: str) -> None:
    from fuzzyterrain.export.plot import plot_map

    plot_map(target, grid(), title=title)


def _geotiff(target: Path, fuzzy_map: FuzzyElevationMap, grid: GridSource, title: str) -> None:
    from fuzzyterrain.export.geotiff import write_geotiff

    write_geotiff(target, grid(), fuzzy_map)


def _gridmap(target: Path, fuzzy_map: FuzzyElevationMap, grid: GridSource, title: str) -> None:
    from fuzzyterrain.export.gridmap import write_gridmap_bag

    write_gridmap_bag(target, grid())


def _mesh(target: Path, fuzzy_map: FuzzyElevationMap, grid: GridSource, title: str) -> None:
    from fuzzyterrain.export.mesh import write_mesh

    write_mesh(target, grid())


def _plot_available() -> bool:
    from fuzzyterrain.export.plot import plot_available

    return plot_available()


def _geotiff_available() -> bool:
    from fuzzyterrain.export.geotiff import geotiff_available

    return geotiff_available()


def _gridmap_available() -> bool:
    from fuzzyterrain.export.gridmap import gridmap_available

    return gridmap_available()


EXPORTS: dict[str, Export] = {
    "json": Export(
        "map.json",
        _json,
        "the model (peaks, consequents, frame), the contract other tools read",
        samples_grid=False,
    ),
    "grid": Export("grid.npz", _grid, "every layer and the masked elevation on a regular grid"),
    "png": Export(
        "map.png",
        _png,
        "3D fuzzy surface, reliability mask and masked map (needs matplotlib)",
        "plot",
        _plot_available,
    ),
    "geotiff": Export(
        "map.tif",
        _geotiff,
        "one float32 band per layer, north = +Y (needs rasterio)",
        "export",
        _geotiff_available,
    ),
    "gridmap": Export(
        "map_gridmap",
        _gridmap,
        "ROS 2 bag with one grid_map_msgs/GridMap, one layer per layer (needs rosbags)",
        "export",
        _gridmap_available,
    ),
    "ply": Export("map.ply", _mesh, "mesh of the reliable surface, every layer per vertex"),
    "obj": Export("map.obj", _mesh, "mesh of the reliable surface"),
}
"""Format name → :class:`Export`."""
FORMATS: dict[str, tuple[str, str]] = {k: (e.file, e.description) for k, e in EXPORTS.items()}
"""Format name → (file or folder written in the output folder, what it is)."""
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
            *(e.file for name, e in EXPORTS.items() if name != "gridmap"),
            *(f"{EXPORTS['gridmap'].file}/{f}" for f in bag_files(EXPORTS["gridmap"].file)),
        }
    ),
)
"""Everything ``fuzzyterrain map`` writes into its folder (``force=True`` replaces only that)."""


def check_formats(formats: Sequence[str]) -> tuple[str, ...]:
    """Validate format names and that their optional libraries import (before any work is done).

    Raises
    ------
    TypeError
        If ``formats`` is not a sequence of ``str`` (a single ``str`` included: ``["grid"]``).
    ValueError
        For an unknown name (the message lists the known ones), or none.
    FuzzyTerrainError
        When a format's library is missing (with the ``pip install`` hint).
    """
    if isinstance(formats, str) or not isinstance(formats, Sequence):
        msg = (
            "formats must be a sequence of format names (e.g. ['json', 'grid']), "
            f"got {formats!r} ({type(formats).__name__})."
        )
        raise TypeError(msg)
    if not all(isinstance(f, str) for f in formats):
        msg = f"formats must hold format names (str), got {list(formats)!r}."
        raise TypeError(msg)
    chosen = tuple(dict.fromkeys(f.strip().lower() for f in formats if f.strip()))
    if not chosen:
        msg = f"formats must name at least one output format of {list(EXPORTS)}, got {formats!r}."
        raise ValueError(msg)
    unknown = [f for f in chosen if f not in EXPORTS]
    if unknown:
        msg = f"unknown output format(s) {unknown}; choose from {list(EXPORTS)}."
        raise ValueError(msg)
    for name in chosen:
        export = EXPORTS[name]
        if export.available is not None and not export.available():
            msg = (
                f"format {name!r} needs an optional library: "
                f"pip install 'fuzzyterrain[{export.extra}]'."
            )
            raise FuzzyTerrainError(msg)
    return chosen


def write_outputs(
    folder: Path,
    fuzzy_map: FuzzyElevationMap,
    grid: MapGrid | GridSource,
    formats: Sequence[str],
    *,
    title: str = "",
) -> list[str]:
    """Write the chosen formats into ``folder`` (names from :data:`EXPORTS`); returns the names.

    ``grid`` is the sampled map (:func:`~fuzzyterrain.export.grid.sample_grid`) or a function
    that samples it, called once and only if a chosen format writes the grid (``json`` does not).
    The GridMap message's ``frame_id`` is the grid's (``grid.frame.frame_id``).

    Raises
    ------
    TypeError
        If ``grid`` is neither a :class:`~fuzzyterrain.export.grid.MapGrid` nor callable.
    """
    if isinstance(grid, MapGrid):
        given = grid
        once: GridSource = lambda: given  # noqa: E731
    elif callable(grid):
        once = functools.cache(grid)
    else:
        msg = f"grid must be a MapGrid or a function returning one, got {type(grid).__name__}."
        raise TypeError(msg)
    written = []
    for name in check_formats(formats):
        export = EXPORTS[name]
        target = folder / export.file
        export.write(target, fuzzy_map, once, title)
        written.append(target.name)
    return written


def write_summary(folder: Path, summary: dict[str, Any]) -> str:
    """Write ``summary.json``, tagged :data:`SUMMARY_FORMAT`, into ``folder``; returns its name."""
    write_json_atomic(folder / SUMMARY_FILE, {"format": SUMMARY_FORMAT, **summary})
    return SUMMARY_FILE


def describe_formats() -> str:
    """One line per format, for ``--help``."""
    return "; ".join(f"{k} ({e.file})" for k, e in EXPORTS.items())
