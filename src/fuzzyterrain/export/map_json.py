"""``map.json``: the fitted model as a small JSON contract other tools read.

Schema (version 1)::

    {"format": "fuzzyterrain.map", "version": 1, "sugeno_order": 0,
     "u_max_m": float, "x_peaks_m": [n_x floats], "y_peaks_m": [n_y floats],
     "elevation_consequents_m": [[n_y floats] × n_x],   # row i = x-MF i, column j = y-MF j
     "reliability_consequents": [[n_y floats] × n_x],   # in [0, 1]
     "v_min": float, "cell_m": float, "training_points": int,
     "elevation_limits_m": [low, high] or null,   # masked elevation also needs low <= H <= high
     "rules": int, "parameters": int, "frame": "X right, Y forward, Z up; origin at the scanner"}

Floats are written with ``repr`` precision, so a save/load round trip is exact.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyterrain._checks import real
from fuzzyterrain._files import atomic_file
from fuzzyterrain.elevation_map import FuzzyElevationMap
from fuzzyterrain.errors import FuzzyTerrainError
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface

__all__ = ["MAP_FORMAT", "MAP_VERSION", "MapFormatError", "load_map", "map_to_dict", "save_map"]

MAP_FORMAT = "fuzzyterrain.map"
MAP_VERSION = 1
FRAME = "X right, Y forward, Z up; origin at the scanner's optical centre; metres"


class MapFormatError(FuzzyTerrainError, ValueError):
    """A ``map.json`` file is malformed."""


def map_to_dict(fuzzy_map: FuzzyElevationMap) -> dict[str, Any]:
    """The ``map.json`` content of a map (JSON-serialisable)."""
    part = fuzzy_map.partition
    x0, x1, y0, y1 = part.bounds_m
    return {
        "format": MAP_FORMAT,
        "version": MAP_VERSION,
        "sugeno_order": 0,
        "frame": FRAME,
        "u_max_m": max(abs(x0), abs(x1), abs(y0), abs(y1)),
        "x_peaks_m": part.x.peaks_m.tolist(),
        "y_peaks_m": part.y.peaks_m.tolist(),
        "elevation_consequents_m": fuzzy_map.elevation_surface.consequents.tolist(),
        "reliability_consequents": fuzzy_map.reliability_surface.consequents.tolist(),
        "v_min": fuzzy_map.v_min,
        "elevation_limits_m": (
            None if fuzzy_map.elevation_limits_m is None else list(fuzzy_map.elevation_limits_m)
        ),
        "cell_m": fuzzy_map.cell_m,
        "training_points": fuzzy_map.training_points,
        "rules": part.n_rules,
        "parameters": part.n_parameters,
    }


def write_json_atomic(path: str | os.PathLike[str], payload: dict[str, Any]) -> Path:
    """Write JSON to ``path`` through a temporary file in the same folder, then rename."""
    p = Path(path)
    text = json.dumps(payload, indent=2, allow_nan=False) + "\n"
    with atomic_file(p) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return p


def save_map(path: str | os.PathLike[str], fuzzy_map: FuzzyElevationMap) -> Path:
    """Write ``map.json`` (atomically). Returns the path."""
    if not isinstance(fuzzy_map, FuzzyElevationMap):
        msg = f"fuzzy_map must be a FuzzyElevationMap, got {type(fuzzy_map).__name__}."
        raise TypeError(msg)
    return write_json_atomic(path, map_to_dict(fuzzy_map))


def _field(data: dict[str, Any], key: str, src: str) -> Any:
    if key not in data:
        msg = f"{src}: missing key {key!r} in a {MAP_FORMAT} file."
        raise MapFormatError(msg)
    return data[key]


def load_map(path: str | os.PathLike[str]) -> FuzzyElevationMap:
    """Read a ``map.json`` written by :func:`save_map`.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    MapFormatError
        If it is not valid JSON of format ``fuzzyterrain.map`` version 1, or its arrays do not fit.
    """
    p = Path(path)
    src = str(p)
    if not p.is_file():
        msg = f"Map file {src!r} does not exist or is not a file."
        raise FileNotFoundError(msg)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        msg = f"{src}: not valid JSON ({exc})."
        raise MapFormatError(msg) from exc
    if not isinstance(data, dict) or data.get("format") != MAP_FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        msg = f"{src}: not a {MAP_FORMAT} file (format = {found!r})."
        raise MapFormatError(msg)
    if _field(data, "version", src) != MAP_VERSION or _field(data, "sugeno_order", src) != 0:
        msg = (
            f"{src}: unsupported version/sugeno_order {data['version']!r}/"
            f"{data['sugeno_order']!r}; expected {MAP_VERSION}/0."
        )
        raise MapFormatError(msg)
    try:
        part = UnevenPartition.from_peaks(
            np.asarray(_field(data, "x_peaks_m", src), dtype=np.float64),
            np.asarray(_field(data, "y_peaks_m", src), dtype=np.float64),
        )
        h = SugenoSurface(
            part, np.asarray(_field(data, "elevation_consequents_m", src), dtype=np.float64)
        )
        v = SugenoSurface(
            part, np.asarray(_field(data, "reliability_consequents", src), dtype=np.float64)
        )
        v_min = float(_field(data, "v_min", src))
        cell = float(data.get("cell_m", 0.1))
        n_train = int(data.get("training_points", 0))
        if not math.isfinite(cell) or cell <= 0:
            msg = f"cell_m must be > 0, got {cell!r}"
            raise ValueError(msg)
        limits = data.get("elevation_limits_m")
        if limits is not None:
            if not isinstance(limits, list) or len(limits) != 2:
                msg = f"elevation_limits_m must be null or [low, high], got {limits!r}"
                raise ValueError(msg)
            limits = (
                real("elevation_limits_m[0]", limits[0]),
                real("elevation_limits_m[1]", limits[1]),
            )
        return FuzzyElevationMap(
            h, v, v_min=v_min, training_points=n_train, cell_m=cell, elevation_limits_m=limits
        )
    except (TypeError, ValueError) as exc:
        if isinstance(exc, MapFormatError):
            raise
        msg = f"{src}: invalid map content ({exc})."
        raise MapFormatError(msg) from exc
