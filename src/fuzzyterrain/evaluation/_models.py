"""Fitting and scoring the models of one scene (private helpers of ``experiments``)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.evaluation.config import (
    MATCHED_P,
    MATCHED_STRUCTURE,
    RULE_STRUCTURES,
    ExperimentConfig,
)
from fuzzyterrain.evaluation.paper import PAPER_P_VALUES
from fuzzyterrain.evaluation.results import ModelResult, ObstacleShare
from fuzzyterrain.evaluation.scenes import SceneInput
from fuzzyterrain.scan.range_scan import RangeScan


def _rmse(pred: NDArray[np.float64], ref: NDArray[np.float64]) -> float | None:
    return float(np.sqrt(np.mean((pred - ref) ** 2))) if pred.size else None


@dataclass(slots=True)
class _Scene:
    """Per-scene working state (mutable, private)."""

    inp: SceneInput
    raw_m: NDArray[np.float64]  # (n, 3) returns in the universe
    raw_beam: NDArray[np.intp]  # (n,) flat range-image index of each
    all_m: NDArray[np.float64]  # (m, 3) every return
    all_beam: NDArray[np.intp]
    cartesian_time_s: float
    ground: NDArray[np.bool_] | None = None  # (n,) raw point on the ground (surface_id 0)
    truth_xyz: NDArray[np.float64] | None = None  # (t, 3) true-ground check nodes
    rows: list[ModelResult] = field(default_factory=list)


def _bounds(config: ExperimentConfig) -> tuple[float, float, float, float]:
    u = config.u_max_m
    return (-u, u, 0.0, u)


def in_universe(pts: NDArray[np.float64], config: ExperimentConfig) -> NDArray[np.bool_]:
    """Whether each of the ``(n, 3)`` points lies in the universe (closed rectangle)."""
    x0, x1, y0, y1 = _bounds(config)
    x, y = pts[:, 0], pts[:, 1]
    return np.asarray((x >= x0) & (x <= x1) & (y >= y0) & (y <= y1))


def n_returns(inp: SceneInput) -> int:
    """Valid returns of the scene's range image or point cloud."""
    scan = inp.scan
    return scan.n_returns if isinstance(scan, RangeScan) else scan.n_valid


def prepare(inp: SceneInput, config: ExperimentConfig) -> _Scene:
    """Cartesian coordinates of every return (timed) and those in the universe.

    The "beam" of a point is its flat range-image index, or its row in a point cloud.
    """
    scan = inp.scan
    t0 = time.perf_counter()
    all_m = scan.points()
    cartesian_time_s = time.perf_counter() - t0
    valid = ~np.isnan(scan.range_m) if isinstance(scan, RangeScan) else scan.valid
    all_beam = np.flatnonzero(valid)
    inside = in_universe(all_m, config)
    s = _Scene(inp, all_m[inside], all_beam[inside], all_m, all_beam, cartesian_time_s)
    if inp.truth is not None:
        s.ground = np.asarray(inp.truth.surface_id.ravel()[s.raw_beam] == 0)
    return s


def raw_scores(
    s: _Scene, z: NDArray[np.float64], inside: NDArray[np.bool_] | None = None
) -> dict[str, Any]:
    """RMSE of the elevations ``z`` (one per raw point) over the raw points, and over the ground
    points among them: the points ``inside`` the model (default: where ``z`` is finite).

    Returns the :class:`ModelResult` fields ``rmse_m``, ``rmse_points``, ``outside_points``,
    ``ground_rmse_m`` and ``ground_points``.
    """
    raw_z = s.raw_m[:, 2]
    ok = np.isfinite(z) if inside is None else inside & np.isfinite(z)
    out: dict[str, Any] = {
        "rmse_m": _rmse(z[ok], raw_z[ok]),
        "rmse_points": int(np.count_nonzero(ok)),
        "outside_points": int(z.size - np.count_nonzero(ok)),
    }
    if s.ground is not None:
        g = ok & s.ground
        out.update(ground_rmse_m=_rmse(z[g], raw_z[g]), ground_points=int(np.count_nonzero(g)))
    return out


def _truth_nodes(truth: Any, reference: Any, config: ExperimentConfig) -> NDArray[np.float64]:
    """``(t, 3)`` nodes where the reference map is reliable, off obstacles, with true ground z."""
    x0, x1, y0, y1 = reference.partition.bounds_m
    step = config.truth_step_m
    xs = np.arange(x0 + step / 2, x1, step)
    ys = np.arange(y0 + step / 2, y1, step)
    X, Y = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))
    keep = reference.reliability(X, Y) >= reference.v_min
    keep &= ~truth.obstacle_mask(X, Y, margin_m=config.truth_margin_m)
    g = truth.ground_z_m(X, Y)
    keep &= np.isfinite(g)
    return np.column_stack([X[keep], Y[keep], g[keep]])


