"""Public functions a new user's trial called with wrong values (stop 20): each now says what it
expected and what it got, instead of a numpy or attribute error from deep inside."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import fuzzyterrain as ft
from fuzzyterrain.fuzzy.partition import TriangularPartition, UnevenPartition
from fuzzyterrain.mapping.reliability import occupancy_grid
from fuzzyterrain.simulate import SimulationConfig, simulate_scan
from fuzzyterrain.simulate.scanner import ScannerConfig
from fuzzyterrain.subsample.resolution import estimate_resolution_rad


@pytest.fixture(scope="module")
def truth() -> object:
    return simulate_scan(SimulationConfig(scanner=ScannerConfig(dpsi_deg=4.24)))[1]


@pytest.mark.parametrize("method", ["ground_z_m", "obstacle_mask"])
@pytest.mark.parametrize(
    ("args", "error", "match"),
    [
        (("a", "b"), TypeError, r"^x_m must be real numbers, got dtype <U1\.$"),
        ((None, None), TypeError, r"^x_m must be real numbers, got dtype object\.$"),
        ((1 + 2j, 0.0), TypeError, r"^x_m must be real numbers, got dtype complex128\.$"),
        (
            (np.zeros(3), np.zeros(4)),
            ValueError,
            r"^x_m and y_m must have shapes that broadcast to one, got \(3,\) and \(4,\)\.$",
        ),
    ],
)
def test_ground_truth_queries__refuse_what_is_no_coordinate(
    truth: object, method: str, args: tuple[object, object], error: type, match: str
) -> None:
    """Was: "could not convert string to float", numpy's broadcast error, NaN / False for None
    and a ComplexWarning dropping the imaginary part."""
    with pytest.raises(error, match=match):
        getattr(truth, method)(*args)


def test_ground_truth_queries__still_answer_numbers(truth: object) -> None:
    z = truth.ground_z_m(np.array([1.0, 2.0]), 5.0)  # type: ignore[attr-defined]
    assert z.shape == (2,) and np.all(np.isfinite(z))
    assert truth.obstacle_mask([0.0, 1.0], 5).dtype == bool  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (
            lambda: estimate_resolution_rad(np.zeros((5, 3))),  # type: ignore[arg-type]
            TypeError,
            r"^cloud must be a PointCloud, got ndarray: wrap the points as "
            r"PointCloud\(xyz_m, origin_m=\.\.\.\)\.$",
        ),
        (
            lambda: estimate_resolution_rad("x"),  # type: ignore[arg-type]
            TypeError,
            r"^cloud must be a PointCloud, got str\.$",
        ),
        (
            lambda: TriangularPartition("abc"),  # type: ignore[arg-type]
            TypeError,
            r"^peaks_m must be real peak positions in metres, got dtype <U3\.$",
        ),
        (
            lambda: occupancy_grid("x", UnevenPartition.geometric(k=2, r=1.3, u_max_m=5.0)),
            TypeError,
            r"^points_m must be real coordinates in metres, got dtype <U1\.$",
        ),
    ],
)
def test_public_functions__name_the_expected_type(
    call: Callable[[], object], error: type, match: str
) -> None:
    """Was: AttributeError "'numpy.ndarray' object has no attribute 'xyz_m'" and "could not
    convert string to float: 'abc'"."""
    with pytest.raises(error, match=match):
        call()


def test_evaluate__a_scan_passed_for_its_points_is_named() -> None:
    """Was: "raw_points_m must be real numbers …, got dtype object." for ``evaluate(map, scan)``."""
    scan = simulate_scan(SimulationConfig(scanner=ScannerConfig(dpsi_deg=4.24)))[0]
    fmap = ft.build_map(scan).map
    with pytest.raises(TypeError, match=r"got a RangeScan \(pass its points: \.points\(\)\)\.$"):
        ft.evaluate(fmap, scan)  # type: ignore[arg-type]
    assert ft.evaluate(fmap, scan.points()).rmse_m > 0


def test_real_array__the_points_hint_only_where_points_are_expected() -> None:
    """From a review: ``x must be real coordinates …, got a PointCloud (pass its points)`` was
    wrong advice for ``x`` (``.points()`` is ``(n, 3)``)."""
    from fuzzyterrain._coordinates import xy_arrays
    from fuzzyterrain.scan.cloud import PointCloud

    cloud = PointCloud(np.array([[1.0, 2.0, 0.0], [2.0, 2.0, 0.0]]))
    with pytest.raises(TypeError, match=r"^x must be real coordinates in metres, got dtype object"):
        xy_arrays(cloud, 0.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"got a PointCloud \(pass its points: \.points\(\)\)\.$"):
        occupancy_grid(cloud, UnevenPartition.geometric(k=2, r=1.3, u_max_m=5.0))  # type: ignore[arg-type]
