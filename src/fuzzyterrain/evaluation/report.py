"""Write the reproduction's outputs: tables (Markdown, CSV), findings, ``results.json``, figures."""

from __future__ import annotations

import logging
import os
import platform
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from fuzzyterrain._files import atomic_file
from fuzzyterrain.evaluation.config import RULE_STRUCTURES
from fuzzyterrain.evaluation.extra_checks import extra_lines, mixed_rankings
from fuzzyterrain.evaluation.figures import FIGURE_FILES, LEARNING_CURVE_FILE
from fuzzyterrain.evaluation.findings import Finding, FindingRules, evaluate_findings
from fuzzyterrain.evaluation.paper import PAPER_TABLE1, PAPER_TABLE2
from fuzzyterrain.evaluation.pareto import PARETO_FILES
from fuzzyterrain.evaluation.results import ExperimentResults, SceneResult
from fuzzyterrain.evaluation.tables import table1_rows, table2_rows, table_csv, table_markdown
from fuzzyterrain.export.outdir import OutputLayout

__all__ = [
    "REPORT_LAYOUT",
    "RESULTS_FORMAT",
    "findings_markdown",
    "summary_text",
    "tables_markdown",
    "write_report",
]

RESULTS_FORMAT = "fuzzyterrain-results/1"
"""The ``"format"`` of ``results.json``: what makes a folder an earlier ``reproduce`` output."""
_TEXT_FILES = ("table1.md", "table2.md", "table1.csv", "table2.csv", "findings.md")
REPORT_LAYOUT = OutputLayout(
    marker="results.json",
    tag=RESULTS_FORMAT,
    files=frozenset(
        {*_TEXT_FILES, *FIGURE_FILES, LEARNING_CURVE_FILE, *PARETO_FILES, "results.json"}
    ),
)
"""Everything :func:`write_report` (``fuzzyterrain reproduce``) writes into its output folder."""

logger = logging.getLogger(__name__)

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


def _wild_maps(results: ExperimentResults) -> list[tuple[str, str, int]]:
    """``(scene, model key, count)`` of the Table 1 maps with wild consequents."""
    return [
        (_label(results, s), m.key, m.wild_consequents)
        for s in results.scenes
        for m in s.models
        if m.method == "fuzzy" and m.wild_consequents
    ]


def _retried_meshes(results: ExperimentResults) -> list[tuple[str, str, float]]:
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
        wild = _wild_maps(results)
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
    retried = _retried_meshes(results)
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


def _notes(results: ExperimentResults, table: int) -> str:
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


def tables_markdown(results: ExperimentResults) -> tuple[str, str]:
    """``(table1.md, table2.md)`` texts."""
    t1 = "# Table 1 — effect of spherical sub-sampling\n\n" + table_markdown(
        table1_rows(results), 1
    )
    t2 = "# Table 2 — comparison with [23] and QSlim\n\n" + table_markdown(table2_rows(results), 2)
    return t1 + "\n" + _notes(results, 1), t2 + "\n" + _notes(results, 2)


def _holds(value: bool | None) -> str:
    return {True: "holds", False: "does not hold", None: "not testable"}[value]


def _verdict(f: Finding) -> str:
    agree, n = f.seeds_agree
    return f.verdict if len(f.seeds) < 2 else f"{f.verdict} ({agree} of {n} seeds agree)"


def findings_markdown(findings: tuple[Finding, ...], extra: Sequence[str] = ()) -> str:
    """``findings.md``: each finding, its rule, the paper's and our outcome with the numbers (and
    per seed with several seeds), then the ``extra`` lines (the default's checks)."""
    lines = ["# Findings of the paper, checked on our numbers", ""]
    for f in findings:
        lines += [
            f"## ({f.key}) {f.claim} — **{_verdict(f)}**",
            "",
            f"- Rule: {f.rule}.",
            f"- Paper: {_holds(f.paper.holds)} — {f.paper.detail}.",
            f"- Ours: {_holds(f.ours.holds)} — {f.ours.detail}.",
        ]
        if len(f.seeds) > 1:
            lines += [
                f"  - seed {seed}: {_holds(c.holds)} — {c.detail}."
                for seed, c in zip(f.seeds, f.per_seed, strict=True)
            ]
        lines.append("")
    if extra:
        lines += ["## Checks of the default map (not findings of the paper)", ""]
        lines += [f"- {line}." for line in extra]
        lines.append("")
    return "\n".join(lines)