def _truth_rmse(s: _Scene, model: Callable[[Any, Any], Any]) -> tuple[float | None, int]:
    if s.truth_xyz is None:
        return None, 0
    t = s.truth_xyz
    z, ok = model(t[:, 0], t[:, 1])
    return _rmse(z[ok], t[ok, 2]), int(np.count_nonzero(ok))


def _with_ok(f: Callable[[Any, Any], NDArray[np.float64]]) -> Callable[[Any, Any], Any]:
    def g(x: Any, y: Any) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        z = f(x, y)
        return z, np.isfinite(z)

    return g


def fuzzy_rows(s: _Scene, config: ExperimentConfig, step: Callable[[str], None]) -> dict[Any, Any]:
    """Table 1's maps ``{(rule grid, p): MapResult}``; appends their rows to ``s.rows``."""
    from fuzzyterrain.mapping.pipeline import build_map

    results: dict[tuple[str, float | None], Any] = {}
    for k, grid in RULE_STRUCTURES:
        for p in PAPER_P_VALUES:
            cfg = replace(config.map, k=k, p=p)
            results[grid, p] = build_map(s.inp.scan, cfg)
            step(f"{s.inp.name}: {grid} p={'all' if p is None else p}")
    reference = results["15x8", 0.5].map
    if s.inp.truth is not None:
        s.truth_xyz = _truth_nodes(s.inp.truth, reference, config)
    s.rows.extend(zero_order_row(s, grid, p, res, "fuzzy") for (grid, p), res in results.items())
    return results


def p_text(p: float | None) -> str:
    """``p`` as the row keys write it (``"all"`` for all points)."""
    return "all" if p is None else f"{p:g}"


def zero_order_row(s: _Scene, grid: str, p: float | None, res: Any, method: str) -> ModelResult:
    """The row of a zero-order map ``res`` (a ``MapResult``)."""
    x, y = s.raw_m[:, 0], s.raw_m[:, 1]
    truth_rmse, truth_n = _truth_rmse(s, _with_ok(res.map.elevation))
    return ModelResult(
        scene=s.inp.name,
        method=method,
        key=f"{grid} p={p_text(p)}",
        rule_grid=grid,
        p=p,
        training_points=res.map.training_points,
        rules=res.map.partition.n_rules,
        parameters=res.map.n_parameters,
        **raw_scores(s, res.map.elevation(x, y)),
        truth_rmse_m=truth_rmse,
        truth_nodes=truth_n,
        smoothing=res.smoothing,
        time_s=res.timings_s["subsample_time_s"] + res.timings_s["train_time_s"],
        wild_consequents=res.wild_consequents,
    )


def matched_row(s: _Scene, config: ExperimentConfig) -> ModelResult:
    """The proposed zero-order model with [23]'s parameter count (:data:`MATCHED_STRUCTURE`)."""
    from fuzzyterrain.mapping.pipeline import build_map

    k, grid = MATCHED_STRUCTURE
    res = build_map(s.inp.scan, replace(config.map, k=k, p=MATCHED_P))
    row = zero_order_row(s, grid, MATCHED_P, res, "matched")
    return replace(
        row,
        note=f"proposed zero-order model with {row.parameters} parameters, the structure closest "
        "to [23]'s parameter count: model order at a matched count",
    )


