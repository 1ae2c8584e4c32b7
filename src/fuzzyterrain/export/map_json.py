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
               "map_from_input": [[4 floats] × 4]}, # input coordinates -> map, rigid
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
peaks are strictly increasing (steps of at least ``MIN_PEAK_GAP_M``) within ``±MAX_PEAK_M``; the
matrices are ``n_x`` rows of ``n_y`` numbers. ``cell_m`` (default 0.1), ``training_points``
(default 0) and ``elevation_limits_m`` (default null) may be absent; ``u_max_m``, ``rules`` and
``parameters`` may be absent but, if present, must agree with the peaks. Version 1: ``frame`` may
be absent but, if present, must be its string. Version 2: ``frame``, ``universe_m`` and
``layers`` may be absent (the default frame, no extra layer); ``reliability_x_peaks_m`` and
``reliability_y_peaks_m`` (both or neither; version 2 only) give ``V`` its own peaks, which must
span the universe of the peaks of ``H``; if present, every key listed above
is required except the informative ``frame`` keys ``description``, ``axes`` and
``scanner_origin_input_m``, which must agree with the others (the last within
``SCANNER_ORIGIN_TOL_M``), and ``universe_m``'s bounds must agree with the peaks. Other keys are
ignored; duplicate keys are refused. Every problem raises :class:`MapFormatError` naming the file
and the key.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._files import atomic_file, checked_path
from fuzzyterrain.errors import MapFormatError
from fuzzyterrain.export._json_fields import describe, integer, list_of, number, numbers, read_json
from fuzzyterrain.export._map_v2 import (
    frame_from_json,
    frame_to_json,
    layers_from_json,
    layers_to_json,
)
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import MapFrame

__all__ = [
    "MAP_FORMAT",
    "MAP_VERSION",
    "MAP_VERSIONS",
    "MAX_PEAK_M",
    "MIN_PEAK_GAP_M",
    "load_map",
    "map_to_dict",
    "save_map",
]

MAP_FORMAT = "fuzzyterrain.map"
MAP_VERSION = 2
"""The version :func:`save_map` writes."""
MAP_VERSIONS = (1, 2)
"""The versions :func:`load_map` reads."""
FRAME_V1 = "X right, Y forward, Z up; origin at the scanner's optical centre; metres"
MAX_PEAK_M = 1e6
"""Largest ``|peak|`` accepted in a file (the limit of ``u_max_m`` elsewhere)."""
MIN_PEAK_GAP_M = 1e-9
"""Smallest distance between adjacent peaks accepted in a file."""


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
    if np.array_equal(v.x.peaks_m, h.x.peaks_m) and np.array_equal(v.y.peaks_m, h.y.peaks_m):
        return {}
    return {
        "reliability_x_peaks_m": v.x.peaks_m.tolist(),
        "reliability_y_peaks_m": v.y.peaks_m.tolist(),
    }


def _reliability_partition(data: dict[str, Any], part: UnevenPartition) -> UnevenPartition:
    """``V``'s partition: its own peaks (version 2, both keys) or ``H``'s."""
    keys = ("reliability_x_peaks_m", "reliability_y_peaks_m")
    given = [key in data for key in keys]
    if not any(given):
        return part
    if not all(given) or data["version"] != 2:
        msg = f"{keys[0]!r} and {keys[1]!r} must be given together, in version 2 only."
        raise ValueError(msg)
    own = UnevenPartition.from_peaks(_peaks(data, keys[0]), _peaks(data, keys[1]))
    if own.bounds_m != part.bounds_m:
        msg = (
            f"{keys[0]!r} and {keys[1]!r} must span the universe {part.bounds_m} of the peaks, "
            f"got {own.bounds_m}."
        )
        raise ValueError(msg)
    return own


def write_json_atomic(path: str | os.PathLike[str], payload: dict[str, Any]) -> Path:
    """Write JSON to ``path`` through a temporary file in the same folder, then rename."""
    p = Path(path)
    text = json.dumps(payload, indent=2, allow_nan=False) + "\n"
    with atomic_file(p) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return p


def save_map(path: str | os.PathLike[str], fuzzy_map: FuzzyElevationMap) -> Path:
    """Write ``map.json`` (atomically). Returns the path.

    Raises
    ------
    TypeError
        If ``path`` is not a path or ``fuzzy_map`` not a :class:`FuzzyElevationMap`.
    """
    payload = map_to_dict(fuzzy_map)
    return write_json_atomic(checked_path("path", path), payload)


def _peaks(data: dict[str, Any], key: str) -> NDArray[np.float64]:
    peaks = numbers(repr(key), data[key], None, "numbers")
    if peaks.size < 2:
        msg = f"{key!r} must hold at least 2 peaks, got {peaks.size}."
        raise ValueError(msg)
    if np.abs(peaks).max() > MAX_PEAK_M:
        msg = f"{key!r} must lie within ±{MAX_PEAK_M:g} m, got {np.abs(peaks).max():g}."
        raise ValueError(msg)
    bad = np.flatnonzero(np.diff(peaks) < MIN_PEAK_GAP_M)
    if bad.size:
        i = int(bad[0]) + 1
        msg = (
            f"{key!r} must be strictly increasing in steps of at least {MIN_PEAK_GAP_M:g} m, "
            f"got {peaks[i]!r} after {peaks[i - 1]!r}."
        )
        raise ValueError(msg)
    return peaks


