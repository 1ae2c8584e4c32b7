"""``fuzzyterrain map --structure auto [--max-parameters N | --target-rmse M]`` (issue 10)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.cli.main import main
from fuzzyterrain.export.map_json import load_map
from fuzzyterrain.scan import RangeScan, write_scan


@pytest.fixture
def scan_file(tmp_path: Path, make_ground_scan: Callable[..., RangeScan]) -> Path:
    return write_scan(tmp_path / "scan.npz", make_ground_scan(dpsi_deg=1.0, noise_m=0.01))


def test_map__structure_auto_writes_the_chosen_peaks_and_the_search(
    tmp_path: Path, scan_file: Path
) -> None:
    """The chosen structure is stored as peaks in map.json (read back unchanged) and the search
    in summary.json. Catches: map.json keeping the fixed peaks, or a summary without the
    candidates, their scores and the time."""
    out = tmp_path / "out"
    args = ["-q", "map", str(scan_file), "--out", str(out), "--preset", "paper"]
    assert main([*args, "--structure", "auto", "--max-parameters", "60", "--format", "json"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    search = summary["structure_search"]
    assert summary["parameters"] == search["chosen"]["parameters"] <= 60
    assert search["candidates_tried"] == len(search["candidates"]) > 5
    assert search["search_time_s"] > 0 and summary["structure_time_s"] >= search["search_time_s"]
    assert summary["config"]["structure"] == "auto"
    m = load_map(out / "map.json")
    np.testing.assert_array_equal(m.partition.x.peaks_m, search["chosen"]["x_peaks_m"])
    np.testing.assert_array_equal(m.partition.y.peaks_m, search["chosen"]["y_peaks_m"])
    raw = json.loads((out / "map.json").read_text())
    assert raw["x_peaks_m"] == search["chosen"]["x_peaks_m"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--max-parameters", "50"], "error: --max-parameters needs --structure auto"),
        (["--target-rmse", "0.01"], "error: --target-rmse needs --structure auto"),
        (
            ["--structure", "auto", "--max-parameters", "50", "--target-rmse", "0.01"],
            "error: --max-parameters and --target-rmse exclude each other",
        ),
        (["--structure", "auto", "--max-parameters", "7"], "--max-parameters must be"),
        (["--structure", "auto", "--max-parameters", "2001"], "--max-parameters must be"),
        (["--structure", "auto", "--target-rmse", "0"], "--target-rmse must be"),
        (["--structure", "auto", "--target-rmse", "inf"], "--target-rmse must be"),
        (["--structure", "grid"], "invalid choice: 'grid'"),
    ],
)
def test_map__structure_option_errors_are_one_line_usage_errors(
    tmp_path: Path,
    scan_file: Path,
    capsys: pytest.CaptureFixture[str],
    extra: list[str],
    message: str,
) -> None:
    """Each bad combination is a one-line usage error (exit 2) and leaves no output. Catches: a
    budget silently ignored with the fixed structure, or both options accepted at once."""
    out = tmp_path / "out"
    try:
        code = main(["map", str(scan_file), "--out", str(out), *extra])
    except SystemExit as exc:  # argparse's own choice check
        code = exc.code  # type: ignore[assignment]
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and "Traceback" not in err
    assert not out.exists()
