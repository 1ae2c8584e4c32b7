"""What the CLI says, in the command line's own terms: ``'none'`` (not Python's ``None``), values
as typed, option names (not parameter names), one wording for a missing input, a readable info
line for point clouds, defaults in the help, ``--version`` and ``-o``."""

from __future__ import annotations

import importlib.metadata
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fuzzyterrain
from fuzzyterrain.cli.main import build_parser, main
from fuzzyterrain.cli.version import version
from fuzzyterrain.mapping.config import MapConfig


def _garbage(tmp_path: Path, name: str) -> Path:
    """A file that fails on reading: a check that comes first is seen instead."""
    path = tmp_path / name
    path.write_bytes(b"not a scan\n")
    return path


def _ground_cloud(tmp_path: Path) -> Path:
    """A small .xyz cloud of flat ground 1 m below the scanner, ahead of it."""
    x, y = np.meshgrid(np.linspace(-3.0, 3.0, 25), np.linspace(1.0, 7.0, 25))
    xyz = np.stack([x.ravel(), y.ravel(), np.full(x.size, -1.0)], axis=1)
    path = tmp_path / "ground.xyz"
    np.savetxt(path, xyz, fmt="%.4f")
    return path


def _error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("fuzzyterrain: error: "), err
    return err.removeprefix("fuzzyterrain: error: ").rstrip("\n")


# --- 'none' as the command line spells it, the value as typed ---------------------------------


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--cell", "0"], "--cell must be a finite number > 0, or 'none', got 0."),
        (
            ["--u-max", "nan"],
            "--u-max must be a finite number >= 0.001 and <= 1e+06, or 'none', got nan.",
        ),
        (["--p", "0"], "--p must be a finite number > 0 and <= 1, or 'none', got 0."),
        (["--cell", "1e400"], "--cell must be a finite number > 0, or 'none', got 1e400."),
        (["--v-min", "2"], "--v-min must be a finite number >= 0 and <= 1, got 2."),
        (
            ["--max-ground-slope", "95"],
            "--max-ground-slope must be a finite number > 0 and <= 90, got 95.",
        ),
        (["--k", "0"], "--k must be an integer >= 1 and <= 1000, got 0."),
        (["--smoothing", "-1"], "--smoothing must be 'auto' or a finite number >= 0, got -1."),
        (["--r", " 0.5"], "--r must be a finite number > 1, got ' 0.5'."),
    ],
)
def test_map__option_errors_spell_values_as_the_command_line_does(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], message: str
) -> None:
    """Catches ``None`` (Python's spelling) in CLI messages and the parsed value (``0.0``,
    ``inf``) shown instead of what was typed."""
    out = tmp_path / "o"
    assert main(["map", str(_garbage(tmp_path, "c.xyz")), "--out", str(out), *flags]) == 2
    assert _error(capsys) == message
    assert not out.exists()


def test_map__config_errors_keep_python_spelling_in_the_library() -> None:
    """The same constraint, raised by the library, names the field and Python's ``None``."""
    with pytest.raises(ValueError, match=r"^MapConfig\.cell_m must be .*, or None, got 0\.0\.$"):
        MapConfig(cell_m=0.0)


def test_map__none_is_read_in_any_case() -> None:
    from fuzzyterrain.cli.options import config_options

    args = build_parser().parse_args(["map", "--out", "o", "--cell", "NONE", "--p", " none "])
    assert config_options(args, MapConfig) == {"cell_m": None, "p": None}


def test_map__unreadable_number_is_refused_while_parsing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(["map", str(_garbage(tmp_path, "c.xyz")), "--out", str(tmp_path / "o"), "--k", "x"])
    assert info.value.code == 2
    assert "argument --k: expected an integer >= 1 and <= 1000, got 'x'" in capsys.readouterr().err


