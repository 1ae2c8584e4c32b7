"""Every script in examples/ runs as shown in the documentation (in a fresh folder)."""

from __future__ import annotations

import json
import runpy
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzyterrain as ft
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def scan() -> ft.RangeScan:
    config = SimulationConfig(scene="close-front", scanner=ScannerConfig(dpsi_deg=1.0))
    return simulate_scan(config)[0]


@pytest.fixture
def folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, scan: ft.RangeScan) -> Path:
    """A fresh working folder holding ``scan.npz`` and its ``map.json``."""
    ft.write_scan(tmp_path / "scan.npz", scan)
    ft.save_map(tmp_path / "map.json", ft.build_map(scan, ft.MapConfig.paper()).map)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["example"])
    return tmp_path


def run(name: str) -> dict[str, Any]:
    return runpy.run_path(str(EXAMPLES / name), run_name="__main__")


def test_examples__each_has_a_test() -> None:
    tested = {"map_simulated_scan.py", "step_by_step.py", "query_map.py"}
    tested |= {"map_json_without_fuzzyterrain.py", "export_geotiff.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_map_simulated_scan__writes_scan_and_map(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    run("map_simulated_scan.py")
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "15x8 rules, 143 parameters"
    assert 0.0 < float(out[2].split()[1]) < 0.2  # RMSE in metres
    fmap = ft.load_map(tmp_path / "map.json")
    assert fmap.elevation_surface.consequents.shape == (15, 8)
    assert ft.read_scan(tmp_path / "scan.npz").shape == (136, 1081)


def test_step_by_step__matches_build_map(folder: Path, capsys: pytest.CaptureFixture[str]) -> None:
    names = run("step_by_step.py")
    reference = ft.build_map(ft.read_scan(folder / "scan.npz"), ft.MapConfig.paper()).map
    x, y = names["x"], names["y"]
    np.testing.assert_array_equal(names["z"], reference.elevation(x, y))
    np.testing.assert_array_equal(names["v"], reference.reliability(x, y))
    assert capsys.readouterr().out.splitlines()[-1] == "exact round trip: True"


def test_query_map__prints_one_row_per_point(
    folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    names = run("query_map.py")
    rows = capsys.readouterr().out.splitlines()
    assert len(rows) == 1 + names["x_m"].size
    assert rows[-1].split()[2:] == ["nan"] * 4  # (12, 5) is outside the universe
    reference = ft.load_map(folder / "map.json")
    np.testing.assert_array_equal(
        names["masked_m"], reference.masked_elevation(names["x_m"], names["y_m"])
    )


def test_map_json_without_fuzzyterrain__equals_fuzzyterrain(folder: Path) -> None:
    names = run("map_json_without_fuzzyterrain.py")
    doc = json.loads((folder / "map.json").read_text())
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.uniform(-11, 11, 2000), np.asarray(doc["x_peaks_m"])])
    y = np.concatenate([rng.uniform(-1, 11, 2000), np.asarray(doc["y_peaks_m"][:1] * 15)])
    expected = ft.load_map(folder / "map.json").elevation(x, y)
    np.testing.assert_allclose(names["elevation"](doc, x, y), expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(np.isnan(names["elevation"](doc, x, y)), np.isnan(expected))


def test_export_geotiff__writes_three_bands(
    folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("rasterio")
    run("export_geotiff.py")
    out = capsys.readouterr().out
    assert "201 x 101 pixels, 3 bands ('elevation', 'reliability', 'masked_elevation')" in out
    assert (folder / "grid.npz").is_file()
