"""The CLI's error lines: library errors in the CLI's terms."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.cli.main import build_parser, main
from fuzzyterrain.cli.vocabulary import in_cli_terms, option_table


def _map_table() -> dict[str, argparse.Action]:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return option_table(sub.choices["map"])


@pytest.mark.parametrize(
    ("message", "expected"),
    [
        (
            "output 'force=True' already exists; pass force=True to replace it.",
            "output 'force=True' already exists; pass --force to replace it.",
        ),
        ("'s.npz' already exists (pass overwrite=True to replace it).", "(pass --force to"),
        (
            "use universe='extent' (the box) or u_max_m=20 (80 %)",
            "use --universe extent (the box) or --u-max 20 (80 %)",
        ),
        (
            "use fewer rules (k) or a smaller universe (u_max_m)",
            "(--k) or a smaller universe (--u-max)",
        ),
        ("the scanner origin (origin_m, PCD VIEWPOINT)", "(--origin, PCD VIEWPOINT)"),
        ("the scanner's position (origin_m) here", "the scanner's position (--origin) here"),
        ("must be > 0, or None; cell_m=None", "or None; --cell none"),
        ("a step (step_m) and ridge=1e-6", "a step (--grid-step) and ridge=1e-6"),
        ("p=0.5/s.xyz: expected points left", "p=0.5/s.xyz: expected points left"),
        ("output 'runs/my p=0.1' already exists", "output 'runs/my p=0.1' already exists"),
        ("not replacing it even with force=True.", "not replacing it even with --force."),
        ("got force=False", "got force=False"),
        ("smoothing=None.", "--smoothing none."),
        ("u_max_m=20.", "--u-max 20."),
        ("(k, p, r)", "(--k, --p, --r)"),
        ("raw resolutions (resolution_rad)", "raw resolutions (--resolution-deg)"),
        ("cell_m (at most the universe's shorter side) must be", "--cell (at most the"),
        ("cell_m = 0.001 m gives 4e+08 cells", "--cell = 0.001 m gives"),
        ("ridge must be a finite number", "ridge must be a finite number"),
        ("the cell_m must be", "the cell_m must be"),
        (
            "MapConfig.max_parameters needs structure='auto', got max_parameters=143.",
            "--max-parameters needs --structure auto, got --max-parameters 143.",
        ),
        ("MapConfig.ridge must be", "MapConfig.ridge must be"),
        ("see fuzzyterrain.cli for more", "see fuzzyterrain.cli for more"),
    ],
)
def test_in_cli_terms__names_the_option_of_each_parameter(message: str, expected: str) -> None:
    """Catches a rewrite inside a quoted path (with or without spaces) or of an unquoted path
    (p=0.5/s.xyz), of a name no option sets (ridge), of prose (None as a word), of a switch set
    to False, a value that swallows the full stop, a list whose middle names are skipped, and a
    unit suffix or alias not followed to its option."""
    assert expected in in_cli_terms(message, _map_table())


def test_option_table__every_model_option_of_map_config_is_found() -> None:
    from dataclasses import fields

    from fuzzyterrain._checks import field_option
    from fuzzyterrain.mapping.config import MapConfig

    table = _map_table()
    for f in fields(MapConfig):
        option = field_option(f)
        if option is not None and option.cli is not None:
            assert option.cli in table[f.name].option_strings


def test_main__a_warning_names_the_option_not_the_parameter(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A cloud 40 m away from its origin: few returns in the universe; the remedy is an option."""
    rng = np.random.default_rng(0)
    xyz = np.c_[rng.uniform(-3, 3, 500), rng.uniform(1, 4, 500), rng.normal(-1, 0.01, 500)]
    far = np.c_[rng.uniform(30, 40, 40000), rng.uniform(30, 40, 40000), rng.normal(-1, 0.01, 40000)]
    path = tmp_path / "c.xyz"
    np.savetxt(path, np.vstack([xyz, far]))
    code = main(
        [
            "map",
            str(path),
            "--out",
            str(tmp_path / "o"),
            "--universe",
            "around",
            "--u-max",
            "5",
            "--format",
            "json",
        ]
    )
    err = capsys.readouterr().err
    assert code == 0
    assert "--u-max" in err and "u_max_m" not in err and "universe='" not in err


def test_main__existing_output_names_the_flag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "s.npz").write_bytes(b"")
    assert main(["simulate", "none", "--out", str(tmp_path / "s.npz")]) == 1
    err = capsys.readouterr().err
    assert (
        err
        == f"fuzzyterrain: error: {str(tmp_path / 's.npz')!r} already exists; pass --force to overwrite it.\n"
    )


def test_python_m_fuzzyterrain__runs_the_cli() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "fuzzyterrain", "simulate", "--list"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert (out.returncode, out.stderr) == (0, "")
    assert out.stdout.split()[0] == "none"