# --- --grid-step ------------------------------------------------------------------------------


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf"])
def test_map__grid_step_not_positive_is_refused_while_parsing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], value: str
) -> None:
    """Catches ``--grid-step 0`` checked only after the scan was read, under ``step_m``."""
    scan = _garbage(tmp_path, "c.xyz")  # reading it would fail with another message
    with pytest.raises(SystemExit) as info:
        main(["map", str(scan), "--out", str(tmp_path / "o"), "--grid-step", value])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert f"argument --grid-step: expected a finite number > 0, got '{value}'" in err
    assert "step_m" not in err and "points" not in err


def test_map_command__grid_step_is_checked_before_reading(tmp_path: Path) -> None:
    from fuzzyterrain.cli.map_cmd import map_command
    from fuzzyterrain.cli.usage import UsageError

    missing = tmp_path / "missing.xyz"  # would fail on reading
    with pytest.raises(UsageError, match=r"^--grid-step must be a finite number > 0, got 0\.0\.$"):
        map_command(scan=missing, out=tmp_path / "o", config=MapConfig(), grid_step_m=0.0)


def test_map__grid_step_beyond_the_universe_names_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The bound known only from the data is checked after the fit, under ``--grid-step``, and
    exits 1 as ``--cell`` against the data's universe does (exit 2 is for what is checked before
    any file is read; was 2)."""
    out = tmp_path / "o"
    argv = ["map", str(_ground_cloud(tmp_path)), "-o", str(out), "--k", "2", "--no-plot"]
    assert main([*argv, "--format", "json", "--cell", "500", "-q"]) == 1
    assert _error(capsys).startswith("--cell (at most the universe's shorter side) must be a ")
    assert main([*argv, "--format", "json,grid", "--grid-step", "500", "-q"]) == 1
    message = _error(capsys)
    assert message.startswith("--grid-step (at most the universe's shorter side) must be a ")
    assert message.endswith(", got 500.0.") and "step_m" not in message
    assert not out.exists()
    # map.json samples no grid: the step would not be used (was: exit 1 for the universe's size)
    assert main([*argv, "--format", "json", "--grid-step", "0.5", "-q"]) == 2
    assert _error(capsys) == (
        "--grid-step is the step of the formats that sample the grid (grid, png, geotiff, "
        "gridmap, ply, obj); --format json writes none of them."
    )
    assert not out.exists()


# --- -o, --version ----------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["map", "reproduce", "simulate"])
def test_cli__every_command_takes_o_for_out(command: str) -> None:
    """Catches ``map`` without ``-o`` (``simulate`` and ``reproduce`` have it)."""
    args = build_parser().parse_args([command, "-o", "x"])
    assert str(args.out) == "x"


def _installed_version() -> str:
    try:
        return importlib.metadata.version("fuzzyterrain")
    except importlib.metadata.PackageNotFoundError:
        return fuzzyterrain.__version__


def test_cli__version_prints_the_installed_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr() == (f"fuzzyterrain {_installed_version()}\n", "")


def test_cli__version_imports_no_numpy() -> None:
    """``--version`` in a fresh interpreter: exit 0, the version on stdout, numpy not imported."""
    code = (
        "import sys\n"
        "from fuzzyterrain.cli.main import main\n"
        "try:\n"
        "    main(['--version'])\n"
        "except SystemExit as exc:\n"
        "    print(exc.code, 'numpy' in sys.modules, file=sys.stderr)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(fuzzyterrain.__file__).parents[1])}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert (done.stdout, done.stderr) == (f"fuzzyterrain {_installed_version()}\n", "0 False\n")


def test_version__falls_back_to_the_source_tree(monkeypatch: pytest.MonkeyPatch) -> None:
    def missing(name: str) -> str:
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", missing)
    assert version() == fuzzyterrain.__version__


# --- a missing input: one wording -------------------------------------------------------------


@pytest.mark.parametrize("name", ["nope.pcd", "nope.NPZ", "nope.db3", "nope.xyz"])
def test_map__missing_scan_is_worded_alike_for_every_kind(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    """Catches "Point-cloud file 'x.pcd' does not exist." next to "Scan file 'x.npz' does not
    exist or is not a file."."""
    scan = tmp_path / name
    assert main(["map", str(scan), "--out", str(tmp_path / "o")]) == 1
    assert _error(capsys) == f"Scan file {str(scan)!r} does not exist."


