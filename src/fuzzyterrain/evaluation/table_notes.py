"""The notes under the reproduction's tables: what each column measures, and the run's settings."""

from __future__ import annotations

from fuzzyterrain.evaluation.config import RULE_STRUCTURES
from fuzzyterrain.evaluation.extra_checks import mixed_rankings
from fuzzyterrain.evaluation.figures import LEARNING_CURVE_FILE
from fuzzyterrain.evaluation.results import ExperimentResults, SceneResult

__all__ = ["retried_meshes", "table_notes", "wild_maps"]

_NOTES = """\
RMSE: root mean squared difference between the z of the raw points and the model's
elevation, over *all* raw points inside the {width:g} m × {depth:g} m universe (the same points
for every model; QSlim: those inside its mesh footprint, the rest counted). The paper labels it
"(m²)"; it is in metres.
RMSE ground points: the same over the raw points on the ground only (the simulator's surface id
says the beam hit the terrain, not an obstacle).
RMSE vs true ground: over the nodes of a {step:g} m grid where the 15 × 8, p = 0.5 map is
reliable (V ≥ {v_min:g}) and no obstacle stands ({nodes}).
Time: ours in s on this machine (proposed: sub-sampling + training of H; [23] and QSlim:
Cartesian coordinates of all points + grid-max + training or meshing); the paper's in MATLAB on
a 2.2 GHz Core i7.
"paper" columns: the paper's Table {table}, for the scene of the same name.
Setting "default" (method "proposed, default"): the library's default map, MapConfig() (robust
ground fit, smoothing chosen by REML, universe and cell from the data, p = 0.5); the other
proposed rows use the paper's preset (MapConfig.paper(): least squares, no smoothing).
{seeds}
{specific}
{mixed}
Scans: {sources}.
"""

_WILD_NOTE = """\
Wild consequents: elevation consequents (of {per_grid}) that lie farther outside
the training elevations than their span: rules with too few training points, as in the
over-fitted 15 × 8, p = 0.1 maps. The pipeline's warning about them is silenced during the run
and counted here instead ({wild}).
"""

_QSLIM_NOTE = """\
QSlim: grid-max points (δ = {cell:g} m) → Delaunay triangulation in XY → MeshLab's quadric edge
collapse (pymeshlab: boundary and topology preserved, optimal placement, normal check), with z
scaled by {scale:g} during the decimation of every mesh of every scene and scaled back afterwards
("Quadric z scale"). Why one fixed scale: MeshLab's normal check does not stop a 2.5D mesh with
steep faces from folding over in XY, and with the plain 3D quadric (scale 1) the simulated
close-front meshes do fold over while the other scenes' do not; compressing z turns the normal
check into an XY orientation check and makes the quadric the squared vertical error, the error
the RMSE measures, so every scene gets the same algorithm. Every mesh is checked exactly for
fold-over in XY; one that still folds is decimated again with z scaled ×0.1 further ({retried}).
"""

_ANFIS_NOTE = """\
[23]: hybrid learning trained to convergence: every {holdout}th grid-max point is held out; from
step {step:g}, training stops when the lowest held-out RMSE improved by less than {tol:g}
(relative) over the last {window} epochs, at most {cap} epochs, and the epoch with the lowest
held-out RMSE is kept (epochs run: {epochs}; a row's note says if the cap stopped it).
Learning curves: {file} and results.json. 27 × 14: the proposed zero-order model with [23]'s
parameter count (419 vs 406), so that finding (c) separates model order from parameter count.
"""


def _label(results: ExperimentResults, s: SceneResult) -> str:
    """The scene's name, with its seed when there are several."""
    return s.name if len(results.seeds) == 1 else f"{s.name} (seed {s.seed})"


