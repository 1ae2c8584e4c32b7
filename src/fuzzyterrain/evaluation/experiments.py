"""The paper's experiments (Tables 1 and 2) on one or more scans.

Per scene (and seed): the proposed zero-order model for every ``p`` of Table 1 and both rule
structures (15 × 8 and 7 × 4), a zero-order 27 × 14 model (p = 0.5) with [23]'s parameter count,
the library's default map (``MapConfig()``) and the REML-smoothed cells of the smoothing check
(:mod:`~fuzzyterrain.evaluation.extra_checks`), the earlier model [23] (grid-max δ + first-order
Gaussian ANFIS, hybrid learning to convergence) and QSlim meshes. Every model is evaluated on the
same raw point set: all valid returns of the scan inside the 20 m × 10 m universe. Times:

* proposed model: spherical sub-sampling + least squares of ``H`` (the mask is not included);
* [23] and QSlim: Cartesian coordinates of *all* returns + grid-max + training / meshing.

With a ground truth, each model is also scored over the raw points on the ground only (the
beam's ``surface_id`` is 0) and compared with the true ground on the nodes of a grid
over the universe where the reference map (15 × 8, p = 0.5) is reliable (``V ≥ v_min``) and no
obstacle stands, and the obstacle's share of points is counted among the raw points, the
spherical sample (p = 0.5) and the grid-max sample (by the beam's ``surface_id``).

The :class:`~fuzzyterrain.errors.FitWarning` of :func:`fuzzyterrain.mapping.pipeline.build_map` is
silenced while the experiments run (the over-fitted 15 × 8, p = 0.1 maps have rules with wild
consequents by design); the count of each map is in its row instead (``wild_consequents``).
"""

from __future__ import annotations

import logging
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager, nullcontext
from typing import Any

from fuzzyterrain.errors import MissingDependencyError
from fuzzyterrain.evaluation._models import (
    anfis_row,
    fuzzy_rows,
    in_universe,
    matched_row,
    n_returns,
    obstacle_share,
    prepare,
    qslim_row,
)
from fuzzyterrain.evaluation.config import (
    QSLIM_HINT,
    RULE_STRUCTURES,
    ExperimentConfig,
    qslim_available,
)
from fuzzyterrain.evaluation.extra_checks import default_row, smoothing_rows
from fuzzyterrain.evaluation.paper import PAPER_P_VALUES
from fuzzyterrain.evaluation.results import ExperimentResults, FigureData, SceneResult
from fuzzyterrain.evaluation.scenes import SceneInput, SimulatedScene

__all__ = [
    "RULE_STRUCTURES",
    "ExperimentConfig",
    "ProgressCallback",
    "qslim_available",
    "run_experiments",
]

logger = logging.getLogger(__name__)

ProgressCallback = Callable[[int, int, str], None]
"""Called after each step with ``(steps done, steps in all, what was done)``."""


def _blas_limit(threads: int | None) -> AbstractContextManager[Any]:
    if threads is None:
        return nullcontext()
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        logger.debug("threadpoolctl missing; BLAS threads are not limited")
        return nullcontext()
    limit: AbstractContextManager[Any] = threadpool_limits(limits=threads, user_api="blas")
    return limit


@contextmanager
def _fit_warnings_muted() -> Iterator[None]:
    """Ignore :class:`~fuzzyterrain.errors.FitWarning`, restoring the filters afterwards."""
    from fuzzyterrain.errors import FitWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        yield