def test_map__missing_transform_is_worded_alike(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tf = tmp_path / "tf.txt"
    argv = ["map", str(_ground_cloud(tmp_path)), "--out", str(tmp_path / "o")]
    assert main([*argv, "--transform", str(tf)]) == 1
    assert _error(capsys) == f"Transform file {str(tf)!r} does not exist."
    # a folder that holds the output folder: still the transform's error (was: "the output
    # folder lies inside the input folder", exit 2, as for a ROS 2 bag)
    assert main([*argv, "--transform", str(tmp_path)]) == 1
    assert _error(capsys) == f"Transform file {str(tmp_path)!r} is a folder, not a file."
    scan = _ground_cloud(tmp_path)  # binary data: the message says it was the transform
    scan_bin = tmp_path / "scan.npy"
    np.save(scan_bin, np.zeros((3, 3)))
    assert main([*argv, "--transform", str(scan_bin)]) == 1
    assert _error(capsys).startswith(f"Transform file {str(scan_bin)!r} is not a readable text")
    assert scan.exists() and not (tmp_path / "o").exists()


# --- the point-cloud info line ----------------------------------------------------------------


def test_map__point_cloud_info_line_reads_well(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Catches the Python reprs ``grid None, origin [0.0, 0.0, 0.0], axis [0.0, 0.0, 1.0]``."""
    cloud, out = _ground_cloud(tmp_path), tmp_path / "o"
    argv = ["map", str(cloud), "--out", str(out), "--k", "2", "--no-plot", "--format", "json"]
    assert main(argv) == 0
    first = capsys.readouterr().err.splitlines()[0]
    assert first == (
        f"{cloud}: 625 points (625 finite), unorganized, scanner origin (0, 0, 0) m, "
        "rotation axis z."
    )
    assert json.loads((out / "summary.json").read_text())["source"] == str(cloud)


# --- help -------------------------------------------------------------------------------------


def _subcommands() -> dict[str, object]:
    parser = build_parser()
    return dict(parser._subparsers._group_actions[0].choices)  # type: ignore[union-attr]


def test_help__every_option_with_a_value_states_its_default() -> None:
    """Catches ``--max-height``, ``--transform``, ``--min-range`` (point clouds), ``--topic`` and
    ``--time`` without a default, and ``--frame-id``'s bare ``(map)``. Exempt: repeatable
    options (none by default) and ``simulate --out`` (required unless ``--list``)."""
    missing = []
    for name, sub in _subcommands().items():
        for action in sub._actions:  # type: ignore[attr-defined]
            if not action.option_strings or action.nargs == 0 or action.required:
                continue
            if action.help == "==SUPPRESS==" or action.__class__.__name__ == "_AppendAction":
                continue
            if (name, action.dest) == ("simulate", "out"):
                continue
            if "default" not in (action.help or ""):
                missing.append((name, action.option_strings[0]))
    assert missing == []


def test_help__point_cloud_defaults_and_ranges_are_stated() -> None:
    actions = {
        a.option_strings[0]: a.help
        for a in _subcommands()["map"]._actions  # type: ignore[attr-defined]
        if a.option_strings
    }
    assert "point clouds and bags none (all kept)" in actions["--min-range"]
    assert "default: none, all kept" in actions["--max-height"]
    assert (
        "(default: none; the map keeps the input's axes, turned by --frame"
        in actions["--transform"]
    )
    assert actions["--frame-id"].endswith(
        "no --transform, the scanner at the frame's origin; else map)"
    )
    assert actions["--v-min"].startswith("reliability threshold in [0, 1]")


# --- a read-only output location, found before any work ---------------------------------------


def test_map__read_only_output_location_fails_before_reading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Catches a read-only ``--out`` location found only when the outputs are written (after
    reading and mapping). ``os.access`` is patched: tests may run as root, who may write in a
    mode-555 folder."""
    import fuzzyterrain.scan.read

    ro = tmp_path / "ro"
    ro.mkdir()
    real = os.access
    monkeypatch.setattr(
        os, "access", lambda p, mode, **kw: os.path.abspath(p) != str(ro) and real(p, mode, **kw)
    )
    read_calls: list[object] = []
    monkeypatch.setattr(fuzzyterrain.scan.read, "read", lambda *a, **k: read_calls.append(a))
    out = ro / "out"
    assert main(["map", str(_ground_cloud(tmp_path)), "--out", str(out)]) == 1
    assert (
        _error(capsys)
        == f"could not write {str(out)!r}: no permission to write in the folder {str(ro)!r}."
    )
    assert read_calls == [] and list(ro.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write in a mode-555 folder")
def test_map__real_read_only_output_location(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        assert main(["map", str(_ground_cloud(tmp_path)), "--out", str(ro / "out")]) == 1
        assert "no permission to write in the folder" in _error(capsys)
    finally:
        ro.chmod(0o755)


def test_simulate__output_under_a_file_fails_before_simulating(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "f").write_text("x")
    out = tmp_path / "f" / "scan.npz"
    assert main(["simulate", "none", "--out", str(out), "--dpsi-deg", "4.24"]) == 1
    assert (
        _error(capsys) == f"could not write {str(out)!r}: {str(tmp_path / 'f')!r} is not a folder."
    )


# --- a missing optional reader: one line, exit 1 --------------------------------------------


@pytest.mark.parametrize(
    ("module", "suffix", "what"),
    [
        ("laspy", ".las", "LAS/LAZ files"),
        ("plyfile", ".ply", "PLY files"),
        ("pye57", ".e57", "E57 files"),
    ],
)
def test_map__a_missing_reader_library_is_one_line(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    module: str,
    suffix: str,
    what: str,
) -> None:
    """Was: a traceback ending in ``ImportError`` (the readers raised a plain ImportError, the
    CLI reports only the package's own errors)."""
    import sys

    from fuzzyterrain.errors import MissingDependencyError

    for name in [m for m in sys.modules if m == module or m.startswith(f"{module}.")]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, module, None)
    scan = tmp_path / f"scan{suffix}"
    scan.write_bytes(b"not read: the library is missing")
    assert main(["map", str(scan), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert err.splitlines() == [
        f"fuzzyterrain: error: Reading {what} needs the optional package {module!r}: "
        f"pip install 'fuzzyterrain[io]' (or pip install {module})."
    ]
    assert "Traceback" not in err and not (tmp_path / "o").exists()
    assert issubclass(MissingDependencyError, ImportError)  # callers catching ImportError still do


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (
            ["--max-parameters", "143"],
            "fuzzyterrain: error: --max-parameters needs --structure auto (the fixed structure has "
            "(2k+1) x (k+1) MFs), got --structure fixed with --max-parameters 143.",
        ),
        (
            ["--target-rmse", "0.05"],
            "fuzzyterrain: error: --target-rmse needs --structure auto (the fixed structure has "
            "(2k+1) x (k+1) MFs), got --structure fixed with --target-rmse 0.05.",
        ),
        (  # was: --u-max ignored, summary.json recording it
            ["--universe", "extent", "--u-max", "5"],
            "fuzzyterrain: error: --u-max is the half-width of a front or around box; "
            "--universe extent takes the data's bounding box, got --u-max 5.",
        ),
    ],
)
def test_map__usage_errors_name_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], line: str
) -> None:
    """Was: "MapConfig.max_parameters needs structure='auto' ..." (usage errors were printed
    without the CLI's vocabulary)."""
    assert main(["map", *args, "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.splitlines() == [line]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--person", "nan", "1"], "--person nan 1: X_M must be a finite number, got nan."),
        (["--rock", "1", "1", "-1", "1"], "--rock 1 1 -1 1: RADIUS_M must be a finite number > 0"),
    ],
)
def test_simulate__a_bad_obstacle_is_named_by_its_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    """Was: "Person.x_m must be a finite number, got nan." (exit 1), the Python name."""
    out = tmp_path / "s.npz"
    assert main(["simulate", "none", "--out", str(out), "--dpsi-deg", "4.24", *args]) == 2
    assert _error(capsys).startswith(f"simulate: {message}")
    assert not out.exists()


