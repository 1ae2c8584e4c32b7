"""The keys ``map.json`` version 2 adds: ``frame`` (an object), ``universe_m`` and ``layers``.

Writers give JSON values; readers are as strict as :mod:`fuzzyterrain.export._json_fields` and raise
``TypeError``/``ValueError`` with messages naming the key (``'frame'['frame_id']``); the caller
adds the file.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyterrain.export._json_fields import describe, integer, list_of, numbers
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import AXES, MapFrame
from fuzzyterrain.mapping.layers import SurfaceLayer, check_layer_name

__all__ = ["frame_from_json", "frame_to_json", "layers_from_json", "layers_to_json"]

SCANNER_ORIGIN_TOL_M = 1e-6
"""``frame.scanner_origin_input_m`` (informative) must agree with the transform this closely."""
NOT_RECORDED = MapFrame().universe


def frame_to_json(fuzzy_map: FuzzyElevationMap) -> dict[str, Any]:
    """``frame`` and ``universe_m`` of a map."""
    frame = fuzzy_map.frame
    x0, x1, y0, y1 = fuzzy_map.partition.bounds_m
    return {
        "frame": frame.as_json(),
        "universe_m": {"x": [x0, x1], "y": [y0, y1], "chosen": frame.universe},
    }


def layers_to_json(fuzzy_map: FuzzyElevationMap) -> dict[str, Any]:
    """``layers``: the extra surface layers (function layers are not saved)."""
    return {
        layer.name: {
            "unit": layer.unit,
            "description": layer.description,
            "consequents": layer.surface.consequents.tolist(),
        }
        for layer in fuzzy_map.extra_layers
        if isinstance(layer, SurfaceLayer)
    }


def _object(name: str, value: object, keys: tuple[str, ...]) -> dict[str, Any]:
    if not isinstance(value, dict):
        msg = f"{name} must be an object, got {describe(value)}."
        raise TypeError(msg)
    for key in keys:
        if key not in value:
            msg = f"{name} must have the key {key!r}."
            raise ValueError(msg)
    return value


def _text(name: str, value: object) -> str:
    if not isinstance(value, str):
        msg = f"{name} must be a string, got {describe(value)}."
        raise TypeError(msg)
    return value


def _agrees(name: str, data: dict[str, Any], key: str, want: str) -> None:
    if key in data and data[key] != want:
        msg = f"{name}[{key!r}] must be {want!r} (it follows from the other keys), got "
        raise ValueError(msg + f"{describe(data[key])}.")


def _stamp_ns(value: object) -> int | None:
    """The ``frame``'s optional ``stamp`` (absent or null: not known; files written before stamps
    were recorded have none) as nanoseconds."""
    if value is None:
        return None
    s = _object("'frame'['stamp']", value, ("sec", "nanosec"))
    sec = integer("'frame'['stamp']['sec']", s["sec"])
    nanosec = integer("'frame'['stamp']['nanosec']", s["nanosec"])
    if not (0 <= sec < 2**31 and 0 <= nanosec < 10**9):
        msg = (
            f"'frame'['stamp'] must have sec in [0, 2**31) and nanosec in [0, 1e9), got {sec}, "
            f"{nanosec}."
        )
        raise ValueError(msg)
    return sec * 10**9 + nanosec


def frame_from_json(data: dict[str, Any], part: UnevenPartition) -> MapFrame:
    """The :class:`MapFrame` of a version-2 document (its ``frame`` and ``universe_m``, each
    optional; absent: the default frame)."""
    universe = NOT_RECORDED
    if "universe_m" in data:
        u = _object("'universe_m'", data["universe_m"], ("x", "y", "chosen"))
        x0, x1, y0, y1 = part.bounds_m
        for axis, want in (("x", [x0, x1]), ("y", [y0, y1])):
            got = numbers(f"'universe_m'[{axis!r}]", u[axis], 2, "numbers [low, high]")
            if got.tolist() != want:
                msg = f"'universe_m'[{axis!r}] must be {want} (it follows from the peaks), got "
                raise ValueError(msg + f"{got.tolist()}.")
        universe = _text("'universe_m'['chosen']", u["chosen"])
    if "frame" not in data:
        return MapFrame(universe=universe)
    keys = ("convention", "frame_id", "origin", "scanner_origin_m", "map_from_input")
    f = _object("'frame'", data["frame"], keys)
    rows = list_of("'frame'['map_from_input']", f["map_from_input"], 4, "rows")
    matrix = np.array(
        [numbers(f"'frame'['map_from_input'][{i}]", r, 4, "numbers") for i, r in enumerate(rows)]
    )
    origin = numbers("'frame'['scanner_origin_m']", f["scanner_origin_m"], 3, "numbers")
    stamp_ns = _stamp_ns(f.get("stamp"))
    try:
        frame = MapFrame(
            convention=_text("'frame'['convention']", f["convention"]),  # type: ignore[arg-type]
            frame_id=_text("'frame'['frame_id']", f["frame_id"]),
            origin=_text("'frame'['origin']", f["origin"]),  # type: ignore[arg-type]
            scanner_origin_m=origin,
            map_from_input=matrix,
            universe=universe,
            stamp_ns=stamp_ns,
            crs=None if f.get("crs") is None else _text("'frame'['crs']", f["crs"]),
        )
    except ValueError as exc:  # the frame's message does not name the key
        msg = f"'frame': {exc}"
        raise ValueError(msg) from exc
    _agrees("'frame'", f, "description", frame.description)
    _agrees("'frame'", f, "axes", AXES)
    if "scanner_origin_input_m" in f:
        key = "'frame'['scanner_origin_input_m']"
        given = numbers(key, f["scanner_origin_input_m"], 3, "numbers")
        implied = frame.scanner_origin_input_m
        if not np.allclose(given, implied, rtol=0.0, atol=SCANNER_ORIGIN_TOL_M):
            msg = f"{key} must be {implied.tolist()} (it follows from the transform), got "
            raise ValueError(msg + f"{given.tolist()}.")
    return frame


def layers_from_json(data: dict[str, Any], part: UnevenPartition) -> tuple[SurfaceLayer, ...]:
    """The extra surface layers of a version-2 document (``layers``, optional)."""
    if "layers" not in data:
        return ()
    layers = _object("'layers'", data["layers"], ())
    out = []
    for name, entry in layers.items():
        key = f"'layers'[{name!r}]"
        try:
            check_layer_name(name)
        except ValueError as exc:
            msg = f"'layers': {exc}"
            raise ValueError(msg) from exc
        e = _object(key, entry, ("unit", "description", "consequents"))
        rows = list_of(f"{key}['consequents']", e["consequents"], part.shape[0], "rows")
        consequents = np.array(
            [
                numbers(f"{key}['consequents'][{i}]", r, part.shape[1], "numbers")
                for i, r in enumerate(rows)
            ]
        ).reshape(part.shape)
        try:
            surface = SugenoSurface(part, consequents)
        except ValueError as exc:
            msg = f"{key}: {exc}"
            raise ValueError(msg) from exc
        unit = _text(f"{key}['unit']", e["unit"])
        text = _text(f"{key}['description']", e["description"])
        try:
            out.append(SurfaceLayer(name, surface, unit, text))
        except ValueError as exc:  # a unit of several lines or not ASCII
            msg = f"{key}: {exc}"
            raise ValueError(msg) from exc
    return tuple(out)
