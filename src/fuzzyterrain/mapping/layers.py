"""Layers of a map: named quantities over the universe, each with a unit.

A :class:`~fuzzyterrain.mapping.elevation_map.FuzzyElevationMap` is an ordered stack of layers on
one partition: ``"elevation_m"`` (``H``) and ``"reliability"`` (``V``) always, then any extra
ones. A :class:`SurfaceLayer` is a Sugeno surface on the map's partition (saved in ``map.json``);
a :class:`FunctionLayer` is a function of ``(x, y)`` evaluated wherever the map is sampled (a
derived quantity such as a slope; not saved in ``map.json``). Every exporter writes every layer.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain.fuzzy.sugeno import SugenoSurface

__all__ = [
    "MAIN_LAYERS",
    "RESERVED_NAMES",
    "FunctionLayer",
    "Layer",
    "SurfaceLayer",
    "check_layer_name",
]

MAIN_LAYERS = ("elevation_m", "reliability")
"""The two layers every map has, in this order."""
RESERVED_NAMES = frozenset(
    {
        *MAIN_LAYERS,
        "masked_elevation_m",
        "x_m",
        "y_m",
        "step_m",
        "frame",
        "map_from_input",
        "x",
        "y",
        "z",
        "quality",
        "elevation",
        "masked_elevation",
    }
)
"""Names an extra layer cannot take (keys of ``grid.npz``, PLY vertex properties, the GeoTIFF
bands' and GridMap layers' names of the main layers)."""
_NAME_RE = re.compile(r"[a-z][a-z0-9_]{0,63}")


def check_layer_name(name: object, *, extra: bool = True) -> str:
    """``name`` if it can name a layer: lower-case letters, digits and ``_``, starting with a
    letter, at most 64 characters; with ``extra``, not one of :data:`RESERVED_NAMES`.

    Raises
    ------
    TypeError
        If ``name`` is not a str.
    ValueError
        If it breaks these rules.
    """
    if not isinstance(name, str):
        msg = f"layer name must be a str, got {type(name).__name__}."
        raise TypeError(msg)
    if not _NAME_RE.fullmatch(name):
        msg = (
            "layer name must be 1 to 64 lower-case letters, digits and '_', starting with a "
            f"letter (units in the name: _m, _deg), got {name!r}."
        )
        raise ValueError(msg)
    if extra and name in RESERVED_NAMES:
        msg = (
            f"layer name {name!r} is reserved (a key of grid.npz, a PLY property or a main "
            f"layer's name); choose a name not in {sorted(RESERVED_NAMES)}."
        )
        raise ValueError(msg)
    return name


def _check_text(layer: object, *names: str) -> None:
    """Each of ``names`` a str of one line of printable ASCII (it goes into file headers: a PLY
    header is ASCII and ends at a line ``end_header``; GeoTIFF band descriptions, map.json)."""
    for name in names:
        value = getattr(layer, name)
        if not isinstance(value, str):
            msg = f"{name} must be a str, got {type(value).__name__}."
            raise TypeError(msg)
        if not (value.isascii() and value.isprintable()) or len(value) > 200:
            # was: a newline broke map.ply's header, a non-ASCII letter failed its writer
            msg = (
                f"{name} must be one line of printable ASCII (at most 200 characters; 'm/s^2', "
                f"not 'm/s²'), got {value[:80]!r}."
            )
            raise ValueError(msg)


@dataclass(frozen=True, slots=True, eq=False)
class SurfaceLayer:
    """A layer that is a zero-order Sugeno surface on the map's partition.

    Parameters
    ----------
    name : str
        See :func:`check_layer_name`.
    surface : SugenoSurface
        The layer's values; consequents in ``unit``.
    unit : str
        ``"m"``, ``"deg"``, ``""`` (dimensionless), ...
    description : str
        One line, for file metadata.
    """

    name: str
    surface: SugenoSurface
    unit: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        check_layer_name(self.name, extra=False)
        if not isinstance(self.surface, SugenoSurface):
            msg = f"surface must be a SugenoSurface, got {type(self.surface).__name__}."
            raise TypeError(msg)
        _check_text(self, "unit", "description")

    def __call__(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """The layer at ``(x, y)`` (broadcast shape; NaN outside the universe)."""
        return self.surface(x, y)


@dataclass(frozen=True, slots=True, eq=False)
class FunctionLayer:
    """A layer computed by a function of ``(x, y)`` wherever the map is sampled.

    Parameters
    ----------
    name : str
        See :func:`check_layer_name`.
    function : callable ``(x, y) -> values``
        ``x, y`` float64 arrays of one shape, metres; returns an array of that shape.
    unit : str
        ``"m"``, ``"deg"``, ``""`` (dimensionless), ...
    description : str
        One line, for file metadata.
    """

    name: str
    function: Callable[[NDArray[np.float64], NDArray[np.float64]], ArrayLike]
    unit: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        check_layer_name(self.name, extra=False)
        if not callable(self.function):
            msg = f"function must be callable, got {type(self.function).__name__}."
            raise TypeError(msg)
        _check_text(self, "unit", "description")

    def __call__(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """The layer at ``(x, y)`` (broadcast shape).

        Raises
        ------
        ValueError
            If the function returns another shape.
        """
        xx, yy = np.broadcast_arrays(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        )
        out = np.asarray(self.function(xx, yy), dtype=np.float64)
        if out.shape != xx.shape:
            msg = f"layer {self.name!r} must return shape {xx.shape}, got {out.shape}."
            raise ValueError(msg)
        return out


Layer = SurfaceLayer | FunctionLayer
"""One layer of a map."""
