"""``fuzzyterrain map`` computes only what it writes: ``--format json`` (the model alone) never
samples the map on the grid, so the robust fit's ``elevation_std_m`` layer never factorises the
posterior."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from fuzzyterrain.cli.main import main
from fuzzyterrain.mapping import ground_layers
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.scan import RangeScan, write_scan


@pytest.fixture
def scan_file(tmp_path: Path, make_ground_scan: Callable[..., RangeScan]) -> Path:
    return write_scan(tmp_path / "scan.npz", make_ground_scan(dpsi_deg=1.0, noise_m=0.01))


@pytest.fixture
def calls(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Names of the spied functions, one entry per call: ``FuzzyElevationMap.sample`` and the
    posterior factorisation of the ``elevation_std_m`` layer."""
    seen: list[str] = []

    def spy(name: str, function: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            seen.append(name)
            return function(*args, **kwargs)

        return wrapper

    monkeypatch.setattr(FuzzyElevationMap, "sample", spy("sample", FuzzyElevationMap.sample))
    monkeypatch.setattr(
        ground_layers, "smoothing_path", spy("smoothing_path", ground_layers.smoothing_path)
    )
    return seen


def test_map__json_alone_never_samples_the_map(
    tmp_path: Path, scan_file: Path, calls: list[str]
) -> None:
    out = tmp_path / "out"
    assert main(["map", str(scan_file), "--format", "json", "--out", str(out), "--quiet"]) == 0
    assert sorted(f.name for f in out.iterdir()) == ["map.json", "summary.json"]
    assert calls == []


def test_map__formats_with_a_grid_sample_it_once(
    tmp_path: Path, scan_file: Path, calls: list[str]
) -> None:
    out = tmp_path / "out"
    args = ["map", str(scan_file), "--format", "json,grid,ply", "--out", str(out), "--quiet"]
    assert main(args) == 0
    assert sorted(f.name for f in out.iterdir()) == [
        "grid.npz",
        "map.json",
        "map.ply",
        "summary.json",
    ]
    assert calls == ["sample", "smoothing_path"]
