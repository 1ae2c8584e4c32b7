"""Gridded samples of a map (``grid.npz``): elevation, reliability and masked elevation."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import spacing
from fuzzyterrain._files import atomic_file, checked_path
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.scan.npz import write_npz

__all__ = ["DEFAULT_GRID_STEP_M", "MapGrid", "check_grid_step", "sample_grid", "write_grid"]

DEFAULT_GRID_STEP_M = 0.1
MAX_NODES = 1e7
"""Largest sampled grid accepted (five float64 layers of 80 MB each)."""


@dataclass(frozen=True, slots=True, eq=False)
class MapGrid:
    """A map sampled on a regular XY grid (``[ix, iy]`` indexing: axis 0 = x, axis 1 = y).

    Attributes
    ----------
    x_m : (n_x,) float64
    y_m : (n_y,) float64
    elevation_m, reliability, masked_elevation_m : (n_x, n_y) float64
    """

    x_m: NDArray[np.float64]
    y_m: NDArray[np.float64]
    elevation_m: NDArray[np.float64]
    reliability: NDArray[np.float64]
    masked_elevation_m: NDArray[np.float64]
    step_m: float


def _axis(lo: float, hi: float, step: float) -> NDArray[np.float64]:
    n = math.floor((hi - lo) / step + 1e-9) + 1
    return np.asarray(np.minimum(lo + np.arange(n) * step, hi), dtype=np.float64)


def check_grid_step(partition: UnevenPartition, step_m: float) -> float:
    """Validate a sampling step for the universe of ``partition`` (before any work is done).

    Raises
    ------
    TypeError
        If ``partition`` is not an :class:`UnevenPartition` or ``step_m`` not a number.
    ValueError
        If ``step_m`` is not in ``(0, shorter side]`` or gives more than ``MAX_NODES`` nodes.
    """
    if not isinstance(partition, UnevenPartition):
        msg = f"partition must be an UnevenPartition, got {type(partition).__name__}."
        raise TypeError(msg)
    return spacing(
        "step_m", step_m, partition.bounds_m, max_count=MAX_NODES, what="grid nodes", nodes=True
    )


def sample_grid(fuzzy_map: FuzzyElevationMap, *, step_m: float = DEFAULT_GRID_STEP_M) -> MapGrid:
    """Sample the map every ``step_m`` from the universe's lower corner (nodes inside it).

    Raises
    ------
    TypeError
        If ``fuzzy_map`` is not a :class:`FuzzyElevationMap` or ``step_m`` not a number.
    ValueError
        As :func:`check_grid_step`.
    """
    if not isinstance(fuzzy_map, FuzzyElevationMap):
        msg = f"fuzzy_map must be a FuzzyElevationMap, got {type(fuzzy_map).__name__}."
        raise TypeError(msg)
    step_m = check_grid_step(fuzzy_map.partition, step_m)
    x0, x1, y0, y1 = fuzzy_map.partition.bounds_m
    xs, ys = _axis(x0, x1, step_m), _axis(y0, y1, step_m)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    z, v = fuzzy_map.elevation_and_reliability(X, Y)
    masked = np.where(fuzzy_map.trusted(z, v), z, np.nan)
    return MapGrid(xs, ys, z, v, masked, float(step_m))


def write_grid(path: str | os.PathLike[str], grid: MapGrid) -> Path:
    """Write ``grid.npz`` with keys ``x_m, y_m, elevation_m, reliability, masked_elevation_m``
    and ``step_m`` (atomically). Returns the path.

    Raises
    ------
    TypeError
        If ``path`` is not a path or ``grid`` not a :class:`MapGrid`.
    ValueError
        If the arrays of ``grid`` do not fit together (see ``export._common.check_grid``).
    """
    from fuzzyterrain.export._common import check_grid  # _common imports this module

    p = checked_path("path", path)
    check_grid(grid)
    with atomic_file(p) as tmp, open(tmp, "wb") as fh:
        write_npz(
            fh,
            {
                "x_m": grid.x_m,
                "y_m": grid.y_m,
                "elevation_m": grid.elevation_m,
                "reliability": grid.reliability,
                "masked_elevation_m": grid.masked_elevation_m,
                "step_m": np.asarray(grid.step_m),
            },
        )
    return p
