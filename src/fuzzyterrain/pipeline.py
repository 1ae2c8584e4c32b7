"""The whole method in one call: sub-sample, fit ``H``, fit ``V``, evaluate — with stage timings."""

from __future__ import annotations

import logging
import math
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import integer, real
from fuzzyterrain.elevation_map import DEFAULT_V_MIN, FuzzyElevationMap
from fuzzyterrain.errors import ScanFormatError, TrainingError
from fuzzyterrain.fuzzy.hybrid import fit_elevation_hybrid
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.training import DEFAULT_RIDGE, fit_elevation
from fuzzyterrain.metrics import Evaluation, evaluate_inside
from fuzzyterrain.reliability import DEFAULT_CELL_M, check_cell_m, fit_reliability
from fuzzyterrain.scan.range_scan import RangeScan, points_in_box
from fuzzyterrain.subsample.result import Subsample
from fuzzyterrain.subsample.spherical import spherical_subsample

log = logging.getLogger(__name__)

__all__ = ["TRAIN_METHODS", "MapConfig", "MapResult", "build_map", "universe_points"]

TRAIN_METHODS = ("lse", "hybrid")


@dataclass(frozen=True, slots=True, kw_only=True)
class MapConfig:
    """Settings of :func:`build_map` (defaults: the paper's 15 × 8 rules, p = 0.5).

    Parameters
    ----------
    k : int, default 7
        MFs on each side of 0: ``(2k+1) × (k+1)`` rules.
    r : float, default 1.3
        Expansion ratio of the uneven partition (> 1).
    u_max_m : float, default 10
        Universe ``x ∈ [-u_max, u_max]``, ``y ∈ [0, u_max]``, metres.
    p : float or None, default 0.5
        Spherical sub-sampling factor in ``(0, 1]``; ``None`` trains on all raw points.
    cell_m : float, default 0.1
        Occupancy cell of the reliability mask, metres.
    v_min : float, default 0.1
        Reliability threshold of the masked elevation.
    smoothing : float, default 0
        Laplacian smoothness weight of the elevation fit.
    ridge : float, default 1e-6
        Ridge weight of both fits (MATLAB ``anfis``'s LSE).
    train : {"lse", "hybrid"}, default "lse"
        ``"lse"``: exact least squares with the fixed peaks of eq. 3 (the paper's setting);
        ``"hybrid"``: ANFIS hybrid learning that also moves the interior peaks (MATLAB step rules),
        keeping the partition an SFP; the reliability mask uses the moved peaks.
    epochs : int, default 10
        Epochs of hybrid learning.
    """

    k: int = 7
    r: float = 1.3
    u_max_m: float = 10.0
    p: float | None = 0.5
    cell_m: float = DEFAULT_CELL_M
    v_min: float = DEFAULT_V_MIN
    smoothing: float = 0.0
    ridge: float = DEFAULT_RIDGE
    train: str = "lse"
    epochs: int = 10

    def __post_init__(self) -> None:
        if self.train not in TRAIN_METHODS:
            msg = f"train must be one of {list(TRAIN_METHODS)}, got {self.train!r}."
            raise ValueError(msg)
        integer("epochs", self.epochs, lo=1, hi=10_000)
        part = self.partition()  # validates k, r, u_max_m
        if self.p is not None:
            real("p (0 < p <= 1, or None for all points)", self.p, lo=0.0, lo_open=True, hi=1.0)
        real("smoothing", self.smoothing, lo=0.0)
        real("ridge", self.ridge, lo=0.0)
        real("v_min", self.v_min, lo=0.0, hi=1.0)
        check_cell_m(part, self.cell_m)

    def partition(self) -> UnevenPartition:
        """The rule structure of these settings."""
        return UnevenPartition.geometric(k=self.k, r=self.r, u_max_m=self.u_max_m)


@dataclass(frozen=True, slots=True, eq=False)
class MapResult:
    """Output of :func:`build_map`."""

    map: FuzzyElevationMap
    sample: Subsample
    evaluation: Evaluation
    config: MapConfig
    timings_s: dict[str, float]
    wild_consequents: int = 0
    """Consequents far outside the training elevations (see :func:`wild_consequents`)."""

    def summary(self) -> dict[str, Any]:
        """The paper's figures under self-explaining keys (``summary.json``)."""
        ev = self.evaluation
        part = self.map.partition
        return {
            "rmse_m": ev.rmse_m,
            "raw_points_in_universe": ev.raw_points_in_universe,
            "training_points": self.map.training_points,
            "rules": part.n_rules,
            "rule_grid": f"{part.shape[0]}x{part.shape[1]}",
            "parameters": part.n_parameters,
            "max_abs_error_m": ev.max_abs_error_m,
            "reliable_rmse_m": None if math.isnan(ev.reliable_rmse_m) else ev.reliable_rmse_m,
            "reliable_raw_points": ev.reliable_points,
            "subsample_method": self.sample.method,
            "subsampled_points": self.sample.n_points,
            "wild_consequents": self.wild_consequents,
            **self.timings_s,
            "config": asdict(self.config),
        }


