"""Reading the real scans of ``../shared/data`` (skipped, with the reason, when absent)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from fuzzyterrain.scan.readers import read_point_cloud
from fuzzyterrain.subsample.cloud import spherical_subsample_cloud
from fuzzyterrain.subsample.resolution import estimate_resolution_rad

OUSTER = ("husky", "tradr", "tradr2024")


@pytest.mark.parametrize("name", OUSTER)
def test_ouster_pcd__organized_128_x_1024_in_base_link(real_data: Path, name: str) -> None:
    folder = real_data / "ouster-offroad"
    sensor = read_point_cloud(folder / f"{name}.pcd")
    assert sensor.grid_shape == (128, 1024) and sensor.n_points == 131072
    assert 0.4 * sensor.n_points < sensor.n_valid < sensor.n_points
    tf = np.loadtxt(folder / f"{name}.base_link_from_sensor.txt")
    cloud = read_point_cloud(folder / f"{name}.pcd", transform=tf, frame="rep103", min_range_m=0.7)
    # REP-103 base_link (x forward, y left) to the paper's frame: X = -y, Y = x, Z = z
    np.testing.assert_allclose(cloud.origin_m, [-tf[1, 3], tf[0, 3], tf[2, 3]], atol=1e-12)
    np.testing.assert_allclose(cloud.rotation_axis, [-tf[1, 2], tf[0, 2], tf[2, 2]], atol=1e-3)
    ranges = cloud.ranges_m()
    assert np.nanmin(ranges) >= 0.7 and cloud.grid_shape == (128, 1024)
    np.testing.assert_allclose(  # rigid: ranges from the scanner are kept
        ranges[cloud.valid], sensor.ranges_m()[cloud.valid], atol=1e-9
    )


def test_husky__resolution_and_spherical_counts(real_data: Path) -> None:
    folder = real_data / "ouster-offroad"
    cloud = read_point_cloud(
        folder / "husky.pcd", transform=folder / "husky.base_link_from_sensor.txt", frame="rep103"
    )
    scan_rad, rotation_rad = estimate_resolution_rad(cloud)
    assert math.degrees(rotation_rad) == pytest.approx(360.0 / 1024, rel=1e-3)  # azimuth step
    assert math.degrees(scan_rad) == pytest.approx(92.0 / 127, rel=0.1)  # beam spacing, staggered
    counts = [spherical_subsample_cloud(cloud, p).n_points for p in (1.0, 0.5, 0.25)]
    assert counts[0] < cloud.n_valid and 3.5 < counts[0] / counts[1] < 4.5  # about p^2
    assert 3.5 < counts[1] / counts[2] < 4.5
    assert 7000 < counts[1] < 8500


def test_husky__traversed_ground_matches_the_cloud(real_data: Path) -> None:
    """The ground points the robot drove over, transformed the same way, lie on the cloud."""
    folder = real_data / "ouster-offroad"
    tf = folder / "husky.base_link_from_sensor.txt"
    cloud = read_point_cloud(folder / "husky.pcd", transform=tf, frame="rep103")
    ground_sensor = np.loadtxt(folder / "husky.traversed_ground_xyz_sensor.txt")
    m = np.loadtxt(tf)
    robot = ground_sensor @ m[:3, :3].T + m[:3, 3]
    ground = np.stack([-robot[:, 1], robot[:, 0], robot[:, 2]], axis=1)
    assert np.median(ground[:, 2]) == pytest.approx(-0.69 + 0.542, abs=0.03)
    pts = cloud.points()
    dist, nearest = cKDTree(pts[:, :2]).query(ground[:, :2])
    close = dist < 0.1
    assert close.mean() > 0.9
    assert np.median(np.abs(pts[nearest[close], 2] - ground[close, 2])) < 0.03


@pytest.mark.parametrize(("name", "n"), [("cloud00000.xyz", 24989), ("cloud00002.ply", 24154)])
def test_rotating_sick__text_and_ply(real_data: Path, name: str, n: int) -> None:
    cloud = read_point_cloud(real_data / "rotating-sick-outdoor" / name)
    assert cloud.grid_shape is None and cloud.n_points == n
    assert np.percentile(cloud.xyz_m[:, 2], 5) == pytest.approx(-1.0, abs=0.1)  # the ground
    spacing = estimate_resolution_rad(cloud)
    assert spacing[0] == spacing[1] and 0.1 < math.degrees(spacing[0]) < 3.0
    sample = spherical_subsample_cloud(cloud, 0.5)
    assert sample.source_shape == (n,) and 0.1 * n < sample.n_points < 0.5 * n


def test_rotating_sick__every_point_written_three_times_gives_the_same_map(
    real_data: Path, tmp_path: Path
) -> None:
    """Was: 4,806 instead of 2,121 training points and another map (issue 8, item 10)."""
    from fuzzyterrain.cli.main import main

    source = real_data / "rotating-sick-outdoor" / "cloud00000.xyz"
    lines = source.read_text().splitlines(keepends=True)
    thrice = tmp_path / "thrice.xyz"
    thrice.write_text("".join(line * 3 for line in lines))
    for path, out in ((source, "once"), (thrice, "thrice")):
        assert (
            main(["map", str(path), "--no-plot", "--preset", "paper", "--out", str(tmp_path / out)])
            == 0
        )
    once_json = json.loads((tmp_path / "once" / "summary.json").read_text())
    thrice_json = json.loads((tmp_path / "thrice" / "summary.json").read_text())
    assert once_json["training_points"] == thrice_json["training_points"] == 2121
    assert thrice_json["rmse_m"] == pytest.approx(once_json["rmse_m"], rel=1e-12)
    assert (tmp_path / "thrice" / "map.json").read_bytes() == (
        tmp_path / "once" / "map.json"
    ).read_bytes()
