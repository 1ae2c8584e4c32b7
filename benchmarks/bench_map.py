"""Speed and memory of the core pipeline on a full-resolution scan (issue: core targets).

Run: ``python benchmarks/bench_map.py [--repeat N]``. Prints the median time of each stage, its
target, and the same-run baseline ``scipy.interpolate.LSQBivariateSpline`` (kx = ky = 1, knots at
the inner peaks: the same least-squares problem) on the same training points. The default
pipeline (robust ground, REML smoothing) is timed beside the paper preset, its robust fit and its
smoothing choice beside the plain training, and a whole ``fuzzyterrain map SCAN --format json``
process beside a bare ``python -c "import numpy, scipy.linalg"``. A ratio target is decided on
the median of paired runs (:func:`paired_s`); its row prints the measured median time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from typing import Any

from scipy.interpolate import LSQBivariateSpline

from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.robust import fit_ground
from fuzzyterrain.fuzzy.selection import choose_smoothing
from fuzzyterrain.fuzzy.training import fit_elevation
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.metrics import evaluate_inside
from fuzzyterrain.mapping.pipeline import build_map, universe_points
from fuzzyterrain.mapping.reliability import fit_reliability
from fuzzyterrain.scan.npz import write_scan
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan
from fuzzyterrain.subsample.spherical import spherical_subsample


def median_s(fn: Callable[[], Any], repeat: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def paired_s(
    fn: Callable[[], Any], base: Callable[[], Any], repeat: int
) -> tuple[float, float, float]:
    """Medians of ``fn`` and ``base`` run in pairs, and the median of the pairs' ratios.

    Each repetition times ``fn`` and ``base`` back to back, so a change of the machine's load
    during the run weighs on both of a pair: the ratio of a pair is what this shared machine can
    compare, the median over pairs what is quoted. The order alternates from pair to pair (``fn``
    first, then ``base`` first), so that a steady drift does not favour either.
    """
    fn(), base()  # warm-up
    pairs = []
    for k in range(repeat):
        first, second = (fn, base) if k % 2 == 0 else (base, fn)
        t0 = time.perf_counter()
        first()
        t1 = time.perf_counter()
        second()
        t2 = time.perf_counter()
        pairs.append((t1 - t0, t2 - t1) if k % 2 == 0 else (t2 - t1, t1 - t0))
    a, b = zip(*pairs, strict=True)
    ratio = statistics.median(x / y for x, y in pairs)
    return statistics.median(a), statistics.median(b), ratio


def ratio_row(name: str, seconds: float, ratio: float, limit: float, base: str, note: str) -> bool:
    """A row whose target is a ratio: the measured median, then ``ratio <= limit`` decided."""
    ok = ratio <= limit
    target = f"≤ {limit:g}x {base}"
    print(
        f"{name:<44} {seconds * 1e3:9.2f} ms   {target:>12}  {'PASS' if ok else 'FAIL'}  "
        f"{ratio:.2f}x {base} (median of paired runs); {note}"
    )
    return ok


def row(name: str, seconds: float, target_s: float | None, note: str = "") -> bool:
    ok = target_s is None or seconds <= target_s
    target = f"≤ {target_s * 1e3:7.1f} ms" if target_s is not None else " " * 12
    verdict = "" if target_s is None else ("PASS" if ok else "FAIL")
    print(f"{name:<44} {seconds * 1e3:9.2f} ms   {target}  {verdict:4}  {note}")
    return ok


def process(
    args: list[str] | Callable[[], list[str]], *, bytecode: bool = True
) -> Callable[[], None]:
    """A callable that runs ``args`` as a subprocess (output captured, failure raised); a
    callable ``args`` gives the arguments of each run (e.g. a new output folder each time).

    ``bytecode``: let Python cache compiled modules, as an installed package has them (even if
    ``PYTHONDONTWRITEBYTECODE`` is set here); ``False`` keeps the environment as it is.
    """
    env = dict(os.environ)
    if bytecode:
        env.pop("PYTHONDONTWRITEBYTECODE", None)

    def run() -> None:
        subprocess.run(args() if callable(args) else args, check=True, capture_output=True, env=env)

    return run


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=30)
    args = parser.parse_args()
    n = args.repeat

    scan, _ = simulate_scan(SimulationConfig(scene="close-front", seed=0))
    config = MapConfig.paper(p=0.5)
    part = config.partition()
    sample = spherical_subsample(scan, 0.5)
    pts = sample.points_m
    train = pts[part.contains(pts[:, 0], pts[:, 1])]
    raw = universe_points(scan, part)
    print(
        f"scan: {scan.shape[0]} x {scan.shape[1]} beams = {scan.range_m.size}, "
        f"{scan.n_returns} returns, {raw.shape[0]} raw points in the universe; "
        f"p = 0.5 keeps {sample.n_points} beams, {train.shape[0]} in the universe"
    )
    print(f"{f'stage (median of {n})':<44} {'time':>12}   {'target':>12}")
    ok = True
    ok &= row(
        "spherical sub-sampling p = 0.5", median_s(lambda: spherical_subsample(scan, 0.5), n), 2e-3
    )
    t_fit = median_s(lambda: fit_elevation(train, part), n)
    ok &= row(f"train 15 x 8 on {train.shape[0]} points", t_fit, 3e-3)
    x, y, z = train.T
    kx, ky = part.x.peaks_m[1:-1], part.y.peaks_m[1:-1]
    bbox = list(part.bounds_m)
    t_spl = median_s(
        lambda: LSQBivariateSpline(x, y, z, kx, ky, kx=1, ky=1, bbox=bbox), max(3, n // 5)
    )
    row(
        "  baseline LSQBivariateSpline (same LSQ)", t_spl, None, f"ours {t_spl / t_fit:.1f}x faster"
    )
    ok &= row(
        "reliability mask (cell 0.1 m)", median_s(lambda: fit_reliability(train, part), n), 5e-3
    )
    result = build_map(scan, config)
    t_rmse = median_s(lambda: evaluate_inside(result.map, universe_points(scan, part)), n)
    ok &= row(f"RMSE over {raw.shape[0]} raw points (incl. xyz)", t_rmse, 10e-3)
    t_all = median_s(lambda: build_map(scan, config), n)
    ok &= row("whole pipeline: map + mask + RMSE", t_all, 25e-3, "paper's Matlab: 22 s")
    t_map = median_s(lambda: build_map(scan, config, evaluate=False), n)
    row("  the same, evaluate=False (no RMSE)", t_map, None, f"saves {1 - t_map / t_all:.0%}")
    t_default, t_paper, r_default = paired_s(
        lambda: build_map(scan, MapConfig()), lambda: build_map(scan, config), max(5, n // 3)
    )
    ok &= ratio_row(
        "default (robust, auto) pipeline",
        t_default,
        r_default,
        3,
        "paper",
        f"paper preset {t_paper * 1e3:.1f} ms",
    )
    default = build_map(scan, MapConfig())
    dpart = default.map.partition
    dpts = default.sample.points_m
    dtrain = dpts[dpart.contains(dpts[:, 0], dpts[:, 1])]
    x, y, z = (c.copy() for c in dtrain.T)
    lam = default.smoothing

    def plain() -> None:
        fit_elevation(dtrain, dpart)

    def robust() -> int:
        return fit_ground(NormalEquations.from_points(dpart, x, y, z), smoothing=lam).iterations

    def auto() -> None:
        choose_smoothing(NormalEquations.from_points(dpart, x, y, z), criterion="reml")

    t_robust, t_plain, r_robust = paired_s(robust, plain, n)
    row(f"  plain LSE training {dpart.shape[0]} x {dpart.shape[1]} (default's data)", t_plain, None)
    ok &= ratio_row(
        "  robust ground fit (at the chosen weight)",
        t_robust,
        r_robust,
        5,
        "plain",
        f"{robust()} iterations",
    )
    t_auto, t_plain2, r_auto = paired_s(auto, plain, n)
    ok &= ratio_row(
        "  automatic smoothing (REML choice)",
        t_auto,
        r_auto,
        3,
        "plain",
        f"plain {t_plain2 * 1e3:.2f} ms",
    )
    tracemalloc.start()
    build_map(scan, config)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    peak_ok = peak <= 100e6
    print(
        f"{'peak extra memory of build_map':<44} {peak / 1e6:9.1f} MB   ≤     100 MB  {'PASS' if peak_ok else 'FAIL'}"
    )
    help_times = []
    for _ in range(5):
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "fuzzyterrain.cli", "--help"], check=True, capture_output=True
        )
        help_times.append(time.perf_counter() - t0)
    ok &= row("fuzzyterrain --help (subprocess)", statistics.median(help_times), 0.3)
    with tempfile.TemporaryDirectory() as tmp:
        small, _ = simulate_scan(
            SimulationConfig(
                scene="close-front", seed=0, scanner=ScannerConfig(dphi_deg=1.0, dpsi_deg=1.0)
            )
        )
        scan_file = write_scan(os.path.join(tmp, "small.npz"), small)
        bare = process([sys.executable, "-c", "import numpy, scipy.linalg"])
        runs = iter(range(10**6))

        def map_args() -> list[str]:  # a new output folder each run, as a first map has
            out = os.path.join(tmp, f"out{next(runs)}")
            return [
                *(sys.executable, "-m", "fuzzyterrain", "map", str(scan_file)),
                *("--format", "json", "--out", out),
            ]

        t_proc, t_bare, r_proc = paired_s(process(map_args), bare, 9)
        row('  python -c "import numpy, scipy.linalg"', t_bare, None)
        ok &= ratio_row(
            f"fuzzyterrain map ({small.shape[0]} x {small.shape[1]} scan) --format json",
            t_proc,
            r_proc,
            1.5,
            "bare",
            "bare: the import above",
        )
        if os.environ.get("PYTHONDONTWRITEBYTECODE"):
            t_cold, _, r_cold = paired_s(process(map_args, bytecode=False), bare, 9)
            row(
                "  the same, compiling every module (no bytecode)",
                t_cold,
                None,
                f"{r_cold:.2f}x bare (paired); PYTHONDONTWRITEBYTECODE is set",
            )
    assert result.evaluation is not None
    print(
        f"RMSE of that map: {result.evaluation.rmse_m:.4f} m over "
        f"{result.evaluation.raw_points_in_universe} raw points"
    )
    return 0 if ok and peak_ok else 1


if __name__ == "__main__":
    sys.exit(main())
