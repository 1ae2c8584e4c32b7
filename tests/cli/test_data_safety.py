"""``--force`` never deletes what fuzzyterrain did not write, and never an input (real subprocesses).

Every case checks the exit code, a single ``fuzzyterrain: error:`` line without a traceback, and
that every file that existed before is byte-identical afterwards.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

from fuzzyterrain.cli.main import main

RunCli = Callable[..., subprocess.CompletedProcess[str]]
Hashes = Callable[[Path], dict[str, str]]
ErrorLine = Callable[[str], str]
MAP = ["map", "--k", "3", "--no-plot"]


def earlier_map_output(tmp_path: Path, scan: Path, name: str = "u") -> Path:
    out = tmp_path / name
    assert main(["-q", *MAP, str(scan), "--out", str(out)]) == 0
    return out


def test_map_force__refuses_a_folder_with_foreign_files(
    tmp_path: Path, small_scan: Path, run_cli: RunCli, hashes: Hashes, error_line: ErrorLine
) -> None:
    u = tmp_path / "u"
    (u / "raw").mkdir(parents=True)
    (u / "summary.json").write_text("{}")
    (u / "thesis.tex").write_text("x\n")
    shutil.copy(small_scan, u / "raw")
    before = hashes(tmp_path)
    done = run_cli([*MAP, "scan.npz", "--out", "u", "--force"])
    assert done.returncode == 1
    line = error_line(done.stderr)
    assert (
        "output 'u' already exists and is not an earlier output of this command: it holds" in line
    )
    assert hashes(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scan.npz", "u"]


def test_map__a_foreign_folder_is_refused_without_suggesting_force(
    tmp_path: Path, small_scan: Path, run_cli: RunCli, hashes: Hashes, error_line: ErrorLine
) -> None:
    """Was: "already exists; pass --force to replace it", and --force then refused it too."""
    (tmp_path / "myproj").mkdir()
    (tmp_path / "myproj" / "notes.txt").write_text("mine\n")
    before = hashes(tmp_path)
    done = run_cli([*MAP, "scan.npz", "--out", "myproj"])
    assert done.returncode == 1
    line = error_line(done.stderr)
    assert "'myproj' already exists and is not an earlier output of this command" in line
    assert "choose a new folder" in line and "pass --force" not in line
    assert hashes(tmp_path) == before


@pytest.mark.parametrize("content", ["{}", '{"format": "fuzzyterrain-results/1"}'])
def test_map_force__refuses_an_earlier_output_with_an_extra_results_json(
    tmp_path: Path,
    small_scan: Path,
    run_cli: RunCli,
    hashes: Hashes,
    error_line: ErrorLine,
    content: str,
) -> None:
    u = earlier_map_output(tmp_path, small_scan)
    (u / "results.json").write_text(content)
    before = hashes(tmp_path)
    done = run_cli([*MAP, "scan.npz", "--out", "u", "--force"])
    assert done.returncode == 1
    assert "it holds 'results.json'" in error_line(done.stderr)
    assert hashes(tmp_path) == before


def test_map_force__refuses_an_untagged_earlier_output_and_says_what_to_do(
    tmp_path: Path, small_scan: Path, run_cli: RunCli, hashes: Hashes, error_line: ErrorLine
) -> None:
    u = earlier_map_output(tmp_path, small_scan)
    summary = json.loads((u / "summary.json").read_text())
    assert summary["format"] == "fuzzyterrain-summary/1"
    del summary["format"]  # as written before the tag existed
    (u / "summary.json").write_text(json.dumps(summary))
    before = hashes(tmp_path)
    done = run_cli([*MAP, "scan.npz", "--out", "u", "--force"])
    assert done.returncode == 1
    line = error_line(done.stderr)
    assert 'its summary.json has no "format": "fuzzyterrain-summary/1"' in line
    assert "delete it yourself" in line
    assert hashes(tmp_path) == before


def test_reproduce_force__refuses_a_folder_with_foreign_files(
    tmp_path: Path, run_cli: RunCli, hashes: Hashes, error_line: ErrorLine
) -> None:
    out = tmp_path / "r"
    out.mkdir()
    (out / "results.json").write_text('{"format": "fuzzyterrain-results/1"}')
    (out / "thesis.tex").write_text("years of work")
    before = hashes(tmp_path)
    done = run_cli(["reproduce", "--scenes", "none", "--dpsi-deg", "4.24", "--out", "r", "--force"])
    assert done.returncode == 1
    assert "it holds 'thesis.tex'" in error_line(done.stderr)
    assert hashes(tmp_path) == before


@pytest.mark.parametrize(
    "args",
    [
        ["map", "prev/myscan.npz", "--out", "prev", "--force"],  # the scan in the folder
        ["map", "par/sub/myscan.npz", "--out", "par", "--force"],  # ... in a sub-folder
        ["map", "link/myscan.npz", "--out", "prev", "--force"],  # ... through a symlink
        ["map", "cloud.xyz", "--out", "prev", "--force", "--transform", "prev/T.txt"],
        ["map", "cloud.xyz", "--out", "prev", "--transform", "prev/T.txt"],  # without --force
        ["reproduce", "prev/myscan.npz", "--out", "prev", "--force"],
        ["reproduce", "cloud.xyz", "par/sub/myscan.npz", "--out", "par", "--force"],
        ["reproduce", "cloud.xyz", "--out", "prev", "--force", "--transform", "prev/T.txt"],
    ],
)
def test_force__refuses_inputs_inside_the_output_before_reading(
    tmp_path: Path, run_cli: RunCli, hashes: Hashes, error_line: ErrorLine, args: list[str]
) -> None:
    for folder in ("prev", "par/sub"):
        (tmp_path / folder).mkdir(parents=True)
        (tmp_path / folder / "myscan.npz").write_bytes(b"not read: refused before reading")
    (tmp_path / "myscan.npz").write_bytes(b"not read either")
    (tmp_path / "cloud.xyz").write_text("not read either")
    (tmp_path / "prev" / "T.txt").write_text("not a matrix")
    (tmp_path / "prev" / "summary.json").write_text('{"format": "fuzzyterrain-summary/1"}')
    (tmp_path / "link").symlink_to("prev")
    before = hashes(tmp_path)
    done = run_cli(args)
    assert done.returncode == 2
    assert "lies inside the output folder" in error_line(done.stderr)
    assert hashes(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "cloud.xyz",
        "link",
        "myscan.npz",
        "par",
        "prev",
    ]


@pytest.mark.parametrize("which", ["s.npz", "s.truth.npz"])
def test_simulate_force__replaces_only_files(
    tmp_path: Path, run_cli: RunCli, hashes: Hashes, error_line: ErrorLine, which: str
) -> None:
    (tmp_path / which).mkdir()
    (tmp_path / which / "data.txt").write_text("mine")
    before = hashes(tmp_path)
    done = run_cli(["simulate", "none", "--out", "s.npz", "--dpsi-deg", "4.24", "--force"])
    assert done.returncode == 1
    assert f"'{which}' exists and is not a file" in error_line(done.stderr)
    assert hashes(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [which]


def test_map__warnings_name_the_final_path_not_the_staging_folder(
    tmp_path: Path, small_scan: Path, run_cli: RunCli
) -> None:
    done = run_cli([*MAP, "scan.npz", "--out", "o1", "--format", "ply", "--v-min", "1"])
    assert done.returncode == 0
    warning = "fuzzyterrain: warning: o1/map.ply: no grid cell is reliable; writing an empty mesh."
    assert warning in done.stderr.splitlines()
    assert ".partial" not in done.stderr


def test_map__the_input_given_as_the_output_folder_is_named_so(
    tmp_path: Path, small_scan: Path, run_cli: RunCli, hashes: Hashes, error_line: ErrorLine
) -> None:
    """Was: "the input 'scan.npz' lies inside the output folder 'scan.npz'"."""
    before = hashes(tmp_path)
    done = run_cli([*MAP, "scan.npz", "--out", "scan.npz"])
    assert done.returncode == 2
    assert "the input 'scan.npz' is the output folder 'scan.npz'" in error_line(done.stderr)
    assert hashes(tmp_path) == before


@pytest.mark.parametrize(
    ("command", "what"),
    [
        (["map", "scan.npz"], "folder"),
        (["reproduce", "scan.npz"], "folder"),
        (["simulate"], "file"),
    ],
)
@pytest.mark.parametrize("out", ["", " "])
def test_out__an_empty_name_is_a_usage_error(
    tmp_path: Path,
    small_scan: Path,
    run_cli: RunCli,
    hashes: Hashes,
    command: list[str],
    what: str,
    out: str,
) -> None:
    """Was: ``--out ""`` named the current folder ("refusing to write into '/…'", exit 1), or
    ``simulate`` said "got '.'"."""
    before = hashes(tmp_path)
    done = run_cli([*command, "--out", out])
    assert done.returncode == 2
    assert f"argument --out/-o: expected a {what} name, got {out!r}" in done.stderr
    assert hashes(tmp_path) == before


@pytest.mark.parametrize(
    ("args", "argument", "what"),
    [
        (["map", "", "--out", "m"], "SCAN", "file or folder"),
        (["reproduce", "", "--out", "r"], "SCAN", "file or folder"),
        (["map", "scan.npz", "--transform", "", "--out", "m"], "--transform", "file"),
    ],
)
def test_inputs__an_empty_name_is_a_usage_error(
    tmp_path: Path,
    small_scan: Path,
    run_cli: RunCli,
    hashes: Hashes,
    args: list[str],
    argument: str,
    what: str,
) -> None:
    """Was: ``map ""`` read the current folder ("'.': a directory is read only as a ROS 2 bag",
    exit 1)."""
    before = hashes(tmp_path)
    done = run_cli(args)
    assert done.returncode == 2
    assert f"argument {argument}: expected a {what} name, got ''" in done.stderr
    assert hashes(tmp_path) == before
