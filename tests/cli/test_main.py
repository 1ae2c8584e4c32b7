"""The CLI's error lines: library errors in the CLI's terms."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fuzzyterrain.cli.main import cli_message, main
from fuzzyterrain.errors import OutputExistsError, ScanFormatError


@pytest.mark.parametrize(
    ("message", "expected"),
    [
        (
            "output 'force=True' already exists; pass force=True to replace it.",
            "output 'force=True' already exists; pass --force to replace it.",
        ),
        ("'s.npz' already exists (pass overwrite=True to replace it).", "(pass --force to"),
        ("'a' exists and is not a file; not replacing it even with force=True.", "with --force."),
    ],
)
def test_cli_message__names_the_option_of_the_remedy(message: str, expected: str) -> None:
    assert expected in cli_message(OutputExistsError(message))


def test_cli_message__leaves_other_errors_alone() -> None:
    text = "s.pcd: bad header; force=True"
    assert cli_message(ScanFormatError(text)) == text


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
