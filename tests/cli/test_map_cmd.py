from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain._text import counted
from fuzzyterrain.cli.main import main
from fuzzyterrain.export.map_json import load_map
from fuzzyterrain.scan import RangeScan, write_scan


@pytest.fixture
def scan_file(tmp_path: Path, make_ground_scan: Callable[..., RangeScan]) -> Path:
    return write_scan(tmp_path / "scan.npz", make_ground_scan(dpsi_deg=1.0, noise_m=0.01))


def test_map__writes_all_outputs(
    tmp_path: Path, scan_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["map", str(scan_file), "--out", str(out), "--k", "3", "--p", "0.8"]) == 0
    assert sorted(f.name for f in out.iterdir()) == [
        "grid.npz",
        "map.json",
        "map.png",
        "summary.json",
    ]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["rules"] == 28 and summary["parameters"] == 39
    assert summary["rmse_m"] < 0.02
    m = load_map(out / "map.json")
    assert m.elevation(0.0, 2.0) == pytest.approx(-1.0, abs=0.01)
    with np.load(out / "grid.npz") as g:
        assert g["elevation_m"].shape == (g["x_m"].size, g["y_m"].size)
    text = capsys.readouterr().out
    assert "RMSE" in text and "7x4 rules (39 parameters)" in text


