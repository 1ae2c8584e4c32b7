"""Damaged point-cloud files through the CLI: one clear error line, exit 1, no output left."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from fuzzyterrain.cli.main import main

GRID = (4, 6)


def _text(writers: ModuleType, path: Path) -> bytes:
    data = writers.write_text(path, writers.sample_xyz()).read_bytes()
    return data[: data.rstrip().rfind(b" ")]  # the last line loses its z


def _npy(writers: ModuleType, path: Path) -> bytes:
    np.save(path, writers.sample_xyz())
    return path.read_bytes()[:-8]


def _half(write: Callable[[ModuleType, Path], Path]) -> Callable[[ModuleType, Path], bytes]:
    def truncated(writers: ModuleType, path: Path) -> bytes:
        data = write(writers, path).read_bytes()
        return data[: len(data) // 2]

    return truncated


TRUNCATED: dict[str, Callable[[ModuleType, Path], bytes]] = {
    "pcd": _half(lambda w, p: w.write_pcd(p, w.sample_xyz(organized=True), grid=GRID)),
    "ply": _half(lambda w, p: w.write_ply(p, w.sample_xyz())),
    "las": _half(lambda w, p: w.write_las(p, w.sample_xyz())),
    "laz": _half(lambda w, p: w.write_las(p, w.sample_xyz())),
    "e57": _half(lambda w, p: w.write_e57(p, w.sample_xyz(), grid=None)),
    "xyz": _text,
    "npy": _npy,
    "bag": _half(lambda w, p: w.write_bag(p, [w.sample_xyz()], ros1=True)),
}


@pytest.mark.parametrize("suffix", sorted(TRUNCATED))
def test_map__truncated_file_is_one_error_line_and_no_output(
    tmp_path: Path, writers: ModuleType, capsys: pytest.CaptureFixture[str], suffix: str
) -> None:
    good = tmp_path / "good" / f"scan.{suffix}"
    good.parent.mkdir()
    bad = tmp_path / f"broken.{suffix}"
    bad.write_bytes(TRUNCATED[suffix](writers, good))
    assert 0 < bad.stat().st_size < good.stat().st_size
    out = tmp_path / "out"
    capsys.readouterr()
    assert main(["map", str(bad), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("fuzzyterrain: error:"), err
    assert bad.name in err
    assert "Traceback" not in err
    assert not out.exists()
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".out")]