def summary_text(results: ExperimentResults, findings: tuple[Finding, ...]) -> str:
    """A few lines for the terminal: scenes, run time and the verdicts."""
    names = ", ".join(g[0].name for g in results.by_scene())
    seeds = results.seeds
    on = "" if len(seeds) == 1 else f" × {len(seeds)} seeds ({', '.join(map(str, seeds))})"
    lines = [f"reproduced Tables 1 and 2 on {names}{on} in {results.run_time_s:.1f} s"]
    lines += [f"  ({f.key}) {f.claim}: {_verdict(f)}" for f in findings]
    lines += [f"  {line}" for line in extra_lines(results)]
    n_maps = sum(m.method == "fuzzy" for s in results.scenes for m in s.models)
    wild = _wild_maps(results)
    if wild:
        worst = max(wild, key=lambda w: w[2])
        lines.append(
            f"  {len(wild)} of {n_maps} Table 1 maps have wild consequents (most: {worst[0]} "
            f"{worst[1]}, {worst[2]}); see table1.md"
        )
    if any(m.quadric_z_scale is not None for s in results.scenes for m in s.models):
        retried = _retried_meshes(results)
        lines.append(
            f"  QSlim: quadric z scale {results.config.qslim_z_scale:g} for every mesh"
            + (
                "; smaller after fold-over: "
                + ", ".join(f"{sc} {k} ({z:g})" for sc, k, z in retried)
                if retried
                else ""
            )
        )
    return "\n".join(lines)


def write_report(
    out_dir: str | os.PathLike[str],
    results: ExperimentResults,
    *,
    rules: FindingRules | None = None,
    figures: bool = True,
    extra: dict[str, Any] | None = None,
) -> tuple[list[str], tuple[Finding, ...]]:
    """Write every output file into an existing folder.

    Parameters
    ----------
    out_dir : path-like
        Existing folder (a staging folder of :func:`~fuzzyterrain.export.outdir.staged_output_dir`).
    results : ExperimentResults
    rules : FindingRules, optional
    figures : bool, default True
        Write Figs. 4–7 when matplotlib is installed and ``results.figure`` is set.
    extra : dict, optional
        Added to ``results.json`` under ``"run"`` (the command line, for instance).

    Returns
    -------
    (list of str, tuple of Finding)
        Names of the files written, and the findings.
    """
    from fuzzyterrain.export.map_json import write_json_atomic
    from fuzzyterrain.export.plot import plot_available

    out = Path(out_dir)
    findings = evaluate_findings(results, rules)
    t1, t2 = tables_markdown(results)
    contents = (
        t1,
        t2,
        table_csv(table1_rows(results)),
        table_csv(table2_rows(results)),
        findings_markdown(findings, extra_lines(results)),
    )
    texts = dict(zip(_TEXT_FILES, contents, strict=True))
    for name, text in texts.items():
        with atomic_file(out / name) as tmp:
            tmp.write_text(text, encoding="utf-8")
    figure_files: list[str] = []
    curves = any(m.learning_curve_rmse_m for s in results.scenes for m in s.models)
    if figures and (results.figure is not None or curves):
        if plot_available():
            from fuzzyterrain.evaluation.figures import plot_anfis_learning_curves, write_figures

            if results.figure is not None:
                figure_files = [p.name for p in write_figures(out, results.figure)]
            if curves:
                path = plot_anfis_learning_curves(out / LEARNING_CURVE_FILE, results)
                figure_files.append(path.name)
        else:
            logger.warning("matplotlib missing: no figures (pip install 'fuzzyterrain[plot]')")
    payload = {"format": RESULTS_FORMAT, **results.to_dict()}
    payload["findings"] = [{**asdict(f), "verdict": f.verdict} for f in findings]
    payload["paper"] = {
        "table1": [asdict(r) for r in PAPER_TABLE1],
        "table2": [asdict(r) for r in PAPER_TABLE2],
    }
    payload["figures"] = figure_files
    payload["run"] = {"python": platform.python_version(), **(extra or {})}
    write_json_atomic(out / REPORT_LAYOUT.marker, payload)
    return sorted([*texts, *figure_files, REPORT_LAYOUT.marker]), findings
