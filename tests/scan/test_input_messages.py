"""How the readers speak: one wording for a missing input, a readable info line for a point cloud
and a pointer to ``fuzzyterrain.read`` when ``read_scan`` is given another format."""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzyterrain
from fuzzyterrain.errors import ScanFormatError, TransformNotFoundError
from fuzzyterrain.export.map_json import load_map
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.pose import read_transform
from fuzzyterrain.scan.readers import read_bag, read_pcd, read_point_cloud, read_text
from fuzzyterrain.scan.readers.dispatch import _summary
from fuzzyterrain.simulate.truth import read_ground_truth

READERS: list[tuple[Callable[[Path], Any], str, str]] = [
    (fuzzyterrain.read, "nope.pcd", "Scan file"),
    (fuzzyterrain.read, "nope.npz", "Scan file"),
    (fuzzyterrain.read, "nope.db3", "Scan file"),
    (fuzzyterrain.read_scan, "nope.npz", "Scan file"),
    (read_point_cloud, "nope.ply", "Scan file"),
    (read_pcd, "nope.pcd", "Point-cloud file"),
    (read_text, "nope.xyz", "Point-cloud file"),
    (read_bag, "nope.bag", "Bag"),
    (read_transform, "nope.txt", "Transform file"),
    (load_map, "nope.json", "Map file"),
    (read_ground_truth, "nope.truth.npz", "Ground-truth file"),
]


@pytest.mark.parametrize(
    ("reader", "name", "what"), READERS, ids=lambda v: getattr(v, "__name__", v)
)
def test_missing_input__one_wording_for_every_reader(
    tmp_path: Path, reader: Callable[[Path], Any], name: str, what: str
) -> None:
    """Catches "does not exist." next to "does not exist or is not a file."."""
    path = tmp_path / name
    with pytest.raises(FileNotFoundError) as info:
        reader(path)
    assert str(info.value) == f"{what} {str(path)!r} does not exist."


def test_missing_input__a_folder_or_a_device_says_so(tmp_path: Path) -> None:
    (tmp_path / "d.npz").mkdir()
    with pytest.raises(
        FileNotFoundError, match=r"^Scan file '.*d\.npz' is a folder, not a file\.$"
    ):
        fuzzyterrain.read_scan(tmp_path / "d.npz")
    with pytest.raises(FileNotFoundError, match=r"^Point-cloud file '/dev/null' is not a regular"):
        read_text("/dev/null")
    with pytest.raises(TransformNotFoundError, match=r"^Transform file '.*' is a folder, not a"):
        read_transform(tmp_path)


def test_read_scan__another_format_points_to_read(tmp_path: Path) -> None:
    """Catches a bare "not a readable NPZ archive" for a ``.pcd`` given to ``read_scan``."""
    pcd = tmp_path / "c.pcd"
    pcd.write_text("VERSION 0.7\n")
    with pytest.raises(ScanFormatError) as info:
        fuzzyterrain.read_scan(pcd)
    message = str(info.value)
    assert message.startswith(f"{pcd}: not a readable NPZ archive")
    assert message.endswith("fuzzyterrain.read reads every supported format (point clouds, bags).")
    junk = tmp_path / "junk.npz"  # a damaged .npz: no pointer, the file is meant as one
    junk.write_text("VERSION 0.7\n")
    with pytest.raises(ScanFormatError) as info:
        fuzzyterrain.read_scan(junk)
    assert "fuzzyterrain.read" not in str(info.value)


@pytest.mark.parametrize(
    ("kwargs", "expected"),
    [
        ({}, "4 points (4 finite), unorganized, scanner origin (0, 0, 0) m, rotation axis z."),
        (
            {"grid_shape": (2, 2), "origin_m": (1.23456, -0.0001, 512345.6789)},
            "4 points (4 finite), organized 2 x 2, scanner origin (1.235, 0, 512345.679) m, "
            "rotation axis z.",
        ),
        ({"rotation_axis": (0.0, 0.0, -2.0)}, "rotation axis -z."),
        ({"rotation_axis": (3.0, 0.0, 0.0)}, "rotation axis x."),
        ({"rotation_axis": (1.0, 0.0, 1.0)}, "rotation axis (0.707, 0, 0.707)."),
        ({"rotation_axis": (0.0, -1.0, 1.0)}, "rotation axis (0, -0.707, 0.707)."),
    ],
)
def test_summary__reads_as_text_not_python_reprs(kwargs: dict[str, Any], expected: str) -> None:
    """Catches ``grid None, origin [0.0, 0.0, 0.0], axis [0.0, 0.0, 1.0]``."""
    cloud = PointCloud(np.eye(4, 3) + 1.0, source="c.xyz", **kwargs)
    line = _summary(cloud)
    assert line.startswith("c.xyz: ") and line.endswith(expected)
    assert not re.search(r"None|\[|\]|\.0\b", line)


def test_read_point_cloud__logs_the_summary(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    path = tmp_path / "c.xyz"
    np.savetxt(path, [[1.0, 2.0, -1.0], [2.0, 3.0, -1.0], [0.0, 2.5, -1.0]])
    shift = np.eye(4)
    shift[2, 3] = 0.5  # the scanner 0.5 m above the robot origin
    c, s = math.cos(math.pi / 2), math.sin(math.pi / 2)
    with caplog.at_level(logging.INFO, logger="fuzzyterrain.scan.readers.dispatch"):
        read_point_cloud(path, transform=shift, rotation_axis=(c, s, 0.0))
    assert caplog.messages == [
        f"{path}: 3 points (3 finite), unorganized, scanner origin (0, 0, 0.5) m, rotation axis y."
    ]