def test_map__refuses_to_overwrite_without_force(
    tmp_path: Path, scan_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["-q", "map", str(scan_file), "--out", str(out), "--no-plot"]) == 0
    before = (out / "map.json").read_text()
    assert main(["map", str(scan_file), "--out", str(out), "--k", "3"]) == 1
    assert "already exists; pass --force to replace it" in capsys.readouterr().err
    assert (out / "map.json").read_text() == before
    assert main(["map", str(scan_file), "--out", str(out), "--k", "3", "--force", "--quiet"]) == 0
    assert json.loads((out / "map.json").read_text())["rules"] == 28
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_map__bad_file_exits_1_without_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"garbage")
    out = tmp_path / "out"
    assert main(["map", str(bad), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("fuzzyterrain: error: ") and "bad.npz" in err and "Traceback" not in err
    assert not out.exists()
    assert not list(tmp_path.glob(".out*"))


def test_map__scan_without_points_in_universe_exits_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], make_ground_scan: Callable[..., RangeScan]
) -> None:
    scan = make_ground_scan(dpsi_deg=2.0, phi_deg=(-135.0, -100.0))  # only beams to the side/back
    path = write_scan(tmp_path / "side.npz", scan)
    argv = ["map", str(path), "--out", str(tmp_path / "o"), "--preset", "paper", "--u-max", "3"]
    assert main(argv) == 1
    assert "universe" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "args",
    [
        ["map", "x.npz"],  # --out missing
        ["map", "x.npz", "--out", "o", "--p", "2"],
        ["map", "x.npz", "--out", "o", "--k", "seven"],
        ["nosuchcommand"],
        [],
    ],
)
def test_map__usage_errors_exit_2(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    try:
        code = main(args)
    except SystemExit as exc:  # argparse exits by itself
        code = exc.code  # type: ignore[assignment]
    assert code == 2


def test_map__invalid_option_values_exit_2(
    tmp_path: Path, scan_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["map", str(scan_file), "--out", str(tmp_path / "o"), "--r", "0.5"]) == 2
    assert (
        "fuzzyterrain: error: --r must be a finite number > 1, got 0.5." in capsys.readouterr().err
    )
    assert main(["map", str(scan_file), "--out", str(tmp_path / "o"), "--cell", "-1"]) == 2


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--r", "1e45"], "--r (expansion ratio) must be in (1, 31.6228] for k = 7 (the widest"),
        (["--k", "2", "--r", "1e200"], "must be in (1, 1e+09] for k = 2 (the widest peak"),
    ],
)
def test_map__huge_expansion_ratio_is_one_line_usage_error_before_reading(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    missing = tmp_path / "missing.npz"  # would fail on reading; the option check must come first
    for scan in ([], [str(missing)]):
        assert main(["map", *scan, *args, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err
        assert err.startswith("fuzzyterrain: error: --r (expansion ratio) must be in (1, ")
        assert message in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_map__fit_warnings_are_one_line_on_stderr(
    tmp_path: Path, make_ground_scan: Callable[..., RangeScan], capsys: pytest.CaptureFixture[str]
) -> None:
    scan = make_ground_scan(dphi_deg=1.0, dpsi_deg=1.0, phi_deg=(-60.0, 60.0), noise_m=0.01)
    cloud = tmp_path / "fan.xyz"
    np.savetxt(cloud, scan.points())
    args = ["map", str(cloud), "--rotation-axis", "x", "--resolution-deg", "15", "15"]
    assert main([*args, "--k", "1", "--out", str(tmp_path / "o"), "--no-plot"]) == 0
    err = capsys.readouterr().err
    lines = err.splitlines()
    warned = [line for line in lines if line.startswith("fuzzyterrain: warning: ")]
    assert len(warned) == 2  # 15 degrees: coarser than any lidar's step, then the fit's warning
    assert warned[0].startswith(
        f"fuzzyterrain: warning: {cloud}: the angular resolution given (--resolution-deg) is "
        "(15, 15) degrees"
    )
    assert warned[1].startswith(f"fuzzyterrain: warning: {cloud}: 13 of the 13 sub-sampled points")
    assert "FitWarning" not in err


def test_cli__help_is_fast_and_imports_no_numpy() -> None:
    code = "import sys; from fuzzyterrain.cli.main import build_parser; build_parser(); print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_map__hybrid_training_from_the_cli(tmp_path: Path, scan_file: Path) -> None:
    out = tmp_path / "hyb"
    assert (
        main(
            [
                "-q",
                "map",
                str(scan_file),
                "--out",
                str(out),
                "--k",
                "3",
                "--train",
                "hybrid",
                "--epochs",
                "3",
                "--no-plot",
            ]
        )
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["config"]["train"] == "hybrid"
    m = load_map(out / "map.json")
    assert m.partition.shape == (7, 4)


def test_map__all_export_formats(tmp_path: Path, scan_file: Path) -> None:
    pytest.importorskip("rasterio")
    pytest.importorskip("rosbags")
    out = tmp_path / "all"
    fmt = "json,grid,geotiff,gridmap,ply,obj"
    assert (
        main(
            [
                "-q",
                "map",
                str(scan_file),
                "--out",
                str(out),
                "--k",
                "3",
                "--format",
                fmt,
                "--grid-step",
                "0.5",
            ]
        )
        == 0
    )
    names = sorted(f.name for f in out.iterdir())
    assert names == [
        "grid.npz",
        "map.json",
        "map.obj",
        "map.ply",
        "map.tif",
        "map_gridmap",
        "summary.json",
    ]


def test_map__unknown_format_is_refused_before_any_work(
    tmp_path: Path, scan_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["map", str(scan_file), "--out", str(tmp_path / "o"), "--format", "json,shp"]) == 1
    assert "unknown output format(s) ['shp']; choose from" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_map__cloud_options_are_refused_for_range_images(
    tmp_path: Path, scan_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["map", str(scan_file), "--out", str(tmp_path / "o"), "--topic", "/points"]) == 2
    assert "--topic: for point clouds and bags only" in capsys.readouterr().err


def test_map__max_height_filter_on_range_images(tmp_path: Path, scan_file: Path) -> None:
    out = tmp_path / "mh"
    assert (
        main(
            [
                "-q",
                "map",
                str(scan_file),
                "--out",
                str(out),
                "--k",
                "3",
                "--max-height",
                "-1.5",
                "--no-plot",
            ]
        )
        == 1
    )
    assert (
        main(
            [
                "-q",
                "map",
                str(scan_file),
                "--out",
                str(out),
                "--k",
                "3",
                "--max-height",
                "-0.5",
                "--no-plot",
            ]
        )
        == 0
    )


def test_map__max_range_is_refused_for_point_clouds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cloud = tmp_path / "c.xyz"
    cloud.write_text("0 1 -1\n1 2 -1\n")
    assert main(["map", str(cloud), "--out", str(tmp_path / "o"), "--max-range", "20"]) == 2
    assert "--max-range applies to range images" in capsys.readouterr().err


def test_map__default_demo_scene_is_the_main_job(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "demo"
    assert main(["map", "--out", str(out), "--no-plot", "--preset", "paper"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["source"].startswith("<simulated close-front")
    assert 180_000 < summary["raw_points_in_universe"] < 210_000
    assert 0.05 < summary["rmse_m"] < 0.12  # a close person: paper 0.0872 m
    assert "15x8 rules (143 parameters)" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--epochs", "3"], "--epochs applies to --train hybrid only"),
        (["--format", "png", "--no-plot"], "--no-plot contradicts --format png"),
        (["--format", "json, PNG", "--no-plot"], "--no-plot contradicts --format png"),
        (["--format", "json,gridmap", "--frame-id", " "], "--frame-id must not start"),
    ],
)
def test_map__contradictory_options_are_usage_errors(
    tmp_path: Path,
    scan_file: Path,
    capsys: pytest.CaptureFixture[str],
    extra: list[str],
    message: str,
) -> None:
    assert main(["map", str(scan_file), "--out", str(tmp_path / "o"), *extra]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_map__range_options_without_scan_are_usage_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["map", "--out", str(tmp_path / "o"), "--min-range", "1"]) == 2
    assert "apply to a SCAN" in capsys.readouterr().err


def test_map__impossible_grid_is_refused_before_reading(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "missing.npz"  # would fail on reading; the grid check must come first
    paper = ["map", str(missing), "--out", str(tmp_path / "o"), "--preset", "paper"]
    assert main([*paper, "--grid-step", "1e-4"]) == 2
    assert "grid nodes; at most" in capsys.readouterr().err
    assert main([*paper, "--cell", "0.001"]) == 2
    assert "occupancy cells" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_map__symlinked_output_is_refused(
    tmp_path: Path, scan_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    assert main(["map", str(scan_file), "--out", str(tmp_path / "link"), "--force"]) == 1
    assert "symbolic link" in capsys.readouterr().err


def test_map__preset_paper_sets_the_defaults_and_options_override_it() -> None:
    from fuzzyterrain.cli.main import build_parser
    from fuzzyterrain.cli.options import config_options
    from fuzzyterrain.mapping.config import MapConfig

    def config(*extra: str) -> MapConfig:
        args = build_parser().parse_args(["map", "--out", "o", *extra])
        return MapConfig.preset(args.preset, **config_options(args, MapConfig))

    assert config() == MapConfig()
    assert config("--preset", "paper") == MapConfig.paper()
    assert config("--preset", "paper", "--train", "robust", "--smoothing", "auto") == (
        MapConfig.paper(train="robust", smoothing="auto")
    )
    assert config("--smoothing", "0.5", "--universe", "around", "--u-max", "none") == MapConfig(
        smoothing=0.5, universe="around"
    )


def test_map__unknown_universe_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(["map", "--out", str(tmp_path / "o"), "--universe", "ahead"])
    assert info.value.code == 2
    assert "'auto', 'front', 'around', 'extent'" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_map__default_records_its_choices_and_writes_the_ground_layers(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "demo"
    assert main(["map", "--out", str(out), "--no-plot", "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["smoothing_criterion"] == "reml" and summary["smoothing"] > 0
    assert summary["universe"].startswith("front: the returns cover 270° of azimuth")
    assert summary["cell_m"] == 0.1
    assert summary["config"]["train"] == "robust"
    universe = json.loads((out / "map.json").read_text())["universe_m"]
    assert universe["chosen"] == summary["universe"]
    with np.load(out / "grid.npz") as grid:
        assert {"elevation_std_m", "obstacle_height_m"} <= set(grid.files)
        assert np.nanmax(grid["obstacle_height_m"]) > 1.0  # the person


def test_map__report_says_how_many_points_the_slope_limit_left_out(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Ground for y < 6 m, then a 50° face with no ground under it: the report names the points
    the fit left out and the limit; with ``--max-ground-slope 90`` it says nothing of it."""
    xs, ys = np.meshgrid(np.arange(-9.95, 10, 0.1), np.arange(0.05, 10, 0.1), indexing="ij")
    z = np.tan(np.radians(50.0)) * np.maximum(ys - 6.0, 0.0)
    cloud = tmp_path / "face.xyz"
    np.savetxt(cloud, np.c_[xs.ravel(), ys.ravel(), z.ravel()], fmt="%.3f")
    args = ["map", str(cloud), "--universe", "front", "--u-max", "10", "--p", "none"]
    opts = ["--format", "json", "--no-plot"]
    assert main([*args, *opts, "--out", str(tmp_path / "o1")]) == 0
    summary = json.loads((tmp_path / "o1" / "summary.json").read_text())
    steep = summary["steep_ground_points"]
    assert steep > 0 and summary["config"]["max_ground_slope_deg"] == 40.0
    out = capsys.readouterr().out
    line = "left out of the ground fit as lying on H steeper than 40 deg"
    assert f"{counted(steep, 'training point')} {line}" in out
    assert main([*args, *opts, "--max-ground-slope", "90", "--out", str(tmp_path / "o2")]) == 0
    assert "left out of the ground fit" not in capsys.readouterr().out
    assert json.loads((tmp_path / "o2" / "summary.json").read_text())["steep_ground_points"] == 0


@pytest.mark.parametrize("text", ["", " , "])
def test_map__an_empty_format_list_is_a_usage_error(
    tmp_path: Path, scan_file: Path, capsys: pytest.CaptureFixture[str], text: str
) -> None:
    """Was: ``--format ""`` went on to "unknown output format(s) ['']" (exit 1)."""
    with pytest.raises(SystemExit) as exc:
        main(["map", str(scan_file), "--out", str(tmp_path / "o"), "--format", text])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument --format: expected a comma-separated list of formats, got {text!r}" in err
    assert not (tmp_path / "o").exists()
