"""fuzzyterrain: fuzzy elevation maps from one ground-based 3D laser scan.

The public API is re-exported here and imported lazily on first use, so ``import fuzzyterrain``
stays fast::

    import fuzzyterrain as ft

    scan = ft.read("scan.npz")  # or a point cloud / ROS bag: ft.read("cloud.pcd")
    result = ft.build_map(scan, ft.MapConfig())  # the paper's setting: ft.MapConfig.paper()
    z = result.map.masked_elevation(x, y)
"""

from __future__ import annotations

import importlib
import logging
from typing import Any

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())

_EXPORTS = {
    "FitWarning": "fuzzyterrain.errors",
    "FuzzyElevationMap": "fuzzyterrain.mapping.elevation_map",
    "FuzzyTerrainError": "fuzzyterrain.errors",
    "FuzzyTerrainWarning": "fuzzyterrain.errors",
    "InputWarning": "fuzzyterrain.errors",
    "MapConfig": "fuzzyterrain.mapping.config",
    "MapFormatError": "fuzzyterrain.errors",
    "MapResult": "fuzzyterrain.mapping.pipeline",
    "MissingDependencyError": "fuzzyterrain.errors",
    "OutputExistsError": "fuzzyterrain.errors",
    "OutputOverlapError": "fuzzyterrain.errors",
    "OutputWriteError": "fuzzyterrain.errors",
    "RangeScan": "fuzzyterrain.scan.range_scan",
    "ScanFormatError": "fuzzyterrain.errors",
    "SugenoSurface": "fuzzyterrain.fuzzy.sugeno",
    "TrainingError": "fuzzyterrain.errors",
    "TransformNotFoundError": "fuzzyterrain.errors",
    "TriangularPartition": "fuzzyterrain.fuzzy.partition",
    "UnevenPartition": "fuzzyterrain.fuzzy.partition",
    "build_map": "fuzzyterrain.mapping.pipeline",
    "evaluate": "fuzzyterrain.mapping.metrics",
    "fit_elevation": "fuzzyterrain.fuzzy.training",
    "fit_reliability": "fuzzyterrain.mapping.reliability",
    "load_map": "fuzzyterrain.export.map_json",
    "occupancy_grid": "fuzzyterrain.mapping.reliability",
    "read": "fuzzyterrain.scan.read",
    "read_scan": "fuzzyterrain.scan.npz",
    "sample_grid": "fuzzyterrain.export.grid",
    "save_map": "fuzzyterrain.export.map_json",
    "spherical_subsample": "fuzzyterrain.subsample.spherical",
    "write_scan": "fuzzyterrain.scan.npz",
}

__all__ = sorted([*_EXPORTS, "__version__"])


_SUBPACKAGES = frozenset(
    {"baselines", "evaluation", "export", "fuzzy", "mapping", "scan", "simulate", "subsample"}
)
"""Reached as attributes too, imported on first use (``fuzzyterrain.simulate.read_ground_truth``
after a plain ``import fuzzyterrain``, as docs/simulation.md writes it)."""


def __getattr__(name: str) -> Any:
    if name in _SUBPACKAGES:
        return importlib.import_module(f"fuzzyterrain.{name}")  # sets the attribute itself
    module = _EXPORTS.get(name)
    if module is None:
        msg = f"module 'fuzzyterrain' has no attribute {name!r}"
        raise AttributeError(msg)
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
