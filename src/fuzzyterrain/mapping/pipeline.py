"""The whole method in one call: sub-sample, fit ``H``, fit ``V``, evaluate — with stage timings.

Stages. A *source* (:class:`ScanSource`: a :class:`~fuzzyterrain.scan.range_scan.RangeScan` or a
:class:`~fuzzyterrain.scan.cloud.PointCloud`, organized or not) is sub-sampled by the sub-sampler
registered for its type in :data:`SOURCE_STAGES`; the elevation is fitted by the *fitter* named by
``MapConfig.train`` in :data:`FITTERS` (``"lse"``, ``"hybrid"``, ``"robust"``); the reliability
mask is fitted to the raw points in the universe (``MapConfig.reliability="seen"``; with the robust
fitter to those within ``SEEN_BAND · σ`` of ``H`` where ``H`` is no steeper than
``MapConfig.max_ground_slope_deg``, see :mod:`~fuzzyterrain.mapping.reliability`)
or to the training points (``"paper"``); the universe, its peaks and the occupancy cell come
from :func:`~fuzzyterrain.mapping.universe.choose_universe` on the sub-sampled points unless
``MapConfig`` fixes them all (``universe="front"`` with ``u_max_m`` and ``cell_m``, the paper's
box); the *evaluation* against all raw points in the universe
is optional (``build_map(..., evaluate=False)`` skips it). The robust fitter adds the layers
``elevation_std_m`` and ``obstacle_height_m`` (:mod:`~fuzzyterrain.mapping.ground_layers`).

:func:`build_map` checks the training set against the raw data
(:mod:`~fuzzyterrain.mapping.training_checks`).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import boolean
from fuzzyterrain.errors import FitWarning, InputWarning, ScanFormatError
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import frame_of
from fuzzyterrain.mapping.ground_layers import with_ground_layers
from fuzzyterrain.mapping.metrics import evaluate_inside
from fuzzyterrain.mapping.reliability import (
    SEEN_BAND,
    check_cell_m,
    fit_reliability,
    fit_seen,
    ground_returns,
)
from fuzzyterrain.mapping.result import MapResult
from fuzzyterrain.mapping.stages import FITTERS, ScanSource, choose_structure, source_stages
from fuzzyterrain.mapping.training_checks import (
    elevation_limits,
    has_scanner,
    rules_without_data_follow_neighbours,
    training_problems,
    unconverged_message,
    wild_consequents,
    wild_message,
)
from fuzzyterrain.mapping.universe import choose_universe, universe_coverage_message
from fuzzyterrain.subsample.result import Subsample

__all__ = [
    "MapResult",
    "build_map",
    "universe_points",
]


def universe_points(source: ScanSource, partition: UnevenPartition) -> NDArray[np.float64]:
    """All valid raw points of a scan or point cloud inside the universe, ``(n, 3)`` metres."""
    return source_stages(source).universe_points(source, partition)


def _subsample(source: ScanSource, p: float | None) -> Subsample:
    if p is None:
        pts = source.points()
        return Subsample(np.arange(pts.shape[0]), (pts.shape[0],), pts, "all")
    return source_stages(source).subsample(source, p)


def _universe(
    source: ScanSource, points_m: NDArray[np.float64], config: MapConfig
) -> tuple[UnevenPartition, float, str]:
    """The partition, the occupancy cell and how they were chosen (see the module docstring)."""
    if config.universe == "front" and config.u_max_m is not None and config.cell_m is not None:
        why = (
            "front: fixed, x in [-u_max_m, u_max_m], y in [0, u_max_m], u_max_m = "
            f"{config.u_max_m:g} m; cell {config.cell_m:g} m"
        )
        return config.partition(), config.cell_m, why
    if points_m.shape[0] == 0:
        msg = f"{source.source}: the scan has no valid return to choose the universe from."
        raise ScanFormatError(msg)
    choice = choose_universe(
        points_m,
        getattr(source, "origin_m", np.zeros(3)),
        kind=config.universe,
        k=config.k,
        r=config.r,
        u_max_m=config.u_max_m,
        cell_m=config.cell_m,
    )
    coverage = universe_coverage_message(points_m, choice)
    if coverage is not None:
        msg = f"{source.source}: {coverage}"
        if choice.partition().contains(points_m[:, 0], points_m[:, 1]).any():
            warnings.warn(msg, InputWarning, stacklevel=3)
        else:
            raise ScanFormatError(msg)
    partition = choice.partition()
    return partition, check_cell_m(partition, choice.cell_m), choice.reason


def build_map(
    source: ScanSource, config: MapConfig | None = None, *, evaluate: bool = True
) -> MapResult:
    """Build a fuzzy elevation map from one scan and evaluate it against all its raw points.

    Parameters
    ----------
    source : RangeScan or PointCloud
        The scan, in the map frame (X right, Y forward, Z up, origin at the scanner); any type
        registered in :data:`~fuzzyterrain.mapping.stages.SOURCE_STAGES`.
    config : MapConfig, optional
        Defaults to ``MapConfig()`` (robust ground, REML smoothing, the universe from the data;
        ``MapConfig.paper()`` is the paper's setting); ``config.train`` names the fitter
        (:data:`~fuzzyterrain.mapping.stages.FITTERS`).
    evaluate : bool, default True
        Evaluate ``H`` at every raw point in the universe. ``False`` skips that (about a third
        of the time on a full scan): ``MapResult.evaluation`` is then ``None``. The raw points in
        the universe are still counted for the checks of the training set.

    Returns
    -------
    MapResult
        The map, the training sample, the evaluation and the time of each stage
        (``subsample_time_s``, ``structure_time_s`` (the search of ``structure="auto"``, else
        0), ``train_time_s``, ``mask_time_s``, ``evaluate_time_s`` (with the
        crop of the raw points, which happens without an evaluation too), ``total_time_s``).
    """
    config = MapConfig() if config is None else config
    if not isinstance(config, MapConfig):
        msg = f"config must be a MapConfig, got {type(config).__name__}."
        raise TypeError(msg)
    evaluate = boolean("evaluate", evaluate)
    stages = source_stages(source)
    t0 = time.perf_counter()
    scanner = has_scanner(source)
    p = config.p if scanner else None
    sample = _subsample(source, p)
    partition, cell_m, universe = _universe(source, sample.points_m, config)
    if not scanner:
        universe += (
            " Trained on all points: the origin is no scanner position, so spherical "
            "sub-sampling (p) does not apply."
        )
    t1 = time.perf_counter()
    raw = stages.universe_points(source, partition)
    t1_fit = time.perf_counter()
    pts = sample.points_m
    inside = partition.contains(pts[:, 0], pts[:, 1])
    train = pts.T[:, inside].T  # (n, 3) with contiguous columns
    n_valid = sample.n_points if p is None else stages.valid_returns(source)
    problems = training_problems(source, partition, p, sample.n_points, train, raw, n_valid)
    search, t_search = None, time.perf_counter()
    if config.structure == "auto":
        search = choose_structure(train, raw, partition, config)
        partition = search.partition
    structure_s = 0.0 if search is None else time.perf_counter() - t_search
    for problem in problems:
        warnings.warn(problem, FitWarning, stacklevel=2)
    fit = FITTERS[config.train](train, partition, config)
    surface = fit.surface
    if fit.smoothing > 0:  # else the ridge holds rules without data at the mean elevation
        surface = rules_without_data_follow_neighbours(surface, train, fit.ground)
    t2 = time.perf_counter()
    wild = wild_consequents(surface.consequents, train[:, 2])
    fit_problems = [
        wild_message(wild, surface.consequents.size, train, fit.smoothing) if wild else None,
        None if fit.ground is None else unconverged_message(fit.ground),
    ]
    for problem in filter(None, fit_problems):
        warnings.warn(problem, FitWarning, stacklevel=2)
    h_raw = None  # H at the raw returns, evaluated once for the seen V and the RMSE
    if config.reliability == "seen":
        seen = raw  # with a ground model, only the returns on it (mapping.reliability)
        if fit.ground is not None:
            h_raw = surface(raw[:, 0], raw[:, 1])
            seen = raw[ground_returns(raw, h_raw, tolerance_m=SEEN_BAND * fit.ground.scale_m)]
        ground = None if fit.ground is None else surface  # the slope limit of the ground seen
        mask = fit_seen(
            seen,
            surface.partition,
            cell_m=cell_m,
            ground=ground,
            max_slope_deg=config.max_ground_slope_deg,
        )
    else:
        mask = fit_reliability(train, surface.partition, cell_m=cell_m, ridge=config.ridge)
    frame = frame_of(source, universe=universe)  # without a scanner: the input's coordinates
    t3 = time.perf_counter()
    fuzzy_map = FuzzyElevationMap(
        surface,
        mask,
        v_min=config.v_min,
        training_points=int(train.shape[0]),
        cell_m=cell_m,
        elevation_limits_m=elevation_limits(train[:, 2]),
        frame=frame if scanner else replace(frame, origin="input"),
    )
    if fit.ground is not None:
        fuzzy_map = with_ground_layers(
            fuzzy_map, train, fit.ground, smoothing=fit.smoothing, ridge=config.ridge
        )
    evaluation = evaluate_inside(fuzzy_map, raw, elevation_m=h_raw) if evaluate else None
    t4 = time.perf_counter()
    timings = {
        "subsample_time_s": t1 - t0,
        "structure_time_s": structure_s,
        "train_time_s": t2 - t1_fit - structure_s,
        "mask_time_s": t3 - t2,
        "evaluate_time_s": t4 - t3 + t1_fit - t1,  # with the crop of the raw points
        "total_time_s": t4 - t0,
    }
    return MapResult(
        fuzzy_map,
        sample,
        evaluation,
        config,
        timings,
        wild,
        fit.ground,
        fit.smoothing,
        fit.criterion,
        universe,
        search,
    )
