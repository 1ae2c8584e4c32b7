"""Cost of the rule-structure search (issue 10: ≤ 2 s per scan on this 2-core machine).

``python benchmarks/bench_structure.py``: for each simulated scene (seed 0, full resolution), the
median over 3 runs of ``structure_time_s`` of ``build_map(scan, MapConfig.paper() with
structure="auto", max_parameters=143, evaluate=False)``, beside the fixed 15 × 8 paper map of the
same scan measured in the same run (the ratio is printed).
"""

from __future__ import annotations

import statistics
import sys
import time
from dataclasses import replace

from fuzzyterrain.evaluation.scenes import SimulatedScene
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map

TARGET_S = 2.0
RUNS = 3


def main() -> int:
    paper = MapConfig.paper()
    auto = replace(paper, structure="auto", max_parameters=143)
    print(f"{'scene':<12} {'search s':>9} {'fixed map s':>12} {'ratio':>7}  target ≤ {TARGET_S} s")
    ok = True
    for scene in ("none", "far", "close-side", "close-front"):
        scan = SimulatedScene(scene=scene, seed=0).load().scan
        searches, fixed = [], []
        for _ in range(RUNS):
            searches.append(build_map(scan, auto, evaluate=False).timings_s["structure_time_s"])
            t0 = time.perf_counter()
            build_map(scan, paper, evaluate=False)
            fixed.append(time.perf_counter() - t0)
        s, f = statistics.median(searches), statistics.median(fixed)
        ok &= s <= TARGET_S
        verdict = "PASS" if s <= TARGET_S else "FAIL"
        print(f"{scene:<12} {s:>9.3f} {f:>12.3f} {s / f:>6.1f}x  {verdict}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
