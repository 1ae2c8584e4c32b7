"""Scanner origins: far ones are refused or warned about, georeferenced clouds map around 0."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from fuzzyterrain.cli.main import main
from fuzzyterrain.errors import InputWarning, ScanFormatError
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.origin import check_origin, origin_distance_m
from fuzzyterrain.scan.readers import read_point_cloud
from fuzzyterrain.subsample.cloud import spherical_subsample_cloud
from fuzzyterrain.subsample.resolution import estimate_resolution_rad

UTM = np.array([500_000.0, 5_000_000.0, 300.0])  # the scanner of the georeferenced clouds
FAR = [(1e30, 0.0, 0.0), (0.0, 0.0, 1e30), (1e25, 0.0, 0.0), (-3e8, 0.0, 0.0)]
TOO_FAR = r"the scanner origin \(origin_m, PCD VIEWPOINT\) must lie within 1e\+06 x max\(diagonal"


def _ground(n: int = 20_000, seed: int = 3) -> np.ndarray:
    """Points of the plane z = -1 + 0.05 x in front of a scanner at 0, mm-exact (LAS scale)."""
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-9.5, 9.5, n), rng.uniform(0.5, 9.5, n)
    return np.round(np.stack([x, y, -1.0 + 0.05 * x], axis=1), 3)


def _write_text(path: Path, xyz: np.ndarray) -> Path:
    np.savetxt(path, xyz, fmt="%.3f")
    return path


def test_origin_distance_m__zero_inside_and_euclidean_outside() -> None:
    cloud = PointCloud([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]], origin_m=(6.0, 8.0, 2.0))
    assert origin_distance_m(cloud) == (np.hypot(np.hypot(3.0, 4.0), 2.0), 5.0)
    assert origin_distance_m(PointCloud(_ground(), origin_m=(1.0, 2.0, -1.0)))[0] == 0.0


@pytest.mark.parametrize("origin", FAR)
def test_spherical_subsample_cloud__far_origin_is_a_clear_error(origin: tuple[float, ...]) -> None:
    """Was: ValueError 'negative dimensions are not allowed', OverflowError, or a map."""
    cloud = PointCloud(_ground(), origin_m=origin)
    with pytest.raises(ScanFormatError, match=TOO_FAR + r".* got \["):
        spherical_subsample_cloud(cloud, 0.5)
    with pytest.raises(ScanFormatError, match=TOO_FAR):
        estimate_resolution_rad(cloud)
    with pytest.raises(ScanFormatError, match=TOO_FAR):
        build_map(cloud)


def test_check_origin__limit_is_a_million_diagonals_at_least_one_metre() -> None:
    diag = float(np.sqrt(2.0))
    check_origin(PointCloud([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]], origin_m=(1e6 * diag, 0, 0)))
    with pytest.raises(ScanFormatError, match=r"within 1e\+06 x .* = 1.41e\+06 m"):
        check_origin(PointCloud([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]], origin_m=(1.1e6 * diag, 0, 0)))
    check_origin(PointCloud([[5.0, 0.0, 0.0]], origin_m=(5.0 - 1e6, 0.0, 0.0)))  # one point: 1 m
    with pytest.raises(
        ScanFormatError, match=r"= 1e\+06 m of the points' bounding box \(diagonal 0 m\)"
    ):
        check_origin(PointCloud([[5.0, 0.0, 0.0]], origin_m=(5.0 - 1.01e6, 0.0, 0.0)))


@pytest.mark.parametrize("origin", FAR)
def test_read_point_cloud__far_origin_is_a_clear_error(
    tmp_path: Path, origin: tuple[float, ...]
) -> None:
    path = _write_text(tmp_path / "g.xyz", _ground())
    with pytest.raises(ScanFormatError, match="g.xyz: " + TOO_FAR):
        read_point_cloud(path, origin_m=origin)


@pytest.mark.parametrize("viewpoint", ["1e30 0 0", "0 0 1e30", "1e25 0 0"])
def test_read_point_cloud__far_pcd_viewpoint_is_a_clear_error(
    writers: ModuleType, tmp_path: Path, viewpoint: str
) -> None:
    """Was: OverflowError in the sub-sampling (VIEWPOINT 1e30 0 0 ...)."""
    path = writers.write_pcd(tmp_path / "v.pcd", _ground(500), viewpoint=f"{viewpoint} 1 0 0 0")
    with pytest.raises(ScanFormatError, match="v.pcd: " + TOO_FAR):
        read_point_cloud(path)


@pytest.mark.parametrize("option", [["--origin", "1e30,0,0"], ["--origin", "0,0,1e30"]])
def test_map__far_origin_is_one_error_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], option: list[str]
) -> None:
    path = _write_text(tmp_path / "g.xyz", _ground())
    out = tmp_path / "out"
    capsys.readouterr()
    assert main(["map", str(path), *option, "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("fuzzyterrain: error: ") and err.count("\n") == 1, err
    assert "must lie within 1e+06 x max(diagonal, 1 m)" in err
    assert not out.exists()


def test_read_point_cloud__utm_las_with_origin_is_centred_at_the_scanner(
    writers: ModuleType, tmp_path: Path
) -> None:
    """Was: 'no return inside the universe' (the points stayed at UTM coordinates)."""
    local = _ground()
    path = writers.write_las(tmp_path / "utm.las", local + UTM, offset=UTM)
    cloud = read_point_cloud(path, origin_m=UTM)  # no InputWarning (filterwarnings = error)
    np.testing.assert_array_equal(cloud.origin_m, 0.0)
    np.testing.assert_allclose(cloud.xyz_m, local, rtol=0.0, atol=1e-6)  # LAS: mm integers
    result = build_map(cloud)
    x = np.linspace(-8.0, 8.0, 9)
    y = np.linspace(1.0, 9.0, 9)
    np.testing.assert_allclose(result.map.elevation(x, y), -1.0 + 0.05 * x, atol=2e-3)


def test_read_point_cloud__transform_moves_the_input_origin_to_the_robot_frame(
    writers: ModuleType, tmp_path: Path
) -> None:
    """With a transform the map origin is the robot's, and --origin is moved into it."""
    path = writers.write_las(tmp_path / "utm.las", _ground() + UTM, offset=UTM)
    robot_from_utm = np.eye(4)
    robot_from_utm[:3, 3] = [0.5, 0.0, 0.6] - UTM  # scanner 0.5 m right, 0.6 m up
    cloud = read_point_cloud(path, origin_m=UTM, transform=robot_from_utm)
    np.testing.assert_allclose(cloud.origin_m, [0.5, 0.0, 0.6], rtol=0.0, atol=1e-9)
    centred = read_point_cloud(path, origin_m=UTM)
    np.testing.assert_allclose(
        cloud.xyz_m, centred.xyz_m + np.array([0.5, 0.0, 0.6]), rtol=0.0, atol=1e-9
    )


