"""The output of :func:`~fuzzyterrain.mapping.pipeline.build_map`: the map, what it was trained
on, how it was chosen, and its figures under self-explaining keys (``summary.json``)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fuzzyterrain.fuzzy.robust import GroundFit
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.metrics import Evaluation
from fuzzyterrain.subsample.result import Subsample

if TYPE_CHECKING:
    from fuzzyterrain.fuzzy.structure import StructureSearch

__all__ = ["MapResult", "reliable_area_fraction"]


def reliable_area_fraction(fuzzy_map: FuzzyElevationMap) -> float:
    """Share of the universe where ``V ≥ v_min``: of the centres of the occupancy cells (cells
    of ``cell_m`` tiling the universe, at most 1000 a side)."""
    if not isinstance(fuzzy_map, FuzzyElevationMap):
        msg = f"fuzzy_map must be a FuzzyElevationMap, got {type(fuzzy_map).__name__}."
        raise TypeError(msg)
    x0, x1, y0, y1 = fuzzy_map.partition.bounds_m
    nx, ny = (min(max(round((b - a) / fuzzy_map.cell_m), 1), 1000) for a, b in ((x0, x1), (y0, y1)))
    x = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    y = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
    gx, gy = np.meshgrid(x, y, indexing="ij")
    v = fuzzy_map.reliability(gx.ravel(), gy.ravel())
    return float(np.count_nonzero(v >= fuzzy_map.v_min) / v.size)


@dataclass(frozen=True, slots=True, eq=False)
class MapResult:
    """Output of :func:`build_map`.

    Attributes
    ----------
    map : FuzzyElevationMap
    sample : Subsample
        The sub-sampled points (training points are those of them in the universe).
    evaluation : Evaluation or None
        Errors against all raw points in the universe; ``None`` with ``evaluate=False``.
    config : MapConfig
    timings_s : dict of str to float
        Seconds per stage (see :func:`build_map`).
    wild_consequents : int
        Consequents far outside the training elevations (see
        :func:`~fuzzyterrain.mapping.training_checks.wild_consequents`).
    ground : GroundFit or None
        With ``train="robust"``: per-training-point weights, residuals and obstacle labels (in the
        order of the sample's points in the universe) and the noise scale ``σ``; else ``None``.
    smoothing : float
        The smoothing weight of the elevation fit.
    smoothing_criterion : {"fixed", "reml"}
        How it was chosen.
    universe : str
        How the universe and the cell were chosen (``kind: reason``).
    structure : StructureSearch or None
        The search of ``MapConfig.structure="auto"`` (``None`` for the fixed structure).
    """

    map: FuzzyElevationMap
    sample: Subsample
    evaluation: Evaluation | None
    config: MapConfig
    timings_s: dict[str, float]
    wild_consequents: int = 0
    ground: GroundFit | None = None
    smoothing: float = 0.0
    smoothing_criterion: str = "fixed"
    universe: str = "not recorded"
    structure: StructureSearch | None = None

    def summary(self) -> dict[str, Any]:
        """The paper's figures under self-explaining keys (``summary.json``).

        The evaluation's keys are ``None`` without an evaluation; a robust fit adds
        ``obstacle_points``, ``ground_scale_m``, ``ground_iterations``, ``ground_converged`` and
        ``steep_ground_points``
        (of the final fit). ``smoothing``, ``smoothing_criterion``, ``universe`` (kind and
        reason), ``universe_m`` (its bounds), ``cell_m`` and ``frame`` (convention, origin,
        frame id, the scanner in the map frame, the transform from the input's coordinates)
        record what was chosen; ``reliable_area_fraction`` is the share of the universe where
        ``V ≥ v_min`` (at the centres of the occupancy cells); with
        ``structure="auto"``, ``structure_search`` records the search
        (:meth:`~fuzzyterrain.fuzzy.structure.StructureSearch.summary`).
        """
        ev = self.evaluation
        part = self.map.partition
        reliable_rmse = None if ev is None or math.isnan(ev.reliable_rmse_m) else ev.reliable_rmse_m
        out: dict[str, Any] = {
            "rmse_m": None if ev is None else ev.rmse_m,
            "raw_points_in_universe": None if ev is None else ev.raw_points_in_universe,
            "training_points": self.map.training_points,
            "rules": part.n_rules,
            "rule_grid": f"{part.shape[0]}x{part.shape[1]}",
            "parameters": part.n_parameters,
            "max_abs_error_m": None if ev is None else ev.max_abs_error_m,
            "reliable_rmse_m": reliable_rmse,
            "reliable_raw_points": None if ev is None else ev.reliable_points,
            "subsample_method": self.sample.method,
            "subsampled_points": self.sample.n_points,
            "wild_consequents": self.wild_consequents,
            "smoothing": self.smoothing,
            "smoothing_criterion": self.smoothing_criterion,
            "universe": self.universe,
            "universe_m": {"x": list(part.bounds_m[:2]), "y": list(part.bounds_m[2:])},
            "cell_m": self.map.cell_m,
            "reliable_area_fraction": reliable_area_fraction(self.map),
            "frame": self.map.frame.as_json(),
        }
        if self.ground is not None:
            out["obstacle_points"] = int(np.count_nonzero(self.ground.obstacle))
            out["ground_scale_m"] = self.ground.scale_m
            out["ground_iterations"] = self.ground.iterations
            out["ground_converged"] = self.ground.converged
            steep = self.ground.excluded
            out["steep_ground_points"] = 0 if steep is None else int(np.count_nonzero(steep))
        if self.structure is not None:
            out["structure_search"] = self.structure.summary()
        return {**out, **self.timings_s, "config": asdict(self.config)}
