"""Reading ``map.json``: :func:`load_map` and its checks (the rules are in the docstring of
:mod:`fuzzyterrain.export.map_json`)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._files import checked_path, existing_input
from fuzzyterrain._limits import MAX_COORDINATE_M
from fuzzyterrain.errors import MapFormatError
from fuzzyterrain.export._json_fields import describe, integer, list_of, number, numbers, read_json
from fuzzyterrain.export._map_v2 import frame_from_json, layers_from_json
from fuzzyterrain.fuzzy.partition import MIN_PEAK_GAP_RATIO, UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import MapFrame

__all__ = ["MAP_FORMAT", "MAP_VERSIONS", "MAX_PEAK_M", "load_map"]

MAP_FORMAT = "fuzzyterrain.map"
MAP_VERSIONS = (1, 2)
"""The versions :func:`load_map` reads."""
FRAME_V1 = "X right, Y forward, Z up; origin at the scanner's optical centre; metres"
MAX_PEAK_M = MAX_COORDINATE_M
"""Largest ``|peak|`` accepted in a file: that of a point's coordinate (a map in UTM coordinates,
northings up to 1e7 m, is read back)."""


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


def _peaks(data: dict[str, Any], key: str) -> NDArray[np.float64]:
    peaks = numbers(repr(key), data[key], None, "numbers")
    if peaks.size < 2:
        msg = f"{key!r} must hold at least 2 peaks, got {peaks.size}."
        raise ValueError(msg)
    if np.abs(peaks).max() > MAX_PEAK_M:
        msg = f"{key!r} must lie within ±{MAX_PEAK_M:g} m, got {np.abs(peaks).max():g}."
        raise ValueError(msg)
    gaps, span = np.diff(peaks), float(peaks[-1] - peaks[0])
    bad = np.flatnonzero(~(gaps > 0) | (gaps < MIN_PEAK_GAP_RATIO * span))
    if bad.size:  # the partition's own rule: a map it built is read back
        i = int(bad[0]) + 1
        msg = (
            f"{key!r} must be strictly increasing in steps of at least {MIN_PEAK_GAP_RATIO:g} of "
            f"their span ({span:g} m), got {float(peaks[i])!r} after {float(peaks[i - 1])!r}."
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
    """Read a ``map.json`` written by :func:`~fuzzyterrain.export.map_json.save_map` (the rules are
    in the docstring of :mod:`fuzzyterrain.export.map_json`).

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
    existing_input(p, "Map file")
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
