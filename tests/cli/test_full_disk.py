"""A write that fails (file size limit, as on a full disk) gives one error line naming the final
file, leaves nothing behind and keeps the earlier output that ``--force`` was to replace.

The subprocess runs with ``RLIMIT_FSIZE`` = 1000 bytes and SIGXFSZ ignored, so every write past
1000 bytes fails with EFBIG; every output below is larger than that (``summary.json`` is not, and
it is written last).
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

from fuzzyterrain.cli.main import main
from fuzzyterrain.errors import FuzzyTerrainError
from fuzzyterrain.export.outputs import FORMATS, check_formats

RunCli = Callable[..., subprocess.CompletedProcess[str]]
Hashes = Callable[[Path], dict[str, str]]
ErrorLine = Callable[[str], str]
LIMIT_BYTES = 1000


def _available(name: str) -> bool:
    try:
        check_formats([name])
    except FuzzyTerrainError:  # a missing optional library
        return False
    return True


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_map__full_disk_keeps_the_earlier_output(
    tmp_path: Path,
    small_scan: Path,
    run_cli: RunCli,
    hashes: Hashes,
    error_line: ErrorLine,
    fmt: str,
) -> None:
    if not _available(fmt):
        pytest.skip(f"format {fmt} needs an optional library")
    args = ["map", "scan.npz", "--out", "out", "--k", "3", "--format", fmt]
    assert main(["-q", *[str(tmp_path / a) if a in {"scan.npz", "out"} else a for a in args]]) == 0
    before = hashes(tmp_path)
    done = run_cli([*args, "--force", "--k", "2"], max_file_bytes=LIMIT_BYTES)
    assert done.returncode == 1
    assert error_line(done.stderr) == (
        f"fuzzyterrain: error: could not write 'out/{FORMATS[fmt][0]}': "
        + ("disk I/O error." if fmt == "gridmap" else "File too large.")
    )
    assert hashes(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "scan.npz"]


def test_reproduce__full_disk_leaves_nothing(
    tmp_path: Path, run_cli: RunCli, error_line: ErrorLine
) -> None:
    args = ["reproduce", "--scenes", "none", "--dpsi-deg", "4.24", "--no-qslim", "--out", "r"]
    done = run_cli(args, max_file_bytes=LIMIT_BYTES)
    assert done.returncode == 1
    assert (
        error_line(done.stderr)
        == "fuzzyterrain: error: could not write 'r/table1.md': File too large."
    )
    assert list(tmp_path.iterdir()) == []


def test_simulate__full_disk_keeps_the_earlier_files(
    tmp_path: Path, run_cli: RunCli, hashes: Hashes, error_line: ErrorLine
) -> None:
    for name in ("s.npz", "s.truth.npz"):
        (tmp_path / name).write_text("earlier")
    before = hashes(tmp_path)
    args = ["simulate", "none", "--out", "s.npz", "--dpsi-deg", "4.24", "--force"]
    done = run_cli(args, max_file_bytes=LIMIT_BYTES)
    assert done.returncode == 1
    assert error_line(done.stderr) == (
        "fuzzyterrain: error: could not write 's.truth.npz': File too large."
    )
    assert hashes(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.npz", "s.truth.npz"]
