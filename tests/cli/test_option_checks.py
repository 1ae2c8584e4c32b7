"""Option checks of the CLI that need no data: usage errors (exit 2) before any file is read,
``--quiet``, warnings as one line, and the ``.npz`` suffix in any case."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import fuzzyterrain
from fuzzyterrain.cli.main import main
from fuzzyterrain.scan import RangeScan, write_scan


def _garbage(tmp_path: Path, name: str) -> Path:
    """A file that fails on reading: a usage check that comes first is seen instead."""
    path = tmp_path / name
    path.write_bytes(b"not a scan\n")
    return path


def _usage_exit(
    argv: list[str], out: Path, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("fuzzyterrain: error: ") and message in err
    assert "Traceback" not in err and err.count("\n") == 1
    assert not out.exists()


@pytest.mark.parametrize(
    "flags",
    [
        ["--transform", "tf.txt"],
        ["--frame", "paper"],
        ["--origin", "0,0,1"],
        ["--topic", "/points"],
        ["--index", "1"],
        ["--time", "2"],
        ["--rotation-axis", "x"],
        ["--resolution-deg", "0.25", "0.5"],
        ["--units", "m"],
    ],
)
def test_map__cloud_options_on_npz_are_usage_errors_before_reading(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str]
) -> None:
    scan, out = _garbage(tmp_path, "scan.NPZ"), tmp_path / "o"
    _usage_exit(
        ["map", str(scan), "--out", str(out), *flags],
        out,
        f"{flags[0]}: for "
        f"{'LAS/LAZ files' if flags[0] == '--units' else 'point clouds and bags'} only, not "
        "range images (.npz).",
        capsys,
    )


@pytest.mark.parametrize(
    ("name", "flags", "message"),
    [
        ("s.npz", ["--min-range", "5", "--max-range", "2"], "--min-range 5 must be below"),
        ("s.npz", ["--frame-id", "/weird/frame"], "--frame-id must not start with '/'"),
        ("s.npz", ["--frame-id", "a b", "--format", "json"], "nor contain whitespace"),
        ("c.xyz", ["--max-range", "20"], "--max-range applies to range images"),
        ("c.xyz", ["--topic", "/points"], "--topic/--time apply to ROS bags"),
        ("c.pcd", ["--time", "1"], "--topic/--time apply to ROS bags"),
        ("c.npy", ["--index", "0"], "--index applies to ROS bags and E57 files only"),
        ("c.bag", ["--index", "1", "--time", "2"], "give --index or --time, not both"),
        ("c.e57", ["--index", "1", "--time", "2"], "--topic/--time apply to ROS bags"),
        ("c.ply", ["--rotation-axis", "0,0,0"], "--rotation-axis must be a"),
        ("c.ply", ["--rotation-axis", "w"], "--rotation-axis must be one of"),
        ("c.pcd", ["--units", "ft"], "--units applies to LAS/LAZ files only."),
    ],
)
def test_map__contradictions_are_usage_errors_before_reading(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    name: str,
    flags: list[str],
    message: str,
) -> None:
    scan, out = _garbage(tmp_path, name), tmp_path / "o"
    _usage_exit(["map", str(scan), "--out", str(out), *flags], out, message, capsys)


def test_map__cloud_options_without_scan_are_usage_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"  # would simulate the demo scene first, then fail
    _usage_exit(
        ["map", "--out", str(out), "--frame", "rep103", "--time", "1"],
        out,
        "--frame, --time: for point clouds and bags only, not the built-in demo scene.",
        capsys,
    )


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--min-range", "-1"], "argument --min-range: expected a finite number >= 0 and <= 1e+06"),
        (["--min-range", "nan"], "argument --min-range: expected a finite number"),
        (["--max-height", "inf"], "argument --max-height: expected a finite number, got 'inf'"),
        (["--max-range", "0"], "argument --max-range: expected a finite number > 0 and <= 1e+06"),
        (["--max-range", "1e300"], "argument --max-range: expected a finite number > 0 and"),
        (["--time", "-1"], "argument --time: expected a finite number >= 0, got '-1'"),
        (["--index", "-1"], "argument --index: expected an integer >= 0, got '-1'"),
        (["--resolution-deg", "0", "1"], "argument --resolution-deg: expected a finite number"),
        (["--origin", "1,2,nan"], "argument --origin: expected three comma-separated finite"),
    ],
)
def test_map__bad_numbers_are_refused_while_parsing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], message: str
) -> None:
    scan, out = _garbage(tmp_path, "c.bag"), tmp_path / "o"
    with pytest.raises(SystemExit) as exc:
        main(["map", str(scan), "--out", str(out), *flags])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--seed", "3", "--dpsi-deg", "1"], "--seed, --dpsi-deg apply to the simulated scenes"),
        (["--dpsi-deg", "0.278"], "--dpsi-deg applies to the simulated scenes, not to SCAN files"),
        (["--transform", "tf.txt"], "--transform apply to point clouds and bags, not range"),
    ],
)
def test_reproduce__contradictions_are_usage_errors_before_reading(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], message: str
) -> None:
    cloud, scan, out = _garbage(tmp_path, "c.xyz"), _garbage(tmp_path, "s.Npz"), tmp_path / "o"
    _usage_exit(
        ["reproduce", str(cloud), str(scan), "--out", str(out), *flags], out, message, capsys
    )


def test_reproduce__negative_min_range_is_refused_while_parsing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scan, out = _garbage(tmp_path, "c.xyz"), tmp_path / "o"
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", str(scan), "--out", str(out), "--min-range", "-0.5"])
    assert exc.value.code == 2 and "argument --min-range" in capsys.readouterr().err
    assert not out.exists()


def test_units__cli_choices_are_the_las_readers() -> None:
    from fuzzyterrain.cli.map_options import LAS_UNITS as CLI_UNITS
    from fuzzyterrain.scan.readers._las_units import LAS_UNITS

    assert CLI_UNITS == LAS_UNITS


def test_range_limit__cli_and_library_agree() -> None:
    from fuzzyterrain.cli.options import MAX_RANGE_M
    from fuzzyterrain.scan.range_scan import MAX_RANGE_LIMIT_M

    assert MAX_RANGE_M == MAX_RANGE_LIMIT_M


def _warn_on_list(monkeypatch: pytest.MonkeyPatch) -> None:
    def list_scenes() -> tuple[str, ...]:
        warnings.warn("overflow encountered\nin multiply", RuntimeWarning, stacklevel=1)
        return ()

    monkeypatch.setattr("fuzzyterrain.simulate.list_scenes", list_scenes)


@pytest.mark.filterwarnings("default")  # Python's own filters, as outside pytest
def test_cli__python_warnings_become_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    _warn_on_list(monkeypatch)
    assert main(["simulate", "--list"]) == 0
    assert capsys.readouterr().err == "fuzzyterrain: warning: overflow encountered in multiply\n"
    assert main(["simulate", "--list", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_cli__log_warnings_are_prefixed_and_quiet_silences_them(tmp_path: Path) -> None:
    pcd = tmp_path / "c.pcd"
    x, y = np.meshgrid(np.linspace(-3.0, 3.0, 25), np.linspace(1.0, 7.0, 25))
    xyz = np.stack([x.ravel(), y.ravel(), np.full(x.size, -1.0)], axis=1).astype("<f4")
    header = (
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        f"WIDTH {len(xyz)}\nHEIGHT 1\nPOINTS {len(xyz)}\nDATA binary\n"
    )
    pcd.write_bytes(header.encode() + xyz.tobytes() + b"\0\0\0\0")  # 4 bytes too many: a warning
    env = {**os.environ, "PYTHONPATH": str(Path(fuzzyterrain.__file__).parents[1])}
    argv = [sys.executable, "-m", "fuzzyterrain.cli.main", "map", str(pcd), "--k", "2", "--p"]
    argv += ["none", "--u-max", "4", "--no-plot", "--format", "json"]
    run = {"capture_output": True, "text": True, "env": env}
    loud = subprocess.run([*argv, "--out", str(tmp_path / "a")], **run)
    assert loud.returncode == 0, loud.stderr
    assert f"fuzzyterrain: warning: {pcd}: 4 bytes after the point data ignored.\n" in loud.stderr
    quiet = subprocess.run([*argv, "--out", str(tmp_path / "b"), "-q"], **run)
    assert (quiet.returncode, quiet.stdout, quiet.stderr) == (0, "", "")


def test_simulate__upper_case_npz_is_accepted_and_read_back(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scan = tmp_path / "J.NPZ"
    assert main(["-q", "simulate", "none", "--out", str(scan), "--dpsi-deg", "4.24"]) == 0
    assert scan.is_file() and (tmp_path / "J.truth.npz").is_file()
    out = tmp_path / "r"
    assert (
        main(["-q", "reproduce", str(scan), "--out", str(out), "--no-qslim", "--no-figures"]) == 0
    )
    assert "J.truth.npz" in (out / "results.json").read_text()
    assert capsys.readouterr().err == ""


def test_map__npz_range_beyond_float32_is_a_no_return(
    tmp_path: Path, make_ground_scan: Callable[..., RangeScan], capsys: pytest.CaptureFixture[str]
) -> None:
    good = make_ground_scan(dpsi_deg=2.0)
    path = write_scan(tmp_path / "s.npz", good)
    with np.load(path) as data:
        arrays = dict(data)
    arrays["range_m"] = arrays["range_m"].astype(np.float64)
    arrays["range_m"][0, :] = 1e300  # overflowed float32 with a RuntimeWarning
    np.savez(path, **arrays)
    out = tmp_path / "o"
    assert main(["-q", "map", str(path), "--out", str(out), "--k", "3", "--no-plot"]) == 0
    assert capsys.readouterr().err == ""
