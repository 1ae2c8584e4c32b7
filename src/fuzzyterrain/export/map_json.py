"""``map.json``: the fitted model as a small JSON contract other tools read.

Schema (version 2; the keys of version 1 keep their place and meaning, except ``frame``)::

    {"format": "fuzzyterrain.map", "version": 2, "sugeno_order": 0,
     "frame": {"description": str,                  # the frame in words
               "axes": "X right, Y forward, Z up",
               "convention": "paper" | "rep103",    # of the input's (robot) frame
               "frame_id": str,                     # for ROS tools
               "origin": "scanner" | "transform" | "input",
               "scanner_origin_m": [x, y, z],       # the scanner in the map frame
               "scanner_origin_input_m": [x, y, z], # the scanner in the input's coordinates
               "map_from_input": [[4 floats] × 4],  # input coordinates -> map, rigid
               "stamp": {"sec": int, "nanosec": int} or null,  # a bag message's header.stamp
               "crs": str},    # only with one: the file's CRS, the map in its coordinates
     "universe_m": {"x": [low, high], "y": [low, high], "chosen": str},
     "u_max_m": float, "x_peaks_m": [n_x floats], "y_peaks_m": [n_y floats],
     "elevation_consequents_m": [[n_y floats] × n_x],   # row i = x-MF i, column j = y-MF j
     "reliability_consequents": [[n_vy floats] × n_vx],  # in [0, 1]
     "reliability_x_peaks_m": [n_vx floats],     # V's own peaks (absent: V on H's peaks,
     "reliability_y_peaks_m": [n_vy floats],     #   n_vx = n_x, n_vy = n_y)
     "v_min": float, "cell_m": float, "training_points": int,
     "elevation_limits_m": [low, high] or null,   # masked elevation also needs low <= H <= high
     "rules": int, "parameters": int,
     "layers": {name: {"unit": str, "description": str,
                       "consequents": [[n_y floats] × n_x]}}}   # extra surface layers

Version 1 has the same keys without ``universe_m`` and ``layers``, and ``frame`` is the string
``"X right, Y forward, Z up; origin at the scanner's optical centre; metres"``.
Floats are written with ``repr`` precision, so a save/load round trip is exact.

:func:`load_map` reads versions 1 and 2 and is strict: numbers are JSON numbers (not strings or
booleans) and finite; ``version``, ``sugeno_order`` and ``training_points`` are JSON integers;
peaks are strictly increasing (steps of at least
:data:`~fuzzyterrain.fuzzy.partition.MIN_PEAK_GAP_RATIO` of their span, as a partition's) within
``±MAX_PEAK_M``; the
matrices are ``n_x`` rows of ``n_y`` numbers. ``cell_m`` (default 0.1), ``training_points``
(default 0) and ``elevation_limits_m`` (default null) may be absent; ``u_max_m``, ``rules`` and
``parameters`` may be absent but, if present, must agree with the peaks. Version 1: ``frame`` may
be absent but, if present, must be its string. Version 2: ``frame``, ``universe_m`` and
``layers`` may be absent (the default frame, no extra layer); ``reliability_x_peaks_m`` and
``reliability_y_peaks_m`` (both or neither; version 2 only) give ``V`` its own peaks, which must
span the universe of the peaks of ``H``; if present, every key listed above
is required except ``frame``'s ``stamp`` and ``crs`` (absent or null: none) and the informative
``frame`` keys ``description``, ``axes`` and ``scanner_origin_input_m``, which must agree with
the others (the last within ``SCANNER_ORIGIN_TOL_M``), and ``universe_m``'s bounds must agree
with the peaks. Other keys are ignored; duplicate keys are refused. Every problem raises
:class:`MapFormatError` naming the file and the key.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from fuzzyterrain._files import atomic_file, checked_path
from fuzzyterrain.export._map_read import (
    MAP_FORMAT,
    MAP_VERSIONS,
    MAX_PEAK_M,
    load_map,
)
from fuzzyterrain.export._map_v2 import frame_to_json, layers_to_json
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap

__all__ = [
    "MAP_FORMAT",
    "MAP_VERSION",
    "MAP_VERSIONS",
    "MAX_PEAK_M",
    "load_map",
    "map_to_dict",
    "save_map",
]

MAP_VERSION = 2
"""The version :func:`save_map` writes."""


def map_to_dict(fuzzy_map: FuzzyElevationMap) -> dict[str, Any]:
    """The ``map.json`` content of a map (JSON-serialisable)."""
    if not isinstance(fuzzy_map, FuzzyElevationMap):
        msg = f"fuzzy_map must be a FuzzyElevationMap, got {type(fuzzy_map).__name__}."
        raise TypeError(msg)
    part = fuzzy_map.partition
    x0, x1, y0, y1 = part.bounds_m
    return {
        "format": MAP_FORMAT,
        "version": MAP_VERSION,
        "sugeno_order": 0,
        **frame_to_json(fuzzy_map),
        "u_max_m": max(abs(x0), abs(x1), abs(y0), abs(y1)),
        "x_peaks_m": part.x.peaks_m.tolist(),
        "y_peaks_m": part.y.peaks_m.tolist(),
        "elevation_consequents_m": fuzzy_map.elevation_surface.consequents.tolist(),
        "reliability_consequents": fuzzy_map.reliability_surface.consequents.tolist(),
        **_reliability_peaks(fuzzy_map),
        "v_min": fuzzy_map.v_min,
        "elevation_limits_m": (
            None if fuzzy_map.elevation_limits_m is None else list(fuzzy_map.elevation_limits_m)
        ),
        "cell_m": fuzzy_map.cell_m,
        "training_points": fuzzy_map.training_points,
        "rules": part.n_rules,
        "parameters": part.n_parameters,
        "layers": layers_to_json(fuzzy_map),
    }


def _reliability_peaks(fuzzy_map: FuzzyElevationMap) -> dict[str, Any]:
    """``reliability_x_peaks_m`` and ``reliability_y_peaks_m`` when ``V`` has its own peaks."""
    v, h = fuzzy_map.reliability_surface.partition, fuzzy_map.partition
    if v.same_peaks(h):
        return {}
    return {
        "reliability_x_peaks_m": v.x.peaks_m.tolist(),
        "reliability_y_peaks_m": v.y.peaks_m.tolist(),
    }


def write_json_atomic(path: str | os.PathLike[str], payload: dict[str, Any]) -> Path:
    """Write JSON to ``path`` through a temporary file in the same folder, then rename."""
    p = Path(path)
    text = json.dumps(payload, indent=2, allow_nan=False) + "\n"
    with atomic_file(p) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return p


def save_map(path: str | os.PathLike[str], fuzzy_map: FuzzyElevationMap) -> Path:
    """Write ``map.json`` (atomically). Returns the path.

    The file holds ``H``, ``V`` and the surface layers; function layers (the robust fit's
    ``elevation_std_m`` and ``obstacle_height_m``) are not saved: the gridded outputs hold them.

    Raises
    ------
    TypeError
        If ``path`` is not a path or ``fuzzy_map`` not a :class:`FuzzyElevationMap`.
    """
    payload = map_to_dict(fuzzy_map)
    return write_json_atomic(checked_path("path", path), payload)
