"""Benchmark of the scan simulator: a full-resolution scan (486 x 1081 = 525 366 beams).

Run ``python benchmarks/bench_simulate.py [--repeat N] [--scene NAME]``. Prints the median wall
time of ``simulate_scan`` with the terrain generated from scratch ("cold", the figure the budget
of 3 s refers to) and with it cached ("warm", as when several scenes share one terrain), the time
to write the scan and its ground truth, and the peak memory (tracemalloc peak of the cold runs and
the process's maximum resident set size, from an extra cold run: tracemalloc slows numpy down). Budget: <= 3 s and <= 1 GB.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

BUDGET_S = 3.0
BUDGET_BYTES = 1 << 30


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure (default 5)")
    parser.add_argument("--scene", default="close-front", help="scene (default close-front)")
    args = parser.parse_args(argv)

    from fuzzyterrain.simulate import SimulationConfig, simulate_scan, write_simulation
    from fuzzyterrain.simulate.simulate import _terrain

    config = SimulationConfig(scene=args.scene)
    cold, warm = [], []
    for _ in range(args.repeat):
        _terrain.cache_clear()
        t0 = time.perf_counter()
        scan, truth = simulate_scan(config)
        cold.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        simulate_scan(config)
        warm.append(time.perf_counter() - t0)
    # memory in a separate run: tracemalloc slows numpy-heavy code down several times
    _terrain.cache_clear()
    tracemalloc.start()
    simulate_scan(config)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        write_simulation(Path(tmp) / "scan.npz", scan, truth)
        write_s = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: KiB
    n_psi, n_phi = scan.shape
    t_cold = statistics.median(cold)
    print(
        f"scene {args.scene}: {n_psi} x {n_phi} = {n_psi * n_phi} beams, {scan.n_returns} returns"
    )
    print(f"simulate_scan, terrain generated (cold): median {t_cold:.3f} s over {args.repeat} runs")
    print(f"simulate_scan, terrain cached (warm):    median {statistics.median(warm):.3f} s")
    print(f"write scan + truth:                      {write_s:.3f} s")
    print(f"peak memory: tracemalloc {peak / 2**20:.0f} MiB, max RSS {rss / 2**20:.0f} MiB")
    ok = t_cold <= BUDGET_S and max(peak, rss) <= BUDGET_BYTES
    print(f"budget (<= {BUDGET_S:g} s, <= 1 GiB): {'ok' if ok else 'EXCEEDED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