def _matrix(data: dict[str, Any], key: str, shape: tuple[int, int]) -> NDArray[np.float64]:
    rows = list_of(repr(key), data[key], shape[0], "rows (one per x peak)")
    return np.array(
        [
            numbers(f"{key!r}[{i}]", r, shape[1], "numbers (one per y peak)")
            for i, r in enumerate(rows)
        ],
        dtype=np.float64,
    ).reshape(shape)


def _surface(part: UnevenPartition, data: dict[str, Any], key: str) -> SugenoSurface:
    consequents = _matrix(data, key, part.shape)
    try:
        return SugenoSurface(part, consequents)
    except ValueError as exc:  # magnitude; the surface's message does not name the key
        msg = f"{key!r}: {exc}"
        raise ValueError(msg) from exc


def _agrees(
    data: dict[str, Any], key: str, want: object, types: tuple[type, ...], why: str
) -> None:
    """An informative key, if present, must equal what the model implies."""
    if key in data and not (type(data[key]) in types and data[key] == want):
        msg = f"{key!r} must be {want!r} ({why}), got {describe(data[key])}."
        raise ValueError(msg)


def _read_json(p: Path) -> object:
    try:
        return read_json(p)
    except ValueError as exc:
        msg = f"{p}: {exc}"
        raise MapFormatError(msg) from exc


_REQUIRED = (
    "version",
    "sugeno_order",
    "x_peaks_m",
    "y_peaks_m",
    "elevation_consequents_m",
    "reliability_consequents",
    "v_min",
)


def _header(data: object, src: str) -> dict[str, Any]:
    """The top-level object, checked for format, version and required keys."""
    if not isinstance(data, dict):
        msg = f"{src}: not a {MAP_FORMAT} file (the top level is {describe(data)}, not an object)."
        raise MapFormatError(msg)
    if data.get("format") != MAP_FORMAT:
        found = f"'format' is {describe(data['format'])}" if "format" in data else "no 'format'"
        msg = f"{src}: not a {MAP_FORMAT} file ({found})."
        raise MapFormatError(msg)
    for key in _REQUIRED:
        if key not in data:
            msg = f"{src}: missing key {key!r} in a {MAP_FORMAT} file."
            raise MapFormatError(msg)
        wants = {"version": MAP_VERSIONS, "sugeno_order": (0,)}.get(key)
        got = data[key]
        if wants is not None and (
            isinstance(got, bool) or not isinstance(got, int) or got not in wants
        ):
            expected = " or ".join(map(str, wants))
            msg = f"{src}: unsupported {key} ({key!r} is {describe(got)}); expected {expected}."
            raise MapFormatError(msg)
    return data


def load_map(path: str | os.PathLike[str]) -> FuzzyElevationMap:
    """Read a ``map.json`` written by :func:`save_map` (the rules are in the module docstring).

    Raises
    ------
    TypeError
        If ``path`` is not a str or path-like.
    FileNotFoundError
        If the file does not exist.
    MapFormatError
        If it is not valid JSON of format ``fuzzyterrain.map`` version 1 or 2, or a key has the
        wrong type or value, or the arrays do not fit (the message names the file and the key).
    """
    p = checked_path("path", path)
    src = str(p)
    if not p.is_file():
        msg = f"Map file {src!r} does not exist or is not a file."
        raise FileNotFoundError(msg)
    data = _header(_read_json(p), src)
    try:
        part = UnevenPartition.from_peaks(_peaks(data, "x_peaks_m"), _peaks(data, "y_peaks_m"))
        h = _surface(part, data, "elevation_consequents_m")
        v = _surface(_reliability_partition(data, part), data, "reliability_consequents")
        limits = data.get("elevation_limits_m")
        if limits is not None:
            low, high = numbers("'elevation_limits_m'", limits, 2, "numbers [low, high] or null")
            limits = (float(low), float(high))
        v2 = data["version"] == 2
        fuzzy_map = FuzzyElevationMap(
            h,
            v,
            v_min=number("'v_min'", data["v_min"]),
            training_points=integer("'training_points'", data.get("training_points", 0)),
            cell_m=number("'cell_m'", data.get("cell_m", 0.1)),
            elevation_limits_m=limits,
            extra_layers=layers_from_json(data, part) if v2 else (),
            frame=frame_from_json(data, part) if v2 else MapFrame(),
        )
        x0, x1, y0, y1 = part.bounds_m
        peaks = "it follows from the peaks"
        if not v2:
            _agrees(data, "frame", FRAME_V1, (str,), f"the frame of {MAP_FORMAT} version 1")
        _agrees(data, "u_max_m", max(abs(x0), abs(x1), abs(y0), abs(y1)), (int, float), peaks)
        _agrees(data, "rules", part.n_rules, (int,), peaks)
        _agrees(data, "parameters", part.n_parameters, (int,), peaks)
    except (TypeError, ValueError) as exc:
        msg = f"{src}: {exc}"
        raise MapFormatError(msg) from exc
    return fuzzy_map
