"""``fuzzyterrain.read``: one entry point for range images, point clouds and bags."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

import fuzzyterrain
from fuzzyterrain.scan import RangeScan, read_scan, write_scan
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.range_scan import drop_above
from fuzzyterrain.scan.read import check_read_options, read, scan_kind
from fuzzyterrain.scan.readers import read_point_cloud


def test_read__is_the_top_level_read() -> None:
    assert fuzzyterrain.read is read


@pytest.mark.parametrize(
    ("name", "kind"),
    [
        ("s.npz", "range image"),
        ("c.PCD", "point cloud"),
        ("c.xyz", "point cloud"),
        ("b.bag", "bag"),
        ("b.mcap", "bag"),
        ("b.db3", "bag"),
    ],
)
def test_scan_kind__from_the_name(name: str, kind: str) -> None:
    assert scan_kind(name) == kind


def test_scan_kind__a_folder_is_a_ros2_bag(tmp_path: Path) -> None:
    (tmp_path / "bag.npz").mkdir()
    assert scan_kind(tmp_path / "bag.npz") == "bag"


def test_read__range_image_with_limits_and_height_crop(
    tmp_path: Path, make_ground_scan: Callable[..., RangeScan]
) -> None:
    path = write_scan(tmp_path / "s.npz", make_ground_scan(dpsi_deg=2.0, slope=(0.1, 0.0)))
    scan = read(path, min_range_m=0.5, max_range_m=8.0, max_height_m=-0.9)
    expected = drop_above(read_scan(path, min_range_m=0.5, max_range_m=8.0), -0.9)
    assert isinstance(scan, RangeScan)
    assert (scan.min_range_m, scan.max_range_m) == (0.5, 8.0)
    np.testing.assert_array_equal(scan.range_m, expected.range_m)
    assert 0 < scan.n_returns < read_scan(path).n_returns  # the crop and limits removed returns


def test_read__point_cloud_as_read_point_cloud(tmp_path: Path, writers: ModuleType) -> None:
    path = writers.write_text(tmp_path / "c.xyz", writers.sample_xyz())
    options: dict[str, Any] = {"origin_m": (0.0, 0.0, 2.0), "max_height_m": -2.0}
    cloud = read(path, **options)
    expected = read_point_cloud(path, **options)
    assert isinstance(cloud, PointCloud)
    np.testing.assert_array_equal(cloud.xyz_m, expected.xyz_m)
    assert cloud.n_valid == writers.sample_xyz().shape[0] * 2 // 3  # z = 0.25 - 2 is cropped


@pytest.mark.parametrize(
    ("name", "options", "match"),
    [
        ("s.npz", {"transform": np.eye(4)}, r"^transform: for point clouds and bags only, not "),
        ("s.npz", {"frame": "rep103", "topic": "/p"}, r"^frame, topic: for point clouds"),
        ("s.npz", {"min_range_m": 5.0, "max_range_m": 2.0}, r"min_range_m 5 must be below max_"),
        ("c.pcd", {"max_range_m": 9.0}, r"range images; crop point clouds with max_height_m\.$"),
        ("c.pcd", {"topic": "/points"}, r"^topic/time_s apply to ROS bags \(\.bag, \.db3, \.mcap"),
        ("c.ply", {"time_s": 1.0}, r"^topic/time_s apply to ROS bags"),
        ("c.npy", {"index": 0}, r"^index applies to ROS bags and E57 files only\.$"),
        ("b.bag", {"index": 1, "time_s": 2.0}, r"^give index or time_s, not both\.$"),
        ("c.ply", {"rotation_axis": "w"}, r"^rotation_axis must be one of"),
        ("c.pcd", {"units": "m"}, r"^units applies to LAS/LAZ files only\.$"),
        (
            "s.npz",
            {"units": "m"},
            r"^units: for LAS/LAZ files only, not range images \(\.npz\)\.$",
        ),  # was: "for point clouds and bags"
    ],
)
def test_read__options_that_do_not_apply_are_refused_before_reading(
    tmp_path: Path, name: str, options: dict[str, Any], match: str
) -> None:
    with pytest.raises(ValueError, match=match):  # the file does not exist: nothing was read
        read(tmp_path / name, **options)


def test_read__allowed_options_reach_the_reader(tmp_path: Path) -> None:
    for name, options in [
        ("c.e57", {"index": 1}),
        ("b.bag", {"topic": "/p", "time_s": 1.0}),
        ("s.npz", {"min_range_m": 0.2, "max_height_m": 1.0}),
        ("c.xyz", {"units": "auto"}),  # the default, allowed everywhere
        ("s.npz", {"units": "auto"}),
    ]:
        with pytest.raises(FileNotFoundError):
            read(tmp_path / name, **options)


def test_check_read_options__names_options_as_asked() -> None:
    names = {"max_range_m": "--max-range", "max_height_m": "--max-height"}
    with pytest.raises(ValueError, match=r"^--max-range applies .* with --max-height\.$"):
        check_read_options("c.pcd", {"max_range_m": 1.0}, names=names)
    with pytest.raises(ValueError, match=r"^--axis must be one of"):
        check_read_options("c.pcd", {"rotation_axis": "w"}, names={"rotation_axis": "--axis"})


def test_check_read_options__unknown_option_is_a_type_error() -> None:
    with pytest.raises(TypeError, match=r"unknown read options \['max_range'\]"):
        check_read_options("s.npz", {"max_range": 1.0})
