"""Gridded samples of a map (``grid.npz``): elevation, reliability, masked elevation and every
extra layer of the map."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import real, spacing
from fuzzyterrain._files import atomic_file, checked_path
from fuzzyterrain.fuzzy.partition import UnevenPartition, checked_partition
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import MapFrame
from fuzzyterrain.mapping.layers import check_layer_name
from fuzzyterrain.scan.npz import write_npz

_STEP_RTOL = 1e-6  # tolerance of the equal axis spacing check
_MAX_ROUNDING_SHARE = 0.01  # largest rounding of an axis's coordinates, as a share of the step

__all__ = [
    "DEFAULT_GRID_STEP_M",
    "GridValues",
    "MapGrid",
    "check_grid",
    "check_grid_step",
    "sample_grid",
    "write_grid",
]

DEFAULT_GRID_STEP_M = 0.1
MAX_NODES = 1e7
"""Largest sampled grid accepted (five float64 layers of 80 MB each)."""


@dataclass(frozen=True, slots=True, eq=False)
class GridValues:
    """One sampled layer: ``values`` ``(n_x, n_y)`` float64 in ``unit``, with a description."""

    name: str
    values: NDArray[np.float64]
    unit: str = ""
    description: str = ""


_MAIN = (
    ("elevation_m", "m", "fuzzy elevation H"),
    ("reliability", "", "reliability V in [0, 1]"),
    ("masked_elevation_m", "m", "H where trusted (V >= v_min, within the limits), else NaN"),
)


@dataclass(frozen=True, slots=True, eq=False)
class MapGrid:
    """A map sampled on a regular XY grid (``[ix, iy]`` indexing: axis 0 = x, axis 1 = y).

    Attributes
    ----------
    x_m : (n_x,) float64
    y_m : (n_y,) float64
    elevation_m, reliability, masked_elevation_m : (n_x, n_y) float64
    step_m : float
    extra : tuple of GridValues
        The map's extra layers, ``(n_x, n_y)`` each (see :attr:`layers`).
    frame : MapFrame
        The map's frame.
    """

    x_m: NDArray[np.float64]
    y_m: NDArray[np.float64]
    elevation_m: NDArray[np.float64]
    reliability: NDArray[np.float64]
    masked_elevation_m: NDArray[np.float64]
    step_m: float
    extra: tuple[GridValues, ...] = ()
    frame: MapFrame = field(default_factory=MapFrame)

    @property
    def layers(self) -> Mapping[str, GridValues]:
        """Every layer by name: ``elevation_m``, ``reliability``, ``masked_elevation_m``, then the
        extra ones."""
        main = [GridValues(n, getattr(self, n), unit, text) for n, unit, text in _MAIN]
        return MappingProxyType({g.name: g for g in (*main, *self.extra)})


def _axis(lo: float, hi: float, step: float) -> NDArray[np.float64]:
    n = math.floor((hi - lo) / step + 1e-9) + 1
    return np.asarray(np.minimum(lo + np.arange(n) * step, hi), dtype=np.float64)


def check_grid_step(partition: UnevenPartition, step_m: float, *, name: str = "step_m") -> float:
    """Validate a sampling step for the universe of ``partition`` (before any work is done);
    messages call it ``name`` (a command-line tool passes its option, ``"--grid-step"``).

    Raises
    ------
    TypeError
        If ``partition`` is not an :class:`UnevenPartition`, ``step_m`` not a number or ``name``
        not a str.
    ValueError
        If ``step_m`` is not in ``(0, shorter side]`` or gives more than ``MAX_NODES`` nodes.
    """
    checked_partition(partition)
    if not isinstance(name, str):
        msg = f"name must be a str, got {type(name).__name__}."
        raise TypeError(msg)
    return spacing(
        name, step_m, partition.bounds_m, max_count=MAX_NODES, what="grid nodes", nodes=True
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
    values = fuzzy_map.sample(X, Y)
    extra = tuple(
        GridValues(layer.name, values[layer.name], layer.unit, layer.description)
        for layer in fuzzy_map.extra_layers
    )
    z, v, masked = (values[name] for name, _, _ in _MAIN)
    return MapGrid(xs, ys, z, v, masked, float(step_m), extra=extra, frame=fuzzy_map.frame)


def write_grid(path: str | os.PathLike[str], grid: MapGrid) -> Path:
    """Write ``grid.npz`` with keys ``x_m, y_m, step_m``, one per layer, named as the layer
    (``elevation_m, reliability, masked_elevation_m``, then the extra ones), and the frame:
    ``frame`` (a JSON string, ``map.json``'s ``frame`` object: :meth:`MapFrame.as_json`) and
    ``map_from_input`` (4 × 4), atomically. Returns the path.

    Raises
    ------
    TypeError
        If ``path`` is not a path or ``grid`` not a :class:`MapGrid`.
    ValueError
        If the arrays of ``grid`` do not fit together (see :func:`check_grid`).
    """

    p = checked_path("path", path)
    check_grid(grid)
    with atomic_file(p) as tmp, open(tmp, "wb") as fh:
        layers = {name: g.values for name, g in grid.layers.items()}
        frame = np.asarray(json.dumps(grid.frame.as_json(), allow_nan=False))
        write_npz(
            fh,
            {
                "x_m": grid.x_m,
                "y_m": grid.y_m,
                **layers,
                "step_m": np.asarray(grid.step_m),
                "frame": frame,
                "map_from_input": grid.frame.map_from_input,
            },
        )
    return p


def check_grid(grid: object) -> MapGrid:
    """Check that ``grid`` is a regular :class:`MapGrid` with at least 2 × 2 nodes.

    Raises
    ------
    TypeError
        If ``grid`` is not a :class:`MapGrid`, its extra layers not ``GridValues`` or its frame
        not a ``MapFrame``.
    ValueError
        If its arrays do not have shapes ``(n_x,)``, ``(n_y,)`` and ``(n_x, n_y)``, its axes are not
        finite and equally spaced by ``step_m``, it has fewer than 2 nodes along an axis, its
        reliability leaves ``[0, 1]``, or an extra layer's name is invalid or taken.
    """
    if not isinstance(grid, MapGrid):
        msg = f"grid must be a MapGrid (see sample_grid), got {type(grid).__name__}."
        raise TypeError(msg)
    step = real("grid.step_m", grid.step_m, lo=0.0, lo_open=True)
    sizes = []
    for name in ("x_m", "y_m"):
        axis = _numeric(f"grid.{name}", getattr(grid, name))
        if axis.ndim != 1 or axis.size < 2:
            msg = f"grid.{name} must have shape (n,) with n >= 2, got {axis.shape}."
            raise ValueError(msg)
        spaced = f"grid.{name} must be finite and equally spaced by step_m = {step:g} m."
        if not np.all(np.isfinite(axis)):
            raise ValueError(spaced)
        d = np.diff(axis.astype(np.float64))
        # the axis's own rounding on top: a difference of two coordinates is off by at most one
        # unit in the last place of the largest (float32: 6e-8 of it); an axis whose last place
        # exceeds 1 % of the step cannot hold it and is refused
        rounding = 0.0  # integer axes are exact
        if axis.dtype.kind == "f":
            rounding = float(np.spacing(np.abs(axis).max()))
        if rounding > _MAX_ROUNDING_SHARE * step:
            msg = (
                f"grid.{name} ({axis.dtype}) resolves its coordinates only to {rounding:.2g} m, "
                f"more than {_MAX_ROUNDING_SHARE:.0%} of step_m = {step:g} m; use float64 axes."
            )
            raise ValueError(msg)
        if not np.allclose(d, step, rtol=_STEP_RTOL, atol=rounding):
            raise ValueError(spaced)
        sizes.append(axis.size)
    shape = (sizes[0], sizes[1])
    for name in ("elevation_m", "reliability", "masked_elevation_m"):
        got = np.shape(_numeric(f"grid.{name}", getattr(grid, name)))
        if got != shape:
            msg = f"grid.{name} must have shape (n_x, n_y) = {shape}, got {got}."
            raise ValueError(msg)
    v = np.asarray(grid.reliability)
    outside = np.count_nonzero((v < 0) | (v > 1))  # NaN compares false: allowed (no value)
    if outside:  # was: written as it was
        msg = f"grid.reliability must lie in [0, 1]; {outside} of {v.size} nodes do not."
        raise ValueError(msg)
    if not isinstance(grid.extra, tuple) or not all(isinstance(g, GridValues) for g in grid.extra):
        msg = f"grid.extra must be a tuple of GridValues, got {grid.extra!r}."
        raise TypeError(msg)
    if len(grid.layers) != 3 + len(grid.extra):
        msg = f"grid.extra must have distinct names, got {[g.name for g in grid.extra]}."
        raise ValueError(msg)
    for g in grid.extra:
        check_layer_name(g.name)
        if np.shape(_numeric(f"grid layer {g.name!r}", g.values)) != shape:
            got = np.shape(g.values)
            msg = f"grid layer {g.name!r} must have shape (n_x, n_y) = {shape}, got {got}."
            raise ValueError(msg)
    if not isinstance(grid.frame, MapFrame):
        msg = f"grid.frame must be a MapFrame, got {type(grid.frame).__name__}."
        raise TypeError(msg)
    return grid


def _numeric(name: str, values: object) -> NDArray[Any]:
    """``values`` itself, if it is a numpy array of real numbers (no copy)."""
    if not isinstance(values, np.ndarray) or values.dtype.kind not in "fiu":
        got = values.dtype if isinstance(values, np.ndarray) else type(values).__name__
        msg = f"{name} must be a numpy array of real numbers, got {got}."
        raise TypeError(msg)
    return values
