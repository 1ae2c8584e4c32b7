"""What a ``fuzzyterrain map SCAN --format json`` process imports: only what that run uses (the
issue's target: the whole process within 1.5 x a bare ``python -c "import numpy, scipy.linalg"``;
``benchmarks/bench_map.py`` measures it)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

from fuzzyterrain.scan import RangeScan, write_scan

NOT_FOR_JSON = (
    "fuzzyterrain.baselines",
    "fuzzyterrain.evaluation",
    "fuzzyterrain.export.geotiff",
    "fuzzyterrain.export.mesh",
    "fuzzyterrain.export.plot",
    "fuzzyterrain.fuzzy.hybrid",
    "fuzzyterrain.fuzzy.structure",
    "fuzzyterrain.scan.readers",
    "fuzzyterrain.simulate",
    "laspy",
    "matplotlib",
    "rasterio",
    "rosbags",
    "scipy.interpolate",
    "scipy.ndimage",
    "scipy.optimize",
    "scipy.spatial",
    "scipy.stats",
    "sqlite3",
)
"""Modules for other formats, sources, training methods or commands."""


def test_map_json__imports_nothing_the_run_does_not_use(
    tmp_path: Path, make_ground_scan: Callable[..., RangeScan]
) -> None:
    scan = write_scan(tmp_path / "scan.npz", make_ground_scan(dpsi_deg=1.0, noise_m=0.01))
    code = (
        "import json, sys\n"
        "from fuzzyterrain.cli.main import main\n"
        "code = main(['map', sys.argv[1], '--format', 'json', '--out', sys.argv[2], '--quiet'])\n"
        "print(json.dumps([code, sorted(sys.modules)]))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(scan), str(tmp_path / "out")],
        capture_output=True,
        text=True,
        check=True,
        env=os.environ.copy(),
        timeout=300,
    )
    exit_code, modules = json.loads(out.stdout)
    assert exit_code == 0
    assert "fuzzyterrain.mapping.pipeline" in modules  # the run ran
    loaded = [m for m in NOT_FOR_JSON if any(n == m or n.startswith(f"{m}.") for n in modules)]
    assert loaded == []


def test_subpackages__reached_as_attributes_on_first_use() -> None:
    """From a probe: ``import fuzzyterrain as ft; ft.simulate.read_ground_truth`` (as
    docs/simulation.md writes it) raised AttributeError without ``import fuzzyterrain.simulate``;
    the plain import still imports none of them."""
    code = (
        "import sys, fuzzyterrain as ft\n"
        "assert 'fuzzyterrain.simulate' not in sys.modules\n"
        "assert callable(ft.simulate.read_ground_truth) and ft.export.__name__ == 'fuzzyterrain.export'\n"
        "print('ok')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert done.returncode == 0 and done.stdout == "ok\n", done.stderr