def anfis_row(s: _Scene, config: ExperimentConfig) -> ModelResult:
    """The model of [23]: grid-max points of all returns, first-order ANFIS trained to convergence.

    The row records the learning curve (training RMSE and step of every epoch).
    """
    from fuzzyterrain.baselines.anfis_first_order import fit_first_order_anfis
    from fuzzyterrain.fuzzy.partition import UnevenPartition
    from fuzzyterrain.subsample.gridmax import grid_max_subsample

    part = UnevenPartition.geometric(k=7, r=config.map.r, u_max_m=config.u_max_m)
    t0 = time.perf_counter()
    grid = grid_max_subsample(s.all_m, cell_m=config.cell_m, bounds_m=_bounds(config))
    held_out = np.arange(grid.n_points) % config.anfis_holdout == config.anfis_holdout - 1
    model = fit_first_order_anfis(
        grid.points_m[~held_out],
        part,
        epochs=config.anfis_epochs,
        initial_step=config.anfis_initial_step,
        tol=config.anfis_tol,
        window=config.anfis_window,
        validation_m=grid.points_m[held_out],
    )
    elapsed = time.perf_counter() - t0 + s.cartesian_time_s
    x, y = s.raw_m[:, 0], s.raw_m[:, 1]
    truth_rmse, truth_n = _truth_rmse(s, _with_ok(model))
    h = model.history
    val = np.asarray(model.validation_rmse_m, dtype=np.float64)  # set: validation_m was given
    how = (
        f"trained to convergence in {h.n_epochs} epochs (best validation RMSE gained < "
        f"{config.anfis_tol:g} relative over {config.anfis_window} epochs)"
        if model.converged
        else f"not converged: stopped at the cap of {h.n_epochs} epochs"
    )
    return ModelResult(
        scene=s.inp.name,
        method="anfis23",
        key="15x8 [23]",
        rule_grid="15x8",
        training_points=grid.n_points,
        rules=model.n_rules,
        parameters=model.n_parameters,
        **raw_scores(s, model(x, y)),
        truth_rmse_m=truth_rmse,
        truth_nodes=truth_n,
        time_s=elapsed,
        learning_curve_rmse_m=tuple(float(v) for v in h.rmse_m),
        learning_curve_step=tuple(float(v) for v in h.step),
        learning_curve_validation_rmse_m=tuple(float(v) for v in val),
        note=f"grid-max δ = {config.cell_m:g} m, every {config.anfis_holdout}th grid-max point "
        f"held out for validation, hybrid learning from step {config.anfis_initial_step:g}, "
        f"{how}; kept epoch {h.best_epoch + 1} (lowest validation RMSE {val[h.best_epoch]:.5f} "
        f"m), training RMSE {h.rmse_m[0]:.5f} → {h.best_rmse_m:.5f} m",
    )


def qslim_row(
    s: _Scene, n_faces: int, config: ExperimentConfig, reference: Any, *, skip: str | None
) -> tuple[ModelResult, Any]:
    """QSlim mesh with ``n_faces`` and its row; ``skip``: why it is not built (row only)."""
    key = f"qslim {n_faces}"
    if skip is not None:
        return ModelResult(scene=s.inp.name, method="qslim", key=key, status=skip), None
    from fuzzyterrain.baselines.qslim import fit_qslim

    mesh = fit_qslim(
        s.all_m,
        n_faces=n_faces,
        cell_m=config.cell_m,
        bounds_m=_bounds(config),
        quadric_z_scale=config.qslim_z_scale,
    )
    retried = (
        f", after {mesh.retries} fold-over retr{'y' if mesh.retries == 1 else 'ies'} from "
        f"{config.qslim_z_scale:g}"
        if mesh.retries
        else ""
    )
    x, y, z = s.raw_m.T
    zq, inside = mesh.elevation(x, y)
    truth_rmse, truth_n = _truth_rmse(s, mesh.elevation)
    n_in = int(np.count_nonzero(inside))
    row = ModelResult(
        scene=s.inp.name,
        method="qslim",
        key=key,
        training_points=mesh.n_grid_points,
        parameters=mesh.n_parameters,
        **raw_scores(s, zq, inside),
        reference_rmse_m=_rmse(reference.elevation(x[inside], y[inside]), z[inside]),
        truth_rmse_m=truth_rmse,
        truth_nodes=truth_n,
        time_s=mesh.fit_time_s + s.cartesian_time_s,
        quadric_z_scale=mesh.quadric_z_scale,
        note=f"{mesh.n_faces} faces, {mesh.n_vertices} vertices; quadric z scale "
        f"{mesh.quadric_z_scale:g}{retried}; RMSE over the raw points inside the mesh "
        f"footprint, {z.size - n_in} outside",
    )
    return row, mesh


def obstacle_share(s: _Scene, sample: Any, config: ExperimentConfig) -> ObstacleShare | None:
    """Obstacle points among raw, spherical (``sample``) and grid-max points in the universe."""
    from fuzzyterrain.subsample.gridmax import grid_max_subsample

    truth = s.inp.truth
    if truth is None:
        return None
    sid = truth.surface_id.ravel()
    grid = grid_max_subsample(s.all_m, cell_m=config.cell_m, bounds_m=_bounds(config))
    inside = in_universe(sample.points_m, config)
    groups = {
        "raw": sid[s.raw_beam],
        "spherical": sid[sample.index[inside]],
        "grid_max": sid[s.all_beam[grid.index]],
    }
    counts = {k: (int(np.count_nonzero(v >= 1)), int(v.size)) for k, v in groups.items()}
    return ObstacleShare(p=config.share_p, cell_m=config.cell_m, counts=counts)