def wild_maps(results: ExperimentResults) -> list[tuple[str, str, int]]:
    """``(scene, model key, count)`` of the Table 1 maps with wild consequents."""
    return [
        (_label(results, s), m.key, m.wild_consequents)
        for s in results.scenes
        for m in s.models
        if m.method == "fuzzy" and m.wild_consequents
    ]


def retried_meshes(results: ExperimentResults) -> list[tuple[str, str, float]]:
    """``(scene, model key, scale used)`` of the QSlim meshes that needed a smaller z scale."""
    scale = results.config.qslim_z_scale
    return [
        (_label(results, s), m.key, m.quadric_z_scale)
        for s in results.scenes
        for m in s.models
        if m.quadric_z_scale is not None and m.quadric_z_scale < scale
    ]


def _specific_note(results: ExperimentResults, table: int) -> str:
    cfg = results.config
    if table == 1:
        wild = wild_maps(results)
        listed = ", ".join(f"{scene} {key}: {n}" for scene, key, n in wild)
        per_grid = ", ".join(
            f"{(2 * k + 1) * (k + 1)} for {grid.replace('x', ' × ')}" for k, grid in RULE_STRUCTURES
        )
        return _WILD_NOTE.format(per_grid=per_grid, wild=listed or "no map has any in this run")
    anfis = _ANFIS_NOTE.format(
        cap=cfg.anfis_epochs,
        holdout=cfg.anfis_holdout,
        step=cfg.anfis_initial_step,
        tol=cfg.anfis_tol,
        window=cfg.anfis_window,
        file=LEARNING_CURVE_FILE,
        epochs=", ".join(
            f"{_label(results, s)} {len(m.learning_curve_rmse_m)}"
            for s in results.scenes
            for m in s.models
            if m.learning_curve_rmse_m
        )
        or "none run",
    )
    if not any(m.quadric_z_scale is not None for s in results.scenes for m in s.models):
        return anfis + "QSlim: no mesh was built (see the rows' status).\n"
    retried = retried_meshes(results)
    listed = ", ".join(
        f"{scene} {key.replace('qslim ', '')} faces: {z:g}" for scene, key, z in retried
    )
    return anfis + _QSLIM_NOTE.format(
        cell=cfg.cell_m,
        scale=cfg.qslim_z_scale,
        retried=f"here: {listed}" if listed else "no mesh of this run needed it",
    )


def _seeds_note(results: ExperimentResults) -> str:
    seeds = results.seeds
    if len(seeds) == 1:
        return "" if seeds[0] is None else f"Seed {seeds[0]}."
    return (
        f"{len(seeds)} seeds ({', '.join(map(str, seeds))}), one simulated terrain each: RMSEs "
        "and times are mean ± sample sd over the seeds, counts their rounded means."
    )


def _mixed_note(results: ExperimentResults) -> str:
    mixed = mixed_rankings(results)
    if not mixed:
        return "No model wins on one RMSE and loses on another against 15 × 8, p = 0.5."
    return "Wins on one RMSE, loses on another (vs 15 × 8, p = 0.5):\n" + "\n".join(
        f"- {line}" for line in mixed
    )


def table_notes(results: ExperimentResults, table: int) -> str:
    """The notes under Table ``table`` (1 or 2): what each column measures, the settings, the
    seeds and the scans of the run."""
    first = results.by_scene()
    nodes = ", ".join(f"{g[0].name} {g[0].truth_nodes}" for g in first if g[0].has_truth)
    cfg = results.config
    return _NOTES.format(
        seeds=_seeds_note(results),
        mixed=_mixed_note(results) if table == 2 else "",
        specific=_specific_note(results, table),
        width=2 * cfg.u_max_m,
        depth=cfg.u_max_m,
        step=cfg.truth_step_m,
        v_min=cfg.map.v_min,
        nodes=nodes or "no ground truth",
        table=table,
        sources="; ".join(f"{g[0].name}: {g[0].source}" for g in first)
        + ("" if len(results.seeds) == 1 else " (first seed)"),
    )