def _run_scene(
    inp: SceneInput,
    cfg: ExperimentConfig,
    step: Callable[[str], None],
    *,
    seed: int | None,
    skip_qslim: str | None,
    keep: bool,
) -> tuple[SceneResult, FigureData | None]:
    """Every model of one scene, and the figure data if ``keep``."""
    s = prepare(inp, cfg)
    step(f"{inp.name}: loaded")
    fuzzy = fuzzy_rows(s, cfg, step)
    reference = fuzzy["15x8", 0.5]
    s.rows.append(default_row(s, cfg, reference.map))
    step(f"{inp.name}: default")
    s.rows.extend(smoothing_rows(s, cfg))
    step(f"{inp.name}: REML smoothing")
    s.rows.append(matched_row(s, cfg))
    step(f"{inp.name}: 27x14 p=0.5")
    s.rows.append(anfis_row(s, cfg))
    step(f"{inp.name}: [23] 15x8")
    meshes = {}
    for n_faces in cfg.qslim_faces:
        row, mesh = qslim_row(s, n_faces, cfg, reference.map, skip=skip_qslim)
        s.rows.append(row)
        if mesh is not None:
            meshes[n_faces] = mesh
        step(f"{inp.name}: QSlim {n_faces}")
    result = SceneResult(
        name=inp.name,
        source=inp.source,
        seed=seed,
        paper_scene=inp.paper_scene,
        n_returns=n_returns(inp),
        raw_points_in_universe=int(s.raw_m.shape[0]),
        nearest_obstacle_m=inp.nearest_obstacle_m,
        has_truth=inp.truth is not None,
        truth_nodes=0 if s.truth_xyz is None else int(s.truth_xyz.shape[0]),
        obstacle_share=obstacle_share(s, fuzzy["15x8", cfg.share_p].sample, cfg),
        models=tuple(s.rows),
    )
    if not keep:
        return result, None
    figure = FigureData(
        scene=inp.name,
        raw_points_m=s.raw_m,
        training_points_m=reference.sample.points_m[in_universe(reference.sample.points_m, cfg)],
        maps={"7x4 p=0.1": fuzzy["7x4", 0.1].map, "15x8 p=0.5": reference.map},
        meshes=meshes,
    )
    return result, figure


def run_experiments(
    scenes: Sequence[SceneInput | SimulatedScene],
    config: ExperimentConfig | None = None,
    *,
    figure_scene: str | None = "close-front",
    progress: ProgressCallback | None = None,
) -> ExperimentResults:
    """Run Tables 1 and 2 on every scene.

    Parameters
    ----------
    scenes : sequence of SceneInput or SimulatedScene
        Loaded scans, or simulated scenes (simulated one at a time; several seeds of a scene
        are several entries, and each gives a :class:`SceneResult` with its ``seed``).
    config : ExperimentConfig, optional
    figure_scene : str or None, default "close-front"
        Scene whose models are kept for Figs. 4–7, at its first seed (the first scene if it is
        not among them; ``None``: keep none).
    progress : callable, optional
        See :data:`ProgressCallback`.

    Returns
    -------
    ExperimentResults

    Raises
    ------
    MissingDependencyError
        If ``config.qslim`` is true and pymeshlab is missing.
    """
    cfg = ExperimentConfig() if config is None else config
    if not scenes:
        msg = "run_experiments needs at least one scene."
        raise ValueError(msg)
    skip_qslim = None
    if cfg.qslim is False:
        skip_qslim = "not run (QSlim disabled)"
    elif not qslim_available():
        if cfg.qslim:
            raise MissingDependencyError(QSLIM_HINT)
        skip_qslim = QSLIM_HINT
    names = [sc.name for sc in scenes]
    seeds = [sc.seed if isinstance(sc, SimulatedScene) else None for sc in scenes]
    pairs = list(zip(names, seeds, strict=True))
    if len(set(pairs)) != len(pairs):
        msg = f"scene names must be distinct for each seed, got {pairs}."
        raise ValueError(msg)
    fig_name = None if figure_scene is None else figure_scene if figure_scene in names else names[0]
    per_scene = 1 + len(RULE_STRUCTURES) * len(PAPER_P_VALUES) + 4 + len(cfg.qslim_faces)
    total, done = per_scene * len(scenes), 0

    def step(label: str) -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total, label)

    t_start = time.perf_counter()
    out: list[SceneResult] = []
    figure: FigureData | None = None
    with _blas_limit(cfg.blas_threads), _fit_warnings_muted():
        for spec, seed in zip(scenes, seeds, strict=True):
            inp = spec.load() if isinstance(spec, SimulatedScene) else spec
            keep = figure is None and inp.name == fig_name
            result, fig = _run_scene(inp, cfg, step, seed=seed, skip_qslim=skip_qslim, keep=keep)
            out.append(result)
            figure = fig if fig is not None else figure
            logger.debug("%s: done", inp.name)
    return ExperimentResults(
        config=cfg, scenes=tuple(out), figure=figure, run_time_s=time.perf_counter() - t_start
    )
