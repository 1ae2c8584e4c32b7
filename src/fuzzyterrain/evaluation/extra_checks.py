"""Checks beyond the paper's findings: the default map, its smoothing and its σ, and rankings
that change between the three RMSEs.

Per scene (and seed) :mod:`~fuzzyterrain.evaluation.experiments` adds

* the row of the library's default, ``MapConfig()`` (robust ground fit, smoothing chosen by
  REML, universe and cell chosen from the data; ``p = 0.5``, 15 × 8), scored like the others and
  with the calibration of its ``elevation_std_m`` layer (:func:`sigma_calibration`): the share
  of true-ground nodes whose error lies within ±1σ and ±2σ (targets :data:`SIGMA_TARGETS`),
  over the nodes of a ``truth_step_m`` grid where this map is reliable and no obstacle stands
  within :data:`CALIBRATION_MARGIN_M`;
* the smoothing check: each Table 1 cell with ``p ≥ 0.5`` (or all points) fitted again with the
  paper's least squares but the smoothing chosen by REML; no such cell may have a raw RMSE more
  than :data:`SMOOTHING_TOLERANCE` above the unsmoothed fit's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from fuzzyterrain._checks import real
from fuzzyterrain.evaluation._models import (
    _Scene,
    _truth_rmse,
    _with_ok,
    p_text,
    raw_scores,
    zero_order_row,
)
from fuzzyterrain.evaluation.config import RULE_STRUCTURES, ExperimentConfig
from fuzzyterrain.evaluation.paper import PAPER_P_VALUES
from fuzzyterrain.evaluation.results import ExperimentResults, ModelResult, SceneResult, spread

__all__ = [
    "CALIBRATION_MARGIN_M",
    "DEFAULT_KEY",
    "SIGMA_TARGETS",
    "SMOOTHING_P_VALUES",
    "SMOOTHING_TOLERANCE",
    "default_row",
    "extra_lines",
    "mixed_rankings",
    "sigma_calibration",
    "smoothing_ratios",
    "smoothing_rows",
]

DEFAULT_KEY = "default p=0.5"
"""Model key of the ``MapConfig()`` row."""
CALIBRATION_MARGIN_M = 0.3
"""Nodes closer than this to an obstacle footprint are left out of the σ calibration, metres."""
SIGMA_TARGETS = ((0.55, 0.80), (0.88, 0.99))
"""Target ranges of the shares within ±1σ and ±2σ."""
SMOOTHING_TOLERANCE = 0.01
"""Largest allowed relative raw-RMSE increase of the REML-smoothed cells."""
SMOOTHING_P_VALUES = tuple(p for p in PAPER_P_VALUES if p is None or p >= 0.5)
"""``p`` of the Table 1 cells of the smoothing check (``None``: all points)."""


def default_row(s: _Scene, config: ExperimentConfig, reference: Any) -> ModelResult:
    """The ``MapConfig()`` map of the scene, scored, with the calibration of its σ; when its
    universe leaves raw points out, the ``reference`` map's RMSE over the same points too."""
    from fuzzyterrain.mapping.config import MapConfig
    from fuzzyterrain.mapping.pipeline import build_map

    res = build_map(s.inp.scan, MapConfig())
    m = res.map
    x, y = s.raw_m[:, 0], s.raw_m[:, 1]
    t_rmse, t_nodes = _truth_rmse(s, _with_ok(m.elevation))
    z = m.elevation(x, y)
    scores = raw_scores(s, z)
    if scores["outside_points"]:
        ref = raw_scores(s, reference.elevation(x, y), np.isfinite(z))
        scores["reference_rmse_m"] = ref["rmse_m"]
    calib: dict[str, Any] = {}
    if s.inp.truth is not None and "elevation_std_m" in {layer.name for layer in m.extra_layers}:
        calib = sigma_calibration(m, s.inp.truth, step_m=config.truth_step_m)
    return ModelResult(
        scene=s.inp.name,
        method="default",
        key=DEFAULT_KEY,
        rule_grid=f"{2 * res.config.k + 1}x{res.config.k + 1}",
        p=res.config.p,
        training_points=m.training_points,
        rules=m.partition.n_rules,
        parameters=m.n_parameters,
        **scores,
        truth_rmse_m=t_rmse,
        truth_nodes=t_nodes,
        **calib,
        smoothing=res.smoothing,
        time_s=res.timings_s["subsample_time_s"] + res.timings_s["train_time_s"],
        wild_consequents=res.wild_consequents,
        note=f"MapConfig(): train {res.config.train}, smoothing {res.smoothing:.3g} "
        f"({res.smoothing_criterion}); universe {res.universe.split(';')[0]}",
    )


