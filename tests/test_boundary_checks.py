"""Public functions a new user's trial called with wrong values (stop 20): each now says what it
expected and what it got, instead of a numpy or attribute error from deep inside."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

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


# --- from a systematic probe of the public API (stop 20) --------------------------------------


@pytest.fixture(scope="module")
def small_map() -> object:
    scan = simulate_scan(SimulationConfig(scanner=ScannerConfig(dpsi_deg=4.24)))[0]
    return ft.build_map(scan).map


@pytest.mark.parametrize(
    ("unit", "match"),
    [("m\nend_header", r"'m\\nend_header'"), ("m/s²", r"'m/s²'"), ("x" * 201, "at most 200")],
)
def test_layer_text__one_line_of_printable_ascii(small_map: object, unit: str, match: str) -> None:
    """Was: a unit with a newline accepted and written into map.ply's header, which then read
    back as "expected a PLY element 'vertex', got elements []"; a non-ASCII one failed in the PLY
    writer with a UnicodeEncodeError."""
    surface = small_map.elevation_surface  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match=rf"^unit must be one line of printable ASCII.*{match}"):
        small_map.with_layer("lay", surface, unit=unit)  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match=r"^description must be one line of printable ASCII"):
        small_map.with_layer("lay", surface, unit="m", description="a\tb")  # type: ignore[attr-defined]


def test_layer_text__a_plain_unit_reaches_the_ply_and_reads_back(
    small_map: object, tmp_path: Path
) -> None:
    from fuzzyterrain.export.mesh import write_mesh

    fmap = small_map.with_layer(  # type: ignore[attr-defined]
        "lay",
        small_map.elevation_surface,
        unit="m/s^2",
        description="a test layer",  # type: ignore[attr-defined]
    )
    path = write_mesh(tmp_path / "m.ply", ft.sample_grid(fmap, step_m=0.5))
    assert b"m/s^2" in path.read_bytes()[:2000]
    assert ft.read(path).xyz_m.shape[0] > 0


def test_at_cells__points_located_on_another_partition_are_refused(small_map: object) -> None:
    """Was: evaluated with the other partition's cells, up to 0.2 m off, silently."""
    from fuzzyterrain.fuzzy.sugeno import locate_cells

    surface = small_map.elevation_surface  # type: ignore[attr-defined]
    other = UnevenPartition.geometric(k=3, r=1.3, u_max_m=5.0)
    xs, ys = np.linspace(-4, 4, 9), np.linspace(0.5, 4.5, 9)
    with pytest.raises(ValueError, match=r"^loc was located on another partition \(7 x 4 MFs\)"):
        surface.at_cells(locate_cells(other, xs, ys))
    with pytest.raises(TypeError, match=r"^loc must be a CellLocation \(locate_cells\), got str"):
        surface.at_cells("abc")
    same = locate_cells(surface.partition, xs, ys)
    np.testing.assert_array_equal(surface.at_cells(same), surface(xs, ys))


@pytest.mark.parametrize("value", [None, True, 1 + 1j, "a"])
def test_partition_locate__refuses_what_is_no_coordinate(value: object) -> None:
    """Was: None located as NaN with index 0, True as 1.0, complex with a ComplexWarning."""
    axis = TriangularPartition([0.0, 1.0, 2.0])
    with pytest.raises(TypeError, match=r"^u must be real coordinates in metres, got dtype"):
        axis.locate(value)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^u must be real coordinates in metres, got dtype"):
        axis.memberships(value)  # type: ignore[arg-type]


def test_from_peaks__names_the_axis() -> None:
    """Was: "peaks_m must be strictly increasing" for either axis."""
    with pytest.raises(
        ValueError, match=r"^y_peaks_m must be strictly increasing, got \[1.0, 0.0\]"
    ):
        UnevenPartition.from_peaks([0, 1, 2], [1.0, 0.0])
    with pytest.raises(TypeError, match=r"^x_peaks_m must be real peak positions in metres"):
        UnevenPartition.from_peaks(["a", "b"], [0, 1])