def test_read_point_cloud__origin_far_outside_the_data_warns(
    writers: ModuleType, tmp_path: Path
) -> None:
    """Was: silent, the scanner origin 5,000 km away (a transform that translates only)."""
    path = writers.write_las(tmp_path / "utm.las", _ground() + UTM, offset=UTM)
    utm_to_local = np.eye(4)
    utm_to_local[:3, 3] = -UTM
    with pytest.warns(InputWarning, match=r"utm.las: the scanner origin \[0.0, 0.0, 0.0\] lies 5"):
        cloud = read_point_cloud(path, transform=utm_to_local)
    np.testing.assert_array_equal(cloud.origin_m, -UTM)
    with pytest.warns(InputWarning) as rec:
        read_point_cloud(path)
    assert [str(w.message).split(": ", 1)[1][:60] for w in rec] == [
        "the scanner origin [0.0, 0.0, 0.0] lies 5.02e+06 m from the ",
        "coordinates reach 5.00001e+06 m, beyond 100000 m without a t",
    ]
    assert "a map uses all points, on their extent, in the file's coordinates" in str(
        rec[0].message
    )
    assert str(rec[1].message).endswith("or a transform to the robot frame to map about it.")


def test_read_point_cloud__large_coordinates_without_transform_warn(tmp_path: Path) -> None:
    """Was: silent (coordinates of 1e5 m and more kept in the map frame)."""
    far = np.r_[_ground(), [[2e5, 5.0, -1.0]]]  # the origin lies inside the bounding box
    path = _write_text(tmp_path / "g.xyz", far)
    with pytest.warns(InputWarning, match=r"g.xyz: coordinates reach 200000 m, beyond 100000 m"):
        read_point_cloud(path)
    read_point_cloud(path, transform=np.eye(4))  # with a transform: silent
    _write_text(path, np.r_[_ground(), [[99_990.0, 5.0, -1.0]]])  # 99,990 m at most: silent
    read_point_cloud(path)


def test_read_point_cloud__no_warning_for_an_origin_within_a_diagonal(tmp_path: Path) -> None:
    path = _write_text(tmp_path / "g.xyz", _ground())  # bounding box 19 x 9 x 0.95 m
    read_point_cloud(path, origin_m=(0.0, -20.0, 0.0))  # 20.5 m away, diagonal 21.0 m: silent
    with pytest.warns(InputWarning, match=r"lies 21.5 m from the points' bounding box"):
        read_point_cloud(path, origin_m=(0.0, -21.0, 0.0))


def test_map__utm_las_with_origin(writers: ModuleType, tmp_path: Path) -> None:
    """Was: exit 1, 'no return inside the universe'."""
    path = writers.write_las(tmp_path / "utm.las", _ground() + UTM, offset=UTM)
    out = tmp_path / "out"
    assert main(["map", str(path), "--origin", "500000,5000000,300", "--out", str(out)]) == 0
    assert (out / "map.json").is_file()


def test_map__utm_las_without_origin_maps_on_its_extent(
    writers: ModuleType, tmp_path: Path
) -> None:
    """Was: exit 1, 'the sub-sampling cells ... are finer than 1e-06 rad' (no --origin)."""
    path = writers.write_las(tmp_path / "utm.las", _ground() + UTM, offset=UTM)
    with pytest.warns(InputWarning):  # the origin, the large coordinates
        cloud = read_point_cloud(path)
    result = build_map(cloud)
    assert result.sample.method == "all" and result.map.training_points >= 0.97 * 20_000
    assert result.universe.startswith("extent: the origin lies 5.025e+06 m")
    assert result.universe.endswith("spherical sub-sampling (p) does not apply.")
    assert result.map.frame.origin == "input"  # not "at the scanner's optical centre"
    x0, x1, y0, y1 = result.map.partition.bounds_m
    assert UTM[0] - 9.5 <= x0 < x1 <= UTM[0] + 9.5 and UTM[1] + 0.5 <= y0 < y1 <= UTM[1] + 9.5
    z = result.map.masked_elevation(np.full(5, UTM[0]), UTM[1] + np.linspace(1.0, 9.0, 5))
    np.testing.assert_allclose(z, UTM[2] - 1.0, rtol=0.0, atol=0.01)  # the plane at x = 0
    out = tmp_path / "out"
    assert main(["-q", "map", str(path), "--out", str(out)]) == 0
    assert "origin at the scanner" not in (out / "map.json").read_text()
