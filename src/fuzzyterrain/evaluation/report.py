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
from fuzzyterrain.evaluation.extra_checks import extra_lines
from fuzzyterrain.evaluation.figures import FIGURE_FILES, LEARNING_CURVE_FILE
from fuzzyterrain.evaluation.findings import Finding, FindingRules, evaluate_findings
from fuzzyterrain.evaluation.paper import PAPER_TABLE1, PAPER_TABLE2
from fuzzyterrain.evaluation.pareto import PARETO_FILES
from fuzzyterrain.evaluation.results import ExperimentResults
from fuzzyterrain.evaluation.table_notes import retried_meshes, table_notes, wild_maps
from fuzzyterrain.evaluation.tables import table1_rows, table2_rows, table_csv, table_markdown
from fuzzyterrain.export.layout import OutputLayout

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


def tables_markdown(results: ExperimentResults) -> tuple[str, str]:
    """``(table1.md, table2.md)`` texts."""
    t1 = "# Table 1 — effect of spherical sub-sampling\n\n" + table_markdown(
        table1_rows(results), 1
    )
    t2 = "# Table 2 — comparison with [23] and QSlim\n\n" + table_markdown(table2_rows(results), 2)
    return t1 + "\n" + table_notes(results, 1), t2 + "\n" + table_notes(results, 2)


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
    wild = wild_maps(results)
    if wild:
        worst = max(wild, key=lambda w: w[2])
        lines.append(
            f"  {len(wild)} of {n_maps} Table 1 maps have wild consequents (most: {worst[0]} "
            f"{worst[1]}, {worst[2]}); see table1.md"
        )
    if any(m.quadric_z_scale is not None for s in results.scenes for m in s.models):
        retried = retried_meshes(results)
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
