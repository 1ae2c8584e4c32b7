"""``fuzzyterrain simulate`` in-process."""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.cli.main import build_parser, main
from fuzzyterrain.cli.simulate_cmd import SCENE_NAMES, dpsi_deg_type, seed_type
from fuzzyterrain.scan import read_scan
from fuzzyterrain.simulate import (
    DPSI_MAX_DEG,
    DPSI_MIN_DEG,
    ScannerConfig,
    SimulationConfig,
    list_scenes,
    read_ground_truth,
)

FAST = ["--dpsi-deg", "4.24", "--flat"]


def test_simulate_cmd__scene_names_match_the_library() -> None:
    assert list_scenes() == SCENE_NAMES


@pytest.mark.parametrize(("argv", "dropped"), [(["--out", "x.npz"], "--out"), (["none"], "SCENE")])
def test_simulate_cmd__list_with_a_scene_or_output_is_a_usage_error(
    capsys: pytest.CaptureFixture[str], argv: list[str], dropped: str
) -> None:
    """Was: ``--out`` (or the scene) ignored silently, nothing written, exit 0."""
    assert main(["simulate", "--list", *argv]) == 2
    err = capsys.readouterr().err
    assert f"--list prints the scenes and writes nothing; drop {dropped}" in err


def test_simulate_cmd__list(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--list"]) == 0
    out = capsys.readouterr().out
    assert [line.split()[0] for line in out.splitlines()] == list(list_scenes())
    assert "(0.05, 2.94)" in out


def test_simulate_cmd__writes_scan_and_truth(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sub" / "scan.npz"
    args = [
        "simulate",
        "close-side",
        "--out",
        str(out),
        "--seed",
        "3",
        "--no-noise",
        "--tree",
        "-2",
        "4",
        "--rock",
        "2",
        "6",
        "0.3",
        "0.2",
        "--person",
        "-3",
        "3",
        *FAST,
    ]
    assert main(args) == 0
    assert "wrote" in capsys.readouterr().out
    assert sorted(p.name for p in out.parent.iterdir()) == ["scan.npz", "scan.truth.npz"]
    scan = read_scan(out)
    truth = read_ground_truth(out.parent / "scan.truth.npz")
    assert scan.shape == (32, 1081)
    assert truth.info.seed == 3 and truth.info.scene == "close-side"
    assert [ob.kind for ob in truth.obstacles] == ["person", "person", "rock", "tree-trunk"]
    ground = scan.points()[truth.surface_id[~np.isnan(scan.range_m)] == 0]
    np.testing.assert_allclose(ground[:, 2], -1.0, atol=1e-5)  # --flat --no-noise


def test_simulate_cmd__quiet_and_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "scan.npz"
    assert main(["--quiet", "simulate", "none", "--out", str(out), *FAST]) == 0
    first = out.read_bytes()
    assert capsys.readouterr().out == ""
    assert main(["simulate", "none", "--out", str(out), *FAST]) == 1
    err = capsys.readouterr().err
    assert "already exists; pass --force" in err and err.startswith("fuzzyterrain: error:")
    assert out.read_bytes() == first
    assert main(["-q", "simulate", "none", "--out", str(out), "--seed", "9", "--force", *FAST]) == 0
    assert out.read_bytes() != first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scan.npz", "scan.truth.npz"]


def test_simulate_cmd__refuses_when_only_the_truth_exists(tmp_path: Path) -> None:
    (tmp_path / "scan.truth.npz").write_bytes(b"keep me")
    assert main(["simulate", "none", "--out", str(tmp_path / "scan.npz"), *FAST]) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scan.truth.npz"]


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "bogus", "--out", "x.npz"],
        ["simulate", "none", "--out", "x.npz", "--dpsi-deg", "5"],
        ["simulate", "none", "--out", "x.npz", "--dpsi-deg", "abc"],
        ["simulate", "none", "--out", "x.npz", "--seed", "-1"],
        ["simulate", "none", "--out", "x.npz", "--person", "1"],
        ["simulate", "none", "--out", "x.npz", "--psi-min-deg", "-100"],
    ],
)
def test_simulate_cmd__bad_arguments_exit_2(argv: list[str], tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "--out", "x.npz"], "a SCENE is required"),
        (["simulate", "none"], "--out SCAN.npz is required"),
        (["simulate", "none", "--out", "x.txt"], "--out must end in '.npz'"),
        (  # was: another scan's truth replaced by a scan (with --force), reproduce then failing
            ["simulate", "none", "--out", "s.Truth.npz", "--force"],
            "--out must not end in '.truth.npz' (the ground truth of SCAN.npz is written to ",
        ),
        (
            ["simulate", "none", "--out", "x.npz", "--psi-min-deg", "10", "--psi-max-deg", "0"],
            "exceeds --psi-max-deg",
        ),
    ],
)
def test_simulate_cmd__usage_errors_return_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_simulate_cmd__library_errors_exit_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["simulate", "none", "--out", str(tmp_path / "s.npz"), "--person", "80", "0", *FAST]
    assert main(argv) == 1
    err = capsys.readouterr().err  # with the terrain's extent (was: without)
    assert "the person at XY (80, 0) m lies outside the terrain, x in [-31, 31] m, y in" in err
    assert list(tmp_path.iterdir()) == []


def test_simulate_cmd__parser_imports_no_numpy() -> None:
    """Building the parser (what ``--help`` needs) loads no numpy; its speed is benchmarked in
    benchmarks/bench_map.py (``fuzzyterrain --help`` row), not timed here."""
    code = (
        "import sys; from fuzzyterrain.cli.main import build_parser;"
        "build_parser(); print('numpy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def _option_type(command: str, option: str) -> object:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    parser = sub.choices[command]  # type: ignore[index]
    return next(a.type for a in parser._actions if option in a.option_strings)


@pytest.mark.parametrize("command", ["simulate", "reproduce"])
def test_seed_and_dpsi_options__share_one_parser_with_the_library_limits(command: str) -> None:
    assert _option_type(command, "--seed") is seed_type
    assert _option_type(command, "--dpsi-deg") is dpsi_deg_type


@pytest.mark.parametrize("dpsi_deg", [DPSI_MIN_DEG, DPSI_MAX_DEG, 0.0669, 4.2401, math.nan])
def test_dpsi_deg_type__agrees_with_the_scanner_model(dpsi_deg: float) -> None:
    try:
        ScannerConfig(dpsi_deg=dpsi_deg)
    except ValueError:
        with pytest.raises(argparse.ArgumentTypeError, match=r"\[0\.067, 4\.24\]"):
            dpsi_deg_type(repr(dpsi_deg))
    else:
        assert dpsi_deg_type(repr(dpsi_deg)) == dpsi_deg


@pytest.mark.parametrize("seed", [0, 2**63 - 1, 2**63, -1])
def test_seed_type__agrees_with_the_simulation_config(seed: int) -> None:
    try:
        SimulationConfig(scene="none", seed=seed)
    except ValueError:
        with pytest.raises(argparse.ArgumentTypeError, match=r"in \[0, 2\*\*63 - 1\]"):
            seed_type(str(seed))
    else:
        assert seed_type(str(seed)) == seed