def sigma_calibration(fuzzy_map: Any, truth: Any, *, step_m: float) -> dict[str, Any]:
    """The calibration of ``fuzzy_map``'s ``elevation_std_m`` against the true ground.

    Parameters
    ----------
    fuzzy_map : FuzzyElevationMap
        A map with the layer ``elevation_std_m``.
    truth : GroundTruth
        The simulator's ground truth of the scan.
    step_m : float
        Spacing of the check nodes (cell centres of a grid over the universe), metres.

    Returns
    -------
    dict
        ``within_1sd`` and ``within_2sd``, the shares of the nodes where the map is reliable and
        no obstacle footprint lies within :data:`CALIBRATION_MARGIN_M` whose error
        ``|H − ground|`` is at most 1 and 2 standard deviations, and ``calibration_nodes``, their
        number; empty without such nodes.

    Raises
    ------
    ValueError
        If ``fuzzy_map`` has no layer ``elevation_std_m`` or ``step_m`` is not positive.
    """
    step_m = real("step_m", step_m, lo=0.0, lo_open=True)
    if "elevation_std_m" not in {layer.name for layer in fuzzy_map.extra_layers}:
        msg = "fuzzy_map must have the layer elevation_std_m (a robust fit's map)."
        raise ValueError(msg)
    x0, x1, y0, y1 = fuzzy_map.partition.bounds_m
    gx, gy = np.meshgrid(
        np.arange(x0 + step_m / 2, x1, step_m),
        np.arange(y0 + step_m / 2, y1, step_m),
        indexing="ij",
    )
    X, Y = gx.ravel(), gy.ravel()
    g = truth.ground_z_m(X, Y)
    layers = fuzzy_map.sample(X, Y)
    ok = ~truth.obstacle_mask(X, Y, margin_m=CALIBRATION_MARGIN_M) & np.isfinite(g)
    ok &= np.isfinite(layers["masked_elevation_m"])
    err = np.abs(layers["elevation_m"][ok] - g[ok])
    sd = layers["elevation_std_m"][ok]
    if not err.size:
        return {}
    return {
        "within_1sd": float(np.mean(err <= sd)),
        "within_2sd": float(np.mean(err <= 2 * sd)),
        "calibration_nodes": int(err.size),
    }


def smoothing_rows(s: _Scene, config: ExperimentConfig) -> list[ModelResult]:
    """The Table 1 cells of :data:`SMOOTHING_P_VALUES`, refitted with REML smoothing."""
    from fuzzyterrain.mapping.pipeline import build_map

    rows = []
    for k, grid in RULE_STRUCTURES:
        for p in SMOOTHING_P_VALUES:
            res = build_map(s.inp.scan, replace(config.map, k=k, p=p, smoothing="auto"))
            row = zero_order_row(s, grid, p, res, "auto_smoothing")
            rows.append(replace(row, key=f"{grid} p={p_text(p)} auto"))
    return rows


def smoothing_ratios(scene: SceneResult) -> dict[str, float]:
    """Raw RMSE of each REML-smoothed cell over its unsmoothed cell, by the cell's key."""
    out = {}
    for m in scene.models:
        base = scene.model(m.key.removesuffix(" auto"))
        if m.method == "auto_smoothing" and base is not None and m.rmse_m and base.rmse_m:
            out[base.key] = m.rmse_m / base.rmse_m
    return out


def _ms(values: Sequence[float | None], spec: str) -> str:
    st = spread(values)
    if st.mean is None:
        return "–"
    return format(st.mean, spec) + ("" if st.sd is None else f" ± {format(st.sd, spec)}")


