"""The README's Python example runs as written (on a small simulated scan)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fuzzyterrain.scan import write_scan
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme__python_api_example_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    section = README.read_text().split("## Python API", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, flags=re.DOTALL)
    assert code is not None
    scan, _ = simulate_scan(SimulationConfig(scene="far", scanner=ScannerConfig(dpsi_deg=1.0)))
    write_scan(tmp_path / "scan.npz", scan)
    monkeypatch.chdir(tmp_path)
    exec(compile(code.group(1), "README.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert 0.0 < float(out[0]) < 0.2  # the printed RMSE in metres
    assert "'rmse_m'" in out[1]
    assert (tmp_path / "map.json").is_file()