def test_map__u_max_with_an_extent_the_data_chose(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A georeferenced cloud gets its extent; ``--u-max`` then names the boxes it applies to
    (was: ignored silently)."""
    rng = np.random.default_rng(0)
    xyz = np.c_[rng.uniform(0, 30, (2000, 2)), rng.normal(0, 0.01, 2000)] + [5e5, 5e6, 300.0]
    scan = tmp_path / "utm.xyz"
    np.savetxt(scan, xyz)
    assert main(["map", str(scan), "--u-max", "5", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.splitlines()[-1]  # after the far-origin warnings
    assert "--u-max 5 is the half-width of a front or around box, but the universe is the " in err
    assert "use --universe around or --universe front with it, or leave it out." in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("p", "near", "remedy"),
    [  # 20 returns in the universe, which sub-sampling merges; 3 returns: too few in any case
        ("0.5", 20, "use a larger p or all points (--p none), or check the input"),
        (
            "none",
            3,
            "use a universe holding more of the returns (--universe extent, with --u-max none),",
        ),
        (
            "0.5",
            3,
            "use a universe holding more of the returns (--universe extent, with --u-max none),",
        ),
    ],
)
def test_map__too_few_training_points_name_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], p: str, near: int, remedy: str
) -> None:
    """Was: "raise p (or use all points)", also with ``--p none``, where all points are used,
    and where the universe holds too few returns for any p."""
    rng = np.random.default_rng(0)
    patch = np.c_[rng.uniform(-0.01, 0.01, (near, 2)), np.full(near, -1.0)] + [0.0, 2.0, 0.0]
    far = np.c_[rng.uniform(-300, 300, (400, 2)), np.full(400, -1.0)] + [0.0, 500.0, 0.0]
    scan = tmp_path / "few.xyz"
    np.savetxt(scan, np.r_[patch, far])
    args = ["map", str(scan), "--universe", "front", "--u-max", "5", "--p", p, "--resolution-deg"]
    assert main([*args, "1", "1", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.splitlines()[-1]  # after the coverage warning
    assert err.startswith("fuzzyterrain: error: ") and "Traceback" not in err
    assert "at least 4 training points are needed: " + remedy in err
    assert not (tmp_path / "o").exists()


def test_map__coverage_remedy_with_u_max_given_drops_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Was: "use --universe extent (the data's bounding box) or ..." with ``--u-max`` given,
    which the command then refuses (``--u-max`` with an extent universe)."""
    scan = tmp_path / "far.xyz"
    xy = np.random.default_rng(0).uniform([-300.0, 200.0], [300.0, 800.0], (400, 2))
    np.savetxt(scan, np.c_[xy, np.full(400, -1.0)])
    args = ["map", str(scan), "--universe", "front", "--u-max", "5", "--out", str(tmp_path / "o")]
    assert main(args) == 1
    err = capsys.readouterr().err.splitlines()[-1]
    assert err.startswith("fuzzyterrain: error: ") and "lie in the front universe" in err
    assert "use --universe extent (the data's bounding box) with --u-max none or " in err
    assert not (tmp_path / "o").exists()


def test_map__resolution_remedy_names_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Was: "... pass resolution_rad." on the command line."""
    scan = tmp_path / "five.xyz"  # around the scanner, too few to estimate the resolution from
    np.savetxt(scan, [[1, 2, -1], [-1, 2, -1], [1, -2, -1], [-1, -2, -1], [0, 3, -1]])
    assert main(["map", str(scan), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.splitlines()[-1]  # after the reader's line
    assert err.startswith("fuzzyterrain: error: ") and err.endswith(
        "cannot estimate the angular resolution from 5 points (need more than 16); give the "
        "resolution (--resolution-deg)."
    )
