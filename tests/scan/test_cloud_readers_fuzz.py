"""Property: a truncated or bit-flipped file of any format gives a clear error or a valid cloud.

Never another exception, a crash or a hang. Examples are derandomised (reproducible in CI) and
bounded so that the whole module runs in well under 30 s.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyterrain.errors import InputWarning, ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers import read_point_cloud

FORMATS = (
    "pcd_ascii",
    "pcd_binary",
    "pcd_binary_compressed",
    "ply_ascii",
    "ply_binary",
    "las",
    "laz",
    "e57",
    "xyz",
    "csv",
    "npy",
    "ros1.bag",
    "ros2.mcap",
    "ros2.db3",
)
MAX_SECONDS = 5.0


@pytest.fixture(scope="module")
def valid_files(tmp_path_factory: pytest.TempPathFactory, writers: ModuleType) -> dict[str, Path]:
    """One small valid file per format (organized where the format allows it)."""
    w = writers
    folder = tmp_path_factory.mktemp("valid")
    xyz, grid = w.sample_xyz(organized=True), (w.ROWS, w.COLS)
    flat = w.sample_xyz()
    files = {
        f"pcd_{e}": w.write_pcd(folder / f"{e}.pcd", xyz, encoding=e, grid=grid)
        for e in ("ascii", "binary", "binary_compressed")
    }
    files["ply_ascii"] = w.write_ply(folder / "a.ply", flat, text=True)
    files["ply_binary"] = w.write_ply(folder / "b.ply", flat)
    files["las"] = w.write_las(folder / "c.las", flat)
    files["laz"] = w.write_las(folder / "c.laz", flat)
    files["e57"] = w.write_e57(folder / "c.e57", xyz, grid=grid)
    files["xyz"] = w.write_text(folder / "c.xyz", flat)
    files["csv"] = w.write_text(folder / "c.csv", flat, header="x,y,z")
    np.save(folder / "c.npy", xyz.reshape(*grid, 3))
    files["npy"] = folder / "c.npy"
    files["ros1.bag"] = w.write_bag(folder / "c.bag", [xyz], ros1=True, grid=grid)
    mcap = w.write_bag(folder / "m", [xyz], ros1=False, grid=grid, mcap=True)
    files["ros2.mcap"] = next(mcap.glob("*.mcap"))
    db3 = w.write_bag(folder / "d", [xyz], ros1=False, grid=grid)
    files["ros2.db3"] = next(db3.glob("*.db3"))
    for path in files.values():
        read_point_cloud(path)  # every original is valid
    return files


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("damaged")


@st.composite
def damage(draw: st.DrawFn, size: int) -> bytes | tuple[tuple[int, int], ...]:
    """Either a truncation length or up to four (byte, bit) flips."""
    if draw(st.booleans()):
        return bytes(draw(st.integers(0, size - 1)).to_bytes(8, "little"))
    flips = st.tuples(st.integers(0, size - 1), st.integers(0, 7))
    return tuple(draw(st.lists(flips, min_size=1, max_size=4)))


@pytest.mark.parametrize("fmt", FORMATS)
@settings(max_examples=100, deadline=None, derandomize=True, database=None)
@given(data=st.data())
def test_damaged_file__clear_error_or_valid_cloud(
    valid_files: dict[str, Path], scratch: Path, fmt: str, data: st.DataObject
) -> None:
    original = valid_files[fmt].read_bytes()
    change = data.draw(damage(len(original)))
    if isinstance(change, bytes):
        damaged = original[: int.from_bytes(change, "little")]
    else:
        buf = bytearray(original)
        for pos, bit in change:
            buf[pos] ^= 1 << bit
        damaged = bytes(buf)
    path = scratch / valid_files[fmt].name
    path.write_bytes(damaged)
    start = time.perf_counter()
    cloud: PointCloud | None = None
    error = ""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            cloud = read_point_cloud(path)
        except (ScanFormatError, FileNotFoundError) as exc:
            error = str(exc)
    assert time.perf_counter() - start < MAX_SECONDS
    for w in caught:  # damaged coordinates may lie far from the scanner: said, not hidden
        assert w.category is InputWarning and path.name in str(w.message), w
    if cloud is None:
        assert path.name in error  # the message names the file
    else:
        assert cloud.n_valid > 0 and np.isfinite(cloud.points()).all()
