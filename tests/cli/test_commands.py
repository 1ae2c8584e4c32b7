"""The typed command functions, called in-process without argparse."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fuzzyterrain.cli.map_cmd import map_command
from fuzzyterrain.cli.reproduce_cmd import reproduce_command
from fuzzyterrain.cli.simulate_cmd import simulate_command
from fuzzyterrain.cli.usage import UsageError
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.scan import read_scan


def test_simulate_then_map_command__in_process(tmp_path: Path) -> None:
    scan = tmp_path / "s.npz"
    code = simulate_command(scene="none", out=scan, dpsi_deg=4.24, flat=True, seed=3, quiet=True)
    assert code == 0 and read_scan(scan).shape[0] == 32  # 135 deg / 4.24 deg
    out = tmp_path / "map"
    config = MapConfig.paper(k=3, p=None)
    assert map_command(scan=scan, out=out, config=config, formats=["json"], quiet=True) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["rule_grid"] == "7x4" and sorted(p.name for p in out.iterdir()) == [
        "map.json",
        "summary.json",
    ]


def test_map_command__option_for_another_kind_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match=r"^--topic: for point clouds and bags only"):
        map_command(scan=tmp_path / "s.npz", out=tmp_path / "o", config=MapConfig(), topic="/p")
    assert list(tmp_path.iterdir()) == []


def test_reproduce_command__usage_error_returns_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = reproduce_command(scans=[tmp_path / "s.npz"], out=tmp_path / "o", seed=1)
    assert code == 2
    assert capsys.readouterr().err == (
        "fuzzyterrain: error: --seed applies to the simulated scenes, not to SCAN files\n"
    )
    assert list(tmp_path.iterdir()) == []
