"""RMSE against parameters: the automatic rule structures beside the paper's and the baselines.

For one scene, :func:`pareto_scene` builds the map of ``structure="auto"`` with the largest
budget of :data:`PARETO_BUDGETS` (the experiment's map settings, 15 × 8's universe, ``p = 0.5``)
and, for every budget, fits its best candidate within that budget (:meth:`StructureSearch.
best_within <fuzzyterrain.fuzzy.structure.StructureSearch.best_within>`: the refinement passes
through the smaller structures first; at 39 and 143 parameters, the sizes of 7 × 4 and 15 × 8,
also a search with that budget, whose sweeps include eq. 3 at that size: the lower score wins)
with the experiment's fitter. Each is scored like Table 1:
the RMSE over all raw returns in the universe. The comparison points come from the experiment's
rows (:class:`~fuzzyterrain.evaluation.results.SceneResult`): the paper's 15 × 8 and 7 × 4 at
``p = 0.5``, [23] and the QSlim meshes (their RMSE is over the raw returns inside the mesh
footprint; a mesh that was not built is listed with its reason). :func:`write_pareto` writes
``pareto.md``, ``pareto.json`` and, with matplotlib, ``pareto.png``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from fuzzyterrain.evaluation.config import ExperimentConfig
from fuzzyterrain.evaluation.results import ExperimentResults, SceneResult
from fuzzyterrain.evaluation.scenes import SceneInput, SimulatedScene
from fuzzyterrain.export.plot import plain_text

if TYPE_CHECKING:
    from fuzzyterrain.fuzzy.structure import StructureSearch

__all__ = [
    "PARETO_BUDGETS",
    "PARETO_FILES",
    "ParetoPoint",
    "ParetoScene",
    "pareto_markdown",
    "pareto_report",
    "pareto_scene",
    "write_pareto",
]

PARETO_BUDGETS = (20, 30, 39, 50, 80, 143, 200, 300, 500, 700, 1000)
"""Parameter budgets of the automatic structures (the paper's count: rules plus MFs; 39 and 143
are 7 × 4's and 15 × 8's)."""
PARETO_FILES = ("pareto.md", "pareto.json", "pareto.png")
"""What :func:`write_pareto` writes (``pareto.png`` only with matplotlib)."""
_DIRECT = (39, 143)  # 7 x 4's and 15 x 8's parameters: searched with these budgets too
_COMPARED = ("15x8 p=0.5", "7x4 p=0.5", "15x8 [23]", "qslim 1000", "qslim 100")


@dataclass(frozen=True, slots=True, kw_only=True)
class ParetoPoint:
    """One model of the comparison.

    Attributes
    ----------
    model : str
        ``"auto ≤ 143"``, or a key of the experiment's rows (``"15x8 p=0.5"``, ``"qslim 100"``).
    parameters : int or None
    rmse_m : float or None
        RMSE over the raw returns in the universe (QSlim: inside its footprint), metres.
    rule_grid : str or None
    status : str
        ``"ok"`` or why the model is missing.
    """

    model: str
    parameters: int | None
    rmse_m: float | None
    rule_grid: str | None = None
    status: str = "ok"


@dataclass(frozen=True, slots=True, kw_only=True)
class ParetoScene:
    """The comparison of one scene.

    Attributes
    ----------
    scene : str
    auto : tuple of ParetoPoint
        One per budget (a structure reached by several budgets is listed once).
    compared : tuple of ParetoPoint
        The paper's structures, [23] and the QSlim meshes.
    dominated : dict of str to bool
        For the paper's 15 × 8 and 7 × 4: whether an automatic structure has at most as many
        parameters and a lower RMSE.
    search_time_s : float
        Time of the search with the largest budget.
    """

    scene: str
    auto: tuple[ParetoPoint, ...]
    compared: tuple[ParetoPoint, ...]
    dominated: dict[str, bool]
    search_time_s: float


def pareto_scene(
    inp: SceneInput,
    config: ExperimentConfig,
    result: SceneResult,
    *,
    budgets: tuple[int, ...] = PARETO_BUDGETS,
) -> ParetoScene:
    """The automatic structures of ``inp`` for each budget and the compared models of ``result``
    (the experiment's rows of the same scene)."""
    import warnings

    from fuzzyterrain.errors import FitWarning
    from fuzzyterrain.mapping.pipeline import build_map
    from fuzzyterrain.mapping.stages import FITTERS, choose_structure

    if not isinstance(inp, SceneInput) or not isinstance(result, SceneResult):
        msg = f"inp and result must be a SceneInput and a SceneResult, got {type(inp).__name__}."
        raise TypeError(msg)
    cfg = replace(config.map, k=7, p=0.5, structure="auto", max_parameters=max(budgets))
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        res = build_map(inp.scan, cfg, evaluate=False)
        search = cast("StructureSearch", res.structure)  # set: structure="auto"
        part = res.map.partition
        pts = res.sample.points_m
        train = pts[part.contains(pts[:, 0], pts[:, 1])]
        raw = inp.scan.points()
        raw = raw[part.contains(raw[:, 0], raw[:, 1])]
        auto: list[ParetoPoint] = []
        seen: set[tuple[tuple[float, ...], tuple[float, ...]]] = set()
        for b in sorted(budgets):
            cand = search.best_within(b)
            if b in _DIRECT:  # the sweeps at the paper's own sizes, too
                own = replace(cfg, max_parameters=b)
                direct = choose_structure(train, raw, config.map.partition(), own).chosen
                cand = min(cand, direct, key=lambda c: c.score_m2)
            if (cand.x_peaks_m, cand.y_peaks_m) in seen:
                continue
            seen.add((cand.x_peaks_m, cand.y_peaks_m))
            surface = FITTERS[cfg.train](train, cand.partition(), cfg).surface
            err = surface(raw[:, 0], raw[:, 1]) - raw[:, 2]
            grid = f"{cand.shape[0]}x{cand.shape[1]}"
            rmse = float(np.sqrt(np.mean(err**2)))
            auto.append(
                ParetoPoint(
                    model=f"auto ≤ {b}", parameters=cand.parameters, rmse_m=rmse, rule_grid=grid
                )
            )
    compared = tuple(_compared(result, key) for key in _COMPARED)
    dominated = {p.model: any(_dominates(a, p) for a in auto) for p in compared[:2]}
    return ParetoScene(
        scene=inp.name,
        auto=tuple(auto),
        compared=compared,
        dominated=dominated,
        search_time_s=time.perf_counter() - t0,
    )


def _compared(result: SceneResult, key: str) -> ParetoPoint:
    row = result.model(key)
    if row is None:
        return ParetoPoint(model=key, parameters=None, rmse_m=None, status="not in the results")
    return ParetoPoint(
        model=key,
        parameters=row.parameters,
        rmse_m=row.rmse_m,
        rule_grid=row.rule_grid,
        status=row.status,
    )


def _dominates(a: ParetoPoint, p: ParetoPoint) -> bool:
    """Whether ``a`` has at most ``p``'s parameters and a lower RMSE."""
    if None in (a.parameters, a.rmse_m, p.parameters, p.rmse_m):
        return False
    return bool(a.parameters <= p.parameters and a.rmse_m < p.rmse_m)  # type: ignore[operator]


def _cm(v: float | None) -> str:
    return "–" if v is None else f"{v * 100:.2f}"


def pareto_markdown(scenes: tuple[ParetoScene, ...]) -> str:
    """One table per scene: model, rule grid, parameters, RMSE (cm); and the dominance lines."""
    lines = [
        "# RMSE against parameters: automatic rule structures (issue 10)",
        "",
        "RMSE over all raw returns in the universe (QSlim: inside its mesh footprint), cm. "
        '`auto ≤ N`: `structure="auto"` with a budget of N parameters (rules + MFs), fitted '
        "like the paper's maps (p = 0.5).",
    ]
    for sc in scenes:
        lines += ["", f"## {sc.scene}", "", "| model | rule grid | parameters | RMSE (cm) |"]
        lines.append("| --- | --- | ---: | ---: |")
        for p in (*sc.auto, *sc.compared):
            if p.status != "ok":
                lines.append(f"| {p.model} | – | – | {p.status} |")
                continue
            lines.append(f"| {p.model} | {p.rule_grid or '–'} | {p.parameters} | {_cm(p.rmse_m)} |")
        lines.append("")
        for model, yes in sc.dominated.items():
            verdict = "dominated" if yes else "NOT dominated"
            lines.append(f"- {model}: {verdict} by an automatic structure.")
        lines.append(f"- search and fits: {sc.search_time_s:.1f} s.")
    return "\n".join(lines) + "\n"


def _figure(scenes: tuple[ParetoScene, ...], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(scenes), figsize=(4.2 * len(scenes), 3.8), squeeze=False)
    markers = dict(zip(_COMPARED, ("s", "D", "^", "v", "P"), strict=True))
    for ax, sc in zip(axes[0], scenes, strict=True):
        xs = [p.parameters for p in sc.auto]
        ys = [p.rmse_m * 100 for p in sc.auto if p.rmse_m is not None]
        ax.plot(xs, ys, "o-", label="auto (budgets 20–1000)")
        for p in sc.compared:
            if p.status == "ok" and p.rmse_m is not None:
                ax.plot(p.parameters, p.rmse_m * 100, markers[p.model], label=p.model, ms=8)
        ax.set_xscale("log")
        ax.set_xlabel("parameters")
        ax.set_ylabel("RMSE (cm)")
        ax.set_title(plain_text(sc.scene))
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_pareto(out: Path, scenes: tuple[ParetoScene, ...]) -> list[str]:
    """Write ``pareto.md``, ``pareto.json`` and (with matplotlib) ``pareto.png`` into ``out``;
    returns the names written."""
    from fuzzyterrain.export.map_json import write_json_atomic

    out = Path(out)
    (out / "pareto.md").write_text(pareto_markdown(scenes), encoding="utf-8")
    write_json_atomic(out / "pareto.json", {"scenes": [asdict(sc) for sc in scenes]})
    written = ["pareto.md", "pareto.json"]
    try:
        _figure(scenes, out / "pareto.png")
    except ImportError:
        return written
    return [*written, "pareto.png"]


def pareto_report(
    out: Path,
    inputs: Sequence[SceneInput | SimulatedScene],
    config: ExperimentConfig,
    results: ExperimentResults,
) -> list[str]:
    """:func:`pareto_scene` for every input of ``results`` at the first seed (simulated scenes
    are simulated again; each is compared with its own seed's rows), written by
    :func:`write_pareto` into ``out``; returns the names written."""
    rows = {(sc.name, sc.seed): sc for sc in results.scenes}
    first = results.seeds[0]
    scenes = []
    for item in inputs:
        seed = item.seed if isinstance(item, SimulatedScene) else None
        if seed != first:
            continue
        inp = item.load() if isinstance(item, SimulatedScene) else item
        scenes.append(pareto_scene(inp, config, rows[(inp.name, seed)]))
    return write_pareto(out, tuple(scenes))