def elevation_limits(z_m: NDArray[np.float64]) -> tuple[float, float]:
    """Trusted elevations: the training elevations widened by 10 % of their span (≥ 0.1 m)."""
    lo, hi = float(z_m.min()), float(z_m.max())
    margin = max(0.1 * (hi - lo), 0.1)
    return (lo - margin, hi + margin)


def wild_consequents(consequents: NDArray[np.float64], z_m: NDArray[np.float64]) -> int:
    """Consequents beyond the training elevations by more than their span (ill-posed rules)."""
    lo, hi = float(z_m.min()), float(z_m.max())
    span = max(hi - lo, 0.1)
    return int(np.count_nonzero((consequents < lo - span) | (consequents > hi + span)))


def universe_points(source: Any, partition: UnevenPartition) -> NDArray[np.float64]:
    """All valid raw points of a scan or point cloud inside the universe, ``(n, 3)`` metres."""
    if isinstance(source, RangeScan):
        return points_in_box(source, partition.bounds_m)
    pts = np.asarray(source.points(), dtype=np.float64)
    return pts[partition.contains(pts[:, 0], pts[:, 1])]


def _subsample(source: Any, p: float | None) -> Subsample:
    if p is None:
        pts = source.points()
        return Subsample(np.arange(pts.shape[0]), (pts.shape[0],), pts, "all")
    if isinstance(source, RangeScan):
        return spherical_subsample(source, p)
    from fuzzyterrain.scan.cloud import PointCloud
    from fuzzyterrain.subsample.cloud import spherical_subsample_cloud

    if isinstance(source, PointCloud):
        sample: Subsample = spherical_subsample_cloud(source, p)
        return sample
    msg = f"source must be a RangeScan or PointCloud, got {type(source).__name__}."
    raise TypeError(msg)


def build_map(source: Any, config: MapConfig | None = None) -> MapResult:
    """Build a fuzzy elevation map from one scan and evaluate it against all its raw points.

    Parameters
    ----------
    source : RangeScan or PointCloud
        The scan, in the map frame (X right, Y forward, Z up, origin at the scanner).
    config : MapConfig, optional
        Defaults to ``MapConfig()`` (15 × 8 rules, p = 0.5).

    Returns
    -------
    MapResult
        The map, the training sample, the evaluation and the time of each stage
        (``subsample_time_s``, ``train_time_s``, ``mask_time_s``, ``evaluate_time_s``,
        ``total_time_s``).
    """
    config = MapConfig() if config is None else config
    if not isinstance(config, MapConfig):
        msg = f"config must be a MapConfig, got {type(config).__name__}."
        raise TypeError(msg)
    partition = config.partition()
    t0 = time.perf_counter()
    sample = _subsample(source, config.p)
    t1 = time.perf_counter()
    pts = sample.points_m
    inside = partition.contains(pts[:, 0], pts[:, 1])
    train = pts.T[:, inside].T  # (n, 3) with contiguous columns
    if train.shape[0] == 0:
        x0, x1, y0, y1 = partition.bounds_m
        where = f"the universe x in [{x0:g}, {x1:g}] m, y in [{y0:g}, {y1:g}] m"
        name = getattr(source, "source", "scan")
        if universe_points(source, partition).shape[0] == 0:
            msg = f"{name}: the scan has no return inside {where}."
            raise ScanFormatError(msg)
        msg = f"{name}: none of the {sample.n_points} sub-sampled points lies in {where}; raise p."
        raise TrainingError(msg)
    if config.train == "hybrid":
        surface = fit_elevation_hybrid(
            train, partition, epochs=config.epochs, ridge=config.ridge, smoothing=config.smoothing
        ).surface
    else:
        surface = fit_elevation(train, partition, ridge=config.ridge, smoothing=config.smoothing)
    t2 = time.perf_counter()
    wild = wild_consequents(surface.consequents, train[:, 2])
    if wild:
        log.warning(
            "%d of %d elevation consequents lie far outside the training elevations "
            "[%.2f, %.2f] m (rules with little data); the masked elevation hides H outside "
            "[%.2f, %.2f] m; consider smoothing, e.g. --smoothing 0.001",
            wild,
            surface.consequents.size,
            train[:, 2].min(),
            train[:, 2].max(),
            *elevation_limits(train[:, 2]),
        )
    mask = fit_reliability(train, surface.partition, cell_m=config.cell_m, ridge=config.ridge)
    t3 = time.perf_counter()
    fuzzy_map = FuzzyElevationMap(
        surface,
        mask,
        v_min=config.v_min,
        training_points=int(train.shape[0]),
        cell_m=config.cell_m,
        elevation_limits_m=elevation_limits(train[:, 2]),
    )
    evaluation = evaluate_inside(fuzzy_map, universe_points(source, partition))
    t4 = time.perf_counter()
    timings = {
        "subsample_time_s": t1 - t0,
        "train_time_s": t2 - t1,
        "mask_time_s": t3 - t2,
        "evaluate_time_s": t4 - t3,
        "total_time_s": t4 - t0,
    }
    return MapResult(fuzzy_map, sample, evaluation, config, timings, wild)