def _metric(
    scenes: Sequence[SceneResult], key: str, reference: str, attr: str
) -> tuple[float, float] | None:
    """Means over seeds of ``attr`` of ``key`` and of ``reference`` over the same points, or
    ``None``. Over the raw points of a model with a smaller footprint (QSlim) the reference's
    ``reference_rmse_m`` is used, and the ground points are not compared."""
    pairs = [(s.model(key), s.model(reference)) for s in scenes]
    pairs_ok = [(m, r) for m, r in pairs if m is not None and r is not None and m.ok]
    if not pairs_ok:
        return None
    partial = any(m.outside_points for m, _ in pairs_ok)
    if partial and attr == "ground_rmse_m":
        return None
    ref_attr = "reference_rmse_m" if partial and attr == "rmse_m" else attr
    a = spread([getattr(m, attr) for m, _ in pairs_ok])
    b = spread([getattr(m if ref_attr == "reference_rmse_m" else r, ref_attr) for m, r in pairs_ok])
    if a.mean is None or b.mean is None or a.n != b.n:
        return None
    return a.mean, b.mean


def mixed_rankings(results: ExperimentResults, reference: str = "15x8 p=0.5") -> list[str]:
    """Per scene, the Table 2 models (and any other non-Table-1 model) that beat ``reference``
    on one RMSE (raw points, ground points, true ground; means over seeds) and lose to it on
    another."""
    metrics = (
        ("raw", "rmse_m"),
        ("ground points", "ground_rmse_m"),
        ("true ground", "truth_rmse_m"),
    )
    out = []
    for scenes in results.by_scene():
        name = scenes[0].name
        keys = [
            m.key
            for m in scenes[0].models
            if m.key == "7x4 p=0.1" or m.method not in ("fuzzy", "auto_smoothing")
        ]
        for key in keys:
            wins: list[str] = []
            losses: list[str] = []
            for label, attr in metrics:
                pair = _metric(scenes, key, reference, attr)
                if pair is not None:
                    text = f"{label} {pair[0]:.4f} vs {pair[1]:.4f}"
                    (wins if pair[0] < pair[1] else losses).append(text)
            if wins and losses:
                out.append(
                    f"{name}: {key} beats {reference} on {', '.join(wins)} m but loses on "
                    f"{', '.join(losses)} m"
                )
    return out


def extra_lines(results: ExperimentResults) -> list[str]:
    """Per scene: the smoothing check and the σ calibration of the default (mean ± sd over
    seeds, and how many seeds pass)."""
    (lo1, hi1), (lo2, hi2) = SIGMA_TARGETS
    out = []
    for scenes in results.by_scene():
        name = scenes[0].name
        ratios = [smoothing_ratios(s) for s in scenes]
        if any(ratios):
            worst = [max(r.values()) for r in ratios if r]
            ok = sum(w <= 1 + SMOOTHING_TOLERANCE for w in worst)
            seed, first = next((s.seed, r) for s, r in zip(scenes, ratios, strict=True) if r)
            cell = max(first, key=lambda k: first[k])
            of_seed = "" if seed is None else f" of seed {seed}"  # None: a scan file
            out.append(
                f"{name}: REML smoothing vs none on the p ≥ 0.5 cells: worst raw RMSE ratio "
                f"{_ms(worst, '.4f')} (worst cell{of_seed}: {cell}); "
                f"{'holds' if ok == len(worst) else 'does not hold'} (≤ "
                f"{1 + SMOOTHING_TOLERANCE:g}) on {ok} of {len(worst)} seeds"
            )
        rows = [m for s in scenes if (m := s.model(DEFAULT_KEY)) is not None]
        in1 = [m.within_1sd for m in rows if m.within_1sd is not None]
        in2 = [m.within_2sd for m in rows if m.within_2sd is not None]
        if in1 and in2:
            ok = sum(lo1 <= a <= hi1 and lo2 <= b <= hi2 for a, b in zip(in1, in2, strict=True))
            out.append(
                f"{name}: σ of the default: {_ms(in1, '.1%')} of true-ground nodes within ±1σ "
                f"(target {lo1:.0%}–{hi1:.0%}), {_ms(in2, '.1%')} within ±2σ (target "
                f"{lo2:.0%}–{hi2:.0%}); in both targets on {ok} of {len(in1)} seeds "
                f"({_ms([m.calibration_nodes for m in rows], '.0f')} nodes)"
            )
    return out
