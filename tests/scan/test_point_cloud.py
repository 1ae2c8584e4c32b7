from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud


def _organized() -> np.ndarray:
    xyz = np.arange(18, dtype=np.float64).reshape(6, 3) + 1.0
    xyz[2] = np.nan
    xyz[4, 1] = np.inf  # a partial no-return becomes a full NaN row
    return xyz


def test_point_cloud__organized_keeps_rows_and_marks_no_returns() -> None:
    cloud = PointCloud(_organized(), grid_shape=(2, 3), source="grid")
    assert cloud.n_points == 6 and cloud.n_valid == 4 and cloud.grid_shape == (2, 3)
    assert np.isnan(cloud.xyz_m[[2, 4]]).all()
    np.testing.assert_array_equal(cloud.valid, [True, True, False, True, False, True])
    np.testing.assert_array_equal(cloud.points(), _organized()[[0, 1, 3, 5]])
    assert not cloud.xyz_m.flags.writeable and not cloud.origin_m.flags.writeable


def test_point_cloud__unorganized_drops_non_finite_rows_and_normalises_the_axis() -> None:
    cloud = PointCloud(_organized(), rotation_axis=(0.0, 0.0, 2.0), origin_m=(1, 2, 3))
    assert cloud.grid_shape is None and cloud.n_points == cloud.n_valid == 4
    np.testing.assert_array_equal(cloud.rotation_axis, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(cloud.ranges_m()[0], math.dist((1, 2, 3), (1, 2, 3)))


def test_point_cloud__defaults() -> None:
    cloud = PointCloud([[1.0, 2.0, 3.0]])
    np.testing.assert_array_equal(cloud.origin_m, 0.0)
    np.testing.assert_array_equal(cloud.rotation_axis, [0.0, 0.0, 1.0])
    assert cloud.resolution_rad is None and cloud.source == "<array>"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"xyz_m": np.zeros((4, 2))}, r"shape \(n, 3\), got \(4, 2\)"),
        ({"xyz_m": np.zeros(3)}, r"shape \(n, 3\)"),
        ({"xyz_m": np.zeros((2, 3), dtype=complex)}, "real numbers, got dtype complex128"),
        ({"xyz_m": np.array([["a", "b", "c"]])}, "real numbers"),
        ({"xyz_m": np.full((2, 3), np.nan)}, "at least one finite point, got none of 2"),
        ({"xyz_m": np.zeros((0, 3))}, "at least one finite point"),
        ({"grid_shape": (2, 2)}, r"rows \* cols = n_points = 6, got \(2, 2\)"),
        ({"grid_shape": (2.0, 3.0)}, "two integers"),
        ({"grid_shape": 6}, r"\(rows, cols\) or None"),
        ({"origin_m": (0.0, np.nan, 0.0)}, "origin_m must be finite"),
        ({"origin_m": (0.0, 0.0)}, r"origin_m must be a real \(3,\) vector"),
        ({"rotation_axis": (0.0, 0.0, 0.0)}, "non-zero vector"),
        (
            {"resolution_rad": (0.01, -0.01)},
            r"resolution_rad\[1\] must be a finite number > 0 and <= 3.14159",
        ),
        ({"resolution_rad": (0.01,)}, r"resolution_rad must be a tuple of 2"),
    ],
)
def test_point_cloud__rejects_bad_values(kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = {"xyz_m": np.ones((6, 3)), "source": "cloud.pcd"}
    args.update(kwargs)
    with pytest.raises(ScanFormatError, match=rf"cloud\.pcd: .*{match}"):
        PointCloud(**args)  # type: ignore[arg-type]


def test_transformed__moves_points_origin_and_axis() -> None:
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # +90° about z
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rot, (1.0, 2.0, 3.0)
    cloud = PointCloud([[1.0, 0.0, 0.0]], origin_m=(0.0, 0.0, 1.0), rotation_axis=(1, 0, 0))
    out = cloud.transformed(m)
    np.testing.assert_allclose(out.xyz_m, [[1.0, 3.0, 3.0]])
    np.testing.assert_allclose(out.origin_m, [1.0, 2.0, 4.0])
    np.testing.assert_allclose(out.rotation_axis, [0.0, 1.0, 0.0], atol=1e-15)


def test_transformed__rejects_a_scaling_matrix() -> None:
    with pytest.raises(ScanFormatError, match="expected a rotation"):
        PointCloud([[1.0, 0.0, 0.0]]).transformed(np.diag([2.0, 2.0, 2.0, 1.0]))


def test_filtered__organized_keeps_shape_and_unorganized_drops() -> None:
    xyz = np.array([[0.1, 0, 0], [2, 0, 0], [2, 0, 5], [3, 0, -1]], dtype=float)
    organized = PointCloud(xyz, grid_shape=(2, 2)).filtered(min_range_m=0.5, max_height_m=1.0)
    assert organized.n_points == 4
    np.testing.assert_array_equal(organized.valid, [False, True, False, True])
    loose = PointCloud(xyz).filtered(min_range_m=0.5, max_height_m=1.0)
    np.testing.assert_array_equal(loose.xyz_m, xyz[[1, 3]])
    assert PointCloud(xyz).filtered().n_points == 4  # no limit: unchanged


def test_filtered__range_is_measured_from_the_scanner_origin() -> None:
    cloud = PointCloud([[0.0, 0.0, 1.0], [0.0, 0.0, 3.0]], origin_m=(0.0, 0.0, 1.2))
    np.testing.assert_array_equal(cloud.filtered(min_range_m=0.5).xyz_m, [[0.0, 0.0, 3.0]])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"min_range_m": -1.0}, "min_range_m must be a finite number >= 0, got -1.0"),
        ({"min_range_m": math.inf}, "min_range_m must be a finite number"),
        ({"max_height_m": math.nan}, "max_height_m must be a finite number, got nan"),
    ],
)
def test_filtered__rejects_bad_limits(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        PointCloud([[1.0, 0.0, 0.0]]).filtered(**kwargs)


@pytest.mark.parametrize("kwargs", [{"min_range_m": "0.5"}, {"max_height_m": True}])
def test_filtered__rejects_limits_that_are_not_numbers(kwargs: dict[str, object]) -> None:
    with pytest.raises(TypeError, match=r"_m must be a finite number.*\((str|bool)\)"):
        PointCloud([[1.0, 0.0, 0.0]]).filtered(**kwargs)  # type: ignore[arg-type]


def test_filtered__nothing_left_is_a_scan_format_error() -> None:
    cloud = PointCloud([[1.0, 0.0, 2.0]], source="s.ply")
    with pytest.raises(ScanFormatError, match=r"s\.ply: expected points left after the filters"):
        cloud.filtered(max_height_m=0.0)


def test_point_cloud__rows_beyond_the_coordinate_limit_are_no_returns() -> None:
    xyz = np.array([[1.0, 2.0, 0.0], [1e300, 0.0, 0.0], [0.0, -1e10, 0.0], [0.0, 1e9, 0.0]])
    cloud = PointCloud(xyz, rotation_axis=(1e308, 1e308, 0.0))
    np.testing.assert_array_equal(cloud.points(), xyz[[0, 3]])
    np.testing.assert_array_equal(cloud.ranges_m(), [math.sqrt(5.0), 1e9])
    np.testing.assert_allclose(cloud.rotation_axis, [2**-0.5, 2**-0.5, 0.0], rtol=1e-15)
    organized = PointCloud(xyz, grid_shape=(2, 2))
    np.testing.assert_array_equal(organized.valid, [True, False, False, True])