@pytest.mark.parametrize("n_lines", [float("nan"), 2.5, True, "abc", 0])
def test_scan_time__n_lines_is_a_positive_integer(n_lines: object) -> None:
    """Was: NaN and inf returned as times, 2.5 and True accepted, "abc" a comparison error."""
    from fuzzyterrain.simulate.scanner import scan_time_s

    with pytest.raises((TypeError, ValueError), match=r"^n_lines must be an integer >= 1, got "):
        scan_time_s(0.278, n_lines)  # type: ignore[arg-type]
    assert scan_time_s(0.278, np.int64(10)) == scan_time_s(0.278, 10)


def test_simulation_sizes__refused_before_allocating() -> None:
    """Was: accepted, then gigabytes allocated (a MemoryError of 29 TiB for the terrain)."""
    from fuzzyterrain.simulate import TerrainConfig

    with pytest.raises(
        ValueError, match=r"^the scan would have 131,220,000,486 beams .* dpsi_deg\.$"
    ):
        ScannerConfig(dphi_deg=1e-6)
    with pytest.raises(ValueError, match=r"^the terrain grid would have 16,000,008,000,001 nodes"):
        TerrainConfig.flat(half_extent_m=1e5)
    assert ScannerConfig(dpsi_deg=0.067).n_psi * ScannerConfig().n_phi < 20_000_000


@pytest.mark.parametrize("overwrite", ["no", None, 1])
def test_write_simulation__overwrite_is_a_bool(tmp_path: Path, overwrite: object) -> None:
    """Was: truthiness: ``overwrite="no"`` replaced the files."""
    from fuzzyterrain.simulate import write_simulation

    scan, truth = simulate_scan(SimulationConfig(scanner=ScannerConfig(dpsi_deg=4.24)))
    path = write_simulation(tmp_path / "s.npz", scan, truth)[0]
    before = path.read_bytes()
    with pytest.raises(TypeError, match=r"^overwrite must be True or False, got "):
        write_simulation(path, scan, truth, overwrite=overwrite)  # type: ignore[arg-type]
    assert path.read_bytes() == before


def test_booleans__numpy_bools_are_bools() -> None:
    """Was: ``evaluate=np.True_`` refused as "must be True or False, got np.True_"."""
    scan = simulate_scan(SimulationConfig(scanner=ScannerConfig(dpsi_deg=4.24)))[0]
    assert ft.build_map(scan, evaluate=np.False_).evaluation is None  # type: ignore[arg-type]


def test_fit_ground__start_must_be_real_elevations() -> None:
    from fuzzyterrain.fuzzy.normal_equations import NormalEquations
    from fuzzyterrain.fuzzy.robust import fit_ground

    part = UnevenPartition.geometric(k=2, r=1.3, u_max_m=5.0)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-5, 5, 500), rng.uniform(0, 5, 500)
    ne = NormalEquations.from_points(part, x, y, np.zeros(500))
    with pytest.raises(TypeError, match=r"^start_m must be real elevations in metres, got dtype"):
        fit_ground(ne, start_m=np.full(part.shape, "a"))


def test_check_grid__reliability_outside_0_1_is_refused(small_map: object) -> None:
    """From the probe: ``grid.reliability * 5`` was accepted and written out."""
    from dataclasses import replace

    from fuzzyterrain.export.grid import check_grid

    grid = ft.sample_grid(small_map, step_m=0.5)  # type: ignore[arg-type]
    assert check_grid(grid) is grid
    with pytest.raises(
        ValueError, match=r"^grid\.reliability must lie in \[0, 1\]; \d+ of \d+ nodes"
    ):
        check_grid(replace(grid, reliability=grid.reliability * 5))


def test_normal_equations__nan_coordinates_are_refused_not_dropped() -> None:
    """From the probe: NaN x or y counted as outside the universe and dropped silently (while
    ``fit_elevation`` refuses them); points outside the universe are still ignored."""
    from fuzzyterrain.fuzzy.normal_equations import NormalEquations

    part = UnevenPartition.geometric(k=2, r=1.3, u_max_m=5.0)
    x, y = np.array([0.0, 1.0, 2.0, 3.0, -1.0, 100.0]), np.array([1.0, 2.0, 3.0, 4.0, 1.0, 1.0])
    assert NormalEquations.from_points(part, x, y, np.zeros(6)).n_points == 5
    with pytest.raises(ValueError, match=r"^x_m and y_m must be finite; 1 of 7 points hold NaN"):
        NormalEquations.from_points(part, np.r_[x, np.nan], np.r_[y, 1.0], np.zeros(7))
