"""Values produced by :func:`fuzzyterrain.evaluation.experiments.run_experiments`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from fuzzyterrain.baselines.qslim import QSlimMesh
    from fuzzyterrain.evaluation.config import ExperimentConfig
    from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap

__all__ = [
    "ExperimentResults",
    "FigureData",
    "ModelResult",
    "ObstacleShare",
    "SceneResult",
    "Spread",
    "spread",
]


@dataclass(frozen=True, slots=True, kw_only=True)
class Spread:
    """Mean and sample standard deviation of one number over seeds.

    Attributes
    ----------
    mean : float or None
        ``None`` when no seed has the number.
    sd : float or None
        Sample standard deviation (``ddof=1``); ``None`` below two values.
    n : int
        Seeds that have the number.
    """

    mean: float | None
    sd: float | None
    n: int


def spread(values: Sequence[float | None]) -> Spread:
    """:class:`Spread` of the finite values among ``values`` (``None`` and NaN are skipped)."""
    v = np.array([x for x in values if x is not None and np.isfinite(x)], dtype=np.float64)
    if v.size == 0:
        return Spread(mean=None, sd=None, n=0)
    sd = float(np.std(v, ddof=1)) if v.size > 1 else None
    return Spread(mean=float(np.mean(v)), sd=sd, n=int(v.size))


@dataclass(frozen=True, slots=True, kw_only=True)
class ModelResult:
    """One model fitted to one scene (a line of Table 1 or Table 2).

    Attributes
    ----------
    scene : str
    method : str
        ``"fuzzy"`` (proposed, the paper's setting), ``"default"`` (proposed, ``MapConfig()``),
        ``"auto_smoothing"`` (the paper's setting with the smoothing chosen by REML, for the
        smoothing check), ``"matched"`` (proposed zero-order model with [23]'s parameter count,
        27 × 14), ``"anfis23"`` (earlier method [23]) or ``"qslim"``.
    key : str
        ``"15x8 p=0.5"``, ``"7x4 p=all"``, ``"default p=0.5"``, ``"15x8 p=0.5 auto"``,
        ``"15x8 [23]"``, ``"qslim 1000"`` …
    rule_grid : str or None
        ``"15x8"`` / ``"7x4"`` for the fuzzy models.
    p : float or None
        Spherical sub-sampling factor (``None``: all points, or not a spherical model).
    training_points : int or None
        Training points in the universe (grid-max points for [23] and QSlim).
    rules, parameters : int or None
    rmse_m : float or None
        RMSE of the model's elevation against the ``rmse_points`` raw points, metres.
    rmse_points : int
        All raw points in the universe, except for QSlim: those inside the mesh footprint.
    outside_points : int
        Raw points in the universe outside the model's footprint (QSlim, a default map with
        another universe), not in the RMSE.
    ground_rmse_m : float or None
        RMSE over the ground points only: the ``rmse_points`` that are not on an obstacle (the
        simulator's ``surface_id`` is 0); ``None`` without ground truth.
    ground_points : int
        Points of the ground RMSE.
    reference_rmse_m : float or None
        QSlim rows: RMSE of the reference fuzzy map (15 × 8, p = 0.5) over the same
        ``rmse_points``, for a like-for-like comparison.
    truth_rmse_m : float or None
        RMSE against the true ground on the reliable, obstacle-free check nodes (``None``
        without ground truth).
    truth_nodes : int
        Check nodes the true-ground RMSE is over.
    time_s : float or None
        Wall time of sub-sampling and training (see :mod:`fuzzyterrain.evaluation.experiments`).
    within_1sd, within_2sd : float or None
        ``"default"`` rows: share of the true-ground check nodes (reliable in this map, away
        from obstacles) whose error lies within ±1σ and ±2σ of ``elevation_std_m``.
    calibration_nodes : int
        Nodes of ``within_1sd`` and ``within_2sd``.
    smoothing : float or None
        Smoothing weight of the fuzzy maps' elevation fit (``None`` for the baselines).
    wild_consequents : int or None
        Proposed models: elevation consequents far outside the training elevations (rules with
        little data, see :func:`fuzzyterrain.mapping.training_checks.wild_consequents`); else
        ``None``.
    quadric_z_scale : float or None
        QSlim rows: scale of ``z`` in the quadric decimation that gave the mesh (see
        :mod:`fuzzyterrain.baselines.qslim`); ``None`` otherwise.
    learning_curve_rmse_m, learning_curve_validation_rmse_m, learning_curve_step : tuple of float
        [23] rows: training RMSE (m), RMSE on the held-out grid-max points (m) and step size of
        every epoch of hybrid learning; else empty.
    status : str
        ``"ok"``, or why the model is missing (e.g. pymeshlab not installed).
    note : str
    """

    scene: str
    method: str
    key: str
    rule_grid: str | None = None
    p: float | None = None
    training_points: int | None = None
    rules: int | None = None
    parameters: int | None = None
    rmse_m: float | None = None
    rmse_points: int = 0
    outside_points: int = 0
    reference_rmse_m: float | None = None
    ground_rmse_m: float | None = None
    ground_points: int = 0
    truth_rmse_m: float | None = None
    truth_nodes: int = 0
    within_1sd: float | None = None
    within_2sd: float | None = None
    calibration_nodes: int = 0
    smoothing: float | None = None
    time_s: float | None = None
    wild_consequents: int | None = None
    quadric_z_scale: float | None = None
    learning_curve_rmse_m: tuple[float, ...] = ()
    learning_curve_validation_rmse_m: tuple[float, ...] = ()
    learning_curve_step: tuple[float, ...] = ()
    status: str = "ok"
    note: str = ""

    @property
    def ok(self) -> bool:
        """Whether the model was fitted."""
        return self.status == "ok"


@dataclass(frozen=True, slots=True, kw_only=True)
class ObstacleShare:
    """Points on obstacles (beams whose ``surface_id >= 1``) among the points in the universe.

    Attributes
    ----------
    p : float
        Spherical sub-sampling factor of the ``"spherical"`` sample.
    cell_m : float
        Grid-max cell of the ``"grid_max"`` sample.
    counts : dict of str to (int, int)
        ``{"raw" | "spherical" | "grid_max": (points on obstacles, points)}``.
    """

    p: float
    cell_m: float
    counts: dict[str, tuple[int, int]]

    def share(self, sample: str) -> float:
        """Fraction of the sample's points that lie on an obstacle (NaN for an empty sample)."""
        on, n = self.counts[sample]
        return on / n if n else float("nan")


@dataclass(frozen=True, slots=True, kw_only=True)
class SceneResult:
    """All models of one scene.

    Attributes
    ----------
    name, source : str
    seed : int or None
        Simulation seed of the scene (``None``: a scan file).
    paper_scene : str or None
        The paper's scene compared with.
    n_returns, raw_points_in_universe : int
    nearest_obstacle_m : float or None
        Horizontal distance to the nearest obstacle (``None``: none or no ground truth).
    has_truth : bool
    truth_nodes : int
        Reliable, obstacle-free check nodes of the true-ground RMSE.
    obstacle_share : ObstacleShare or None
    models : tuple of ModelResult
    """

    name: str
    source: str
    seed: int | None
    paper_scene: str | None
    n_returns: int
    raw_points_in_universe: int
    nearest_obstacle_m: float | None
    has_truth: bool
    truth_nodes: int
    obstacle_share: ObstacleShare | None
    models: tuple[ModelResult, ...]

    def model(self, key: str) -> ModelResult | None:
        """The model with this key, or ``None``."""
        return next((m for m in self.models if m.key == key), None)


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class FigureData:
    """What Figs. 4–7 show, for one scene.

    Attributes
    ----------
    scene : str
    raw_points_m : (n, 3) float64
        Raw points in the universe.
    training_points_m : (m, 3) float64
        Spherical sample p = 0.5 in the universe.
    maps : dict of str to FuzzyElevationMap
        ``"7x4 p=0.1"`` and ``"15x8 p=0.5"``.
    meshes : dict of int to QSlimMesh
        By target face count (empty without pymeshlab).
    """

    scene: str
    raw_points_m: NDArray[np.float64]
    training_points_m: NDArray[np.float64]
    maps: dict[str, FuzzyElevationMap]
    meshes: dict[int, QSlimMesh] = field(default_factory=dict)


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class ExperimentResults:
    """Output of :func:`~fuzzyterrain.evaluation.experiments.run_experiments`.

    ``scenes`` holds one :class:`SceneResult` per scene and seed, seed by seed.
    """

    config: ExperimentConfig
    scenes: tuple[SceneResult, ...]
    figure: FigureData | None
    run_time_s: float

    @property
    def seeds(self) -> tuple[int | None, ...]:
        """The distinct seeds of the scenes, in run order (``(None,)`` for scan files)."""
        return tuple(dict.fromkeys(s.seed for s in self.scenes))

    def by_seed(self, seed: int | None) -> tuple[SceneResult, ...]:
        """The scenes of one seed."""
        return tuple(s for s in self.scenes if s.seed == seed)

    def by_scene(self) -> list[list[SceneResult]]:
        """The scenes grouped by name (one entry per seed), in run order."""
        groups: dict[str, list[SceneResult]] = {}
        for s in self.scenes:
            groups.setdefault(s.name, []).append(s)
        return list(groups.values())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready content (NaN and inf become ``None``; figure arrays are left out)."""
        out: dict[str, Any] = _clean(
            {
                "config": asdict(self.config),
                "seeds": list(self.seeds),
                "run_time_s": self.run_time_s,
                "scenes": [asdict(s) for s in self.scenes],
            }
        )
        return out


def _clean(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, float | np.floating):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value
