"""The README's Python example runs as written (on a small simulated scan)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan import write_scan
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme__python_api_example_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Runs the README's code; its printed RMSE is recomputed here (fails with a mean absolute
    error for the RMSE in ``evaluate``)."""
    section = README.read_text().split("## Python API", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, flags=re.DOTALL)
    assert code is not None
    scan, _ = simulate_scan(SimulationConfig(scene="far", scanner=ScannerConfig(dpsi_deg=1.0)))
    write_scan(tmp_path / "scan.npz", scan)
    monkeypatch.chdir(tmp_path)
    exec(compile(code.group(1), "README.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    # the printed RMSE: that of the documented map over every raw point in the universe
    fmap = build_map(scan, MapConfig(k=7, p=0.5)).map
    pts = scan.points()
    raw = pts[fmap.partition.contains(pts[:, 0], pts[:, 1])]
    rmse = np.sqrt(np.mean((fmap.elevation(raw[:, 0], raw[:, 1]) - raw[:, 2]) ** 2))
    assert float(out[0]) == pytest.approx(rmse, rel=1e-9)
    assert "'rmse_m'" in out[1]
    assert (tmp_path / "map.json").is_file()
