"""Time and accuracy of the baselines on a seeded synthetic terrain (no simulator needed).

Run: ``python benchmarks/bench_baselines.py [--points N] [--seed S] [--obstacle]``. Raw points are
drawn uniformly over the 20 m × 10 m universe on a smooth height field plus 2 cm noise (and,
with ``--obstacle``, a 1.7 m cylinder of radius 0.25 m at (0.05, 2.94) m); the grid-max sub-sample
(δ = 0.1 m) trains [23] (10 epochs of hybrid learning, and trained to convergence as in the
experiments: every 10th point held out, :class:`~fuzzyterrain.evaluation.config.ExperimentConfig`) and the zero-order models
(among them 27 × 14, 419 parameters, matched to [23]'s 406). RMSE is against all raw points;
QSlim's excludes (and counts) raw points outside its footprint. Needs the ``mesh`` extra for QSlim.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.baselines.anfis_first_order import fit_first_order_anfis
from fuzzyterrain.baselines.planar_mesh import xy_fold_overs
from fuzzyterrain.baselines.qslim import fit_qslim
from fuzzyterrain.evaluation.config import MATCHED_STRUCTURE, ExperimentConfig
from fuzzyterrain.fuzzy.hybrid import fit_elevation_hybrid
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.training import fit_elevation
from fuzzyterrain.subsample.gridmax import grid_max_subsample


def terrain(n: int, seed: int, *, obstacle: bool) -> NDArray[np.float64]:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-10.0, 10.0, n)
    y = rng.uniform(0.0, 10.0, n)
    z = 0.3 * np.sin(0.5 * x) + 0.2 * np.cos(0.7 * y) + 0.005 * x * y + rng.normal(0, 0.02, n)
    if obstacle:
        z = np.where(np.hypot(x - 0.05, y - 2.94) < 0.25, 1.7, z)
    return np.column_stack([x, y, z])


def rmse(z: NDArray[np.float64], ref: NDArray[np.float64]) -> float:
    return float(np.sqrt(np.mean((z - ref) ** 2)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=300_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--obstacle", action="store_true")
    args = parser.parse_args()
    raw = terrain(args.points, args.seed, obstacle=args.obstacle)
    x, y, z = raw.T
    t0 = time.perf_counter()
    grid = grid_max_subsample(raw).points_m
    t_grid = time.perf_counter() - t0
    print(f"raw points {raw.shape[0]}, grid-max points {grid.shape[0]} in {t_grid:.3f} s")
    print(f"{'model':<34}{'train RMSE m':>13}{'raw RMSE m':>12}{'time s':>9}{'params':>8}")

    cfg = ExperimentConfig()
    ten = fit_first_order_anfis(grid)
    held_out = np.arange(grid.shape[0]) % cfg.anfis_holdout == cfg.anfis_holdout - 1
    conv = fit_first_order_anfis(
        grid[~held_out],
        epochs=cfg.anfis_epochs,
        initial_step=cfg.anfis_initial_step,
        tol=cfg.anfis_tol,
        window=cfg.anfis_window,
        validation_m=grid[held_out],
    )
    for label, anfis in (("10 epochs", ten), (f"{conv.history.n_epochs} ep., converged", conv)):
        h = anfis.history
        print(
            f"{'[23] 15x8 ' + label:<34}{h.best_rmse_m:>13.5f}"
            f"{rmse(anfis(x, y), z):>12.5f}{h.fit_time_s + t_grid:>9.2f}{anfis.n_parameters:>8}"
        )
    for k in (7, 3, MATCHED_STRUCTURE[0]):
        part = UnevenPartition.geometric(k=k)
        label = f"{2 * k + 1}x{k + 1}"
        t0 = time.perf_counter()
        fixed = fit_elevation(grid, part)
        t_fixed = time.perf_counter() - t0
        train = rmse(fixed(grid[:, 0], grid[:, 1]), grid[:, 2])
        print(
            f"{'zero order ' + label + ' LSE fixed peaks':<34}{train:>13.5f}"
            f"{rmse(fixed(x, y), z):>12.5f}{t_fixed:>9.3f}{part.n_parameters:>8}"
        )
        hyb = fit_elevation_hybrid(grid, part)
        print(
            f"{'zero order ' + label + ' hybrid, 10 epochs':<34}{hyb.history.best_rmse_m:>13.5f}"
            f"{rmse(hyb.surface(x, y), z):>12.5f}{hyb.history.fit_time_s:>9.3f}"
            f"{part.n_parameters:>8}"
        )
    for n_faces in (1000, 100):
        mesh = fit_qslim(raw, n_faces=n_faces)
        zq, inside = mesh.elevation(x, y)
        report = xy_fold_overs(mesh.vertices_m, mesh.faces)
        print(
            f"{f'QSlim {mesh.n_faces} faces':<34}{'':>13}{rmse(zq[inside], z[inside]):>12.5f}"
            f"{mesh.fit_time_s:>9.2f}{mesh.n_parameters:>8}   outside {int((~inside).sum())}, "
            f"fold-over {'none' if report.ok else report}, z scale {mesh.quadric_z_scale:g}"
        )


if __name__ == "__main__":
    main()
