"""Public functions refuse arguments of the wrong type or shape by name, with what they expected."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.fuzzy.laplacian import laplacian_gram, laplacian_matrix
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.reliability import (
    check_cell_m,
    fit_reliability,
    fit_seen,
    occupancy_grid,
    seen_partition,
)
from fuzzyterrain.scan.range_scan import RangeScan, beam_points, drop_above, points_in_box
from fuzzyterrain.subsample.spherical import angular_step_rad, spherical_targets

PTS = np.random.default_rng(0).uniform(0.0, 5.0, (50, 3))

PARTITION_CALLS: list[Callable[[object], object]] = [
    lambda u: occupancy_grid(PTS, u),  # type: ignore[arg-type]
    lambda u: fit_reliability(PTS, u),  # type: ignore[arg-type]
    lambda u: fit_seen(PTS, u),  # type: ignore[arg-type]
    lambda u: seen_partition(u, 0.1),  # type: ignore[arg-type]
    lambda u: check_cell_m(u, 0.1),  # type: ignore[arg-type]
    laplacian_matrix,  # type: ignore[list-item]
    laplacian_gram,  # type: ignore[list-item]
]
SCAN_CALLS: list[Callable[[object], object]] = [
    lambda s: drop_above(s, 1.0),  # type: ignore[arg-type]
    lambda s: points_in_box(s, (0.0, 1.0, 0.0, 1.0)),  # type: ignore[arg-type]
    lambda s: beam_points(s, np.array([0]), np.array([0])),  # type: ignore[arg-type]
    lambda s: angular_step_rad(s, 0.5),  # type: ignore[arg-type]
    lambda s: spherical_targets(s, 0.5),  # type: ignore[arg-type]
]


@pytest.mark.parametrize("call", PARTITION_CALLS)
def test_partition_arguments__refuse_other_types(call: Callable[[object], object]) -> None:
    """Was: AttributeError "'str' object has no attribute 'bounds_m'" (or ``'x'``)."""
    with pytest.raises(TypeError, match=r"^partition must be an UnevenPartition, got str\.$"):
        call("u")


@pytest.mark.parametrize("call", SCAN_CALLS)
def test_scan_arguments__refuse_other_types(call: Callable[[object], object]) -> None:
    """Was: AttributeError "'str' object has no attribute '_trig'" (or ``'phi_rad'``)."""
    with pytest.raises(TypeError, match=r"^scan must be a RangeScan, got str\.$"):
        call("s")


def _scan() -> RangeScan:
    rng = np.full((4, 5), 2.0, dtype=np.float32)
    return RangeScan(range_m=rng, phi_rad=np.linspace(-1, 1, 5), psi_rad=np.linspace(-1.2, -0.5, 4))


@pytest.mark.parametrize(
    ("bounds", "error", "match"),
    [
        (
            (-5.0, 5.0, 0.0),
            TypeError,
            r"bounds_m must be a sequence of 4 numbers \(x_min, x_max, y_min, y_max\), got \(-5.0, 5.0, 0.0\)",
        ),
        (
            None,
            TypeError,
            r"bounds_m must be a sequence of 4 numbers \(x_min, x_max, y_min, y_max\), got None",
        ),
        ("abcd", TypeError, r"bounds_m must be a sequence of 4 numbers .*, got 'abcd'"),
        ({3.0, 0.0, 1.0, 2.0}, TypeError, r"bounds_m must be a sequence of 4 numbers"),  # unordered
        ((1.0, 0.0, 0.0, 1.0), ValueError, r"bounds_m must have x_min <= x_max and y_min <= y_max"),
        ((0.0, 1.0, np.nan, 1.0), ValueError, r"bounds_m must be a finite number, got nan"),
    ],
)
def test_points_in_box__refuses_bad_bounds(bounds: object, error: type, match: str) -> None:
    """Was: "not enough values to unpack", "'NoneType' object is not iterable", or an empty
    array for reversed or NaN bounds, silently."""
    with pytest.raises(error, match=match):
        points_in_box(_scan(), bounds)  # type: ignore[arg-type]


def test_points_in_box__bounds_as_an_array_or_degenerate() -> None:
    """An array of 4 bounds is a rectangle as a tuple is (was refused); a closed degenerate
    rectangle holds the returns on it."""
    scan = _scan()
    box = (-10.0, 10.0, 0.0, 10.0)
    np.testing.assert_array_equal(points_in_box(scan, np.array(box)), points_in_box(scan, box))  # type: ignore[arg-type]
    assert points_in_box(scan, box).shape == (20, 3)
    x, y = points_in_box(scan, box)[0, :2]
    np.testing.assert_array_equal(points_in_box(scan, (x, x, y, y))[:, :2], [[x, y]])


@pytest.mark.parametrize(
    ("rows", "cols", "error", "match"),
    [
        (
            [4],
            [0],
            ValueError,
            r"rows must be in \[0, 4\) and cols in \[0, 5\) .* got rows 4\.\.\.4",
        ),
        ([-1], [0], ValueError, r"rows must be in \[0, 4\) .* got rows -1\.\.\.-1"),  # was: wrapped
        ([0.5], [0], TypeError, r"rows and cols must be integer arrays, got float64 \(1,\)"),
        ([0, 1], [0], ValueError, r"rows and cols must be 1-D arrays of one length"),
        ([[0]], [[0]], ValueError, r"rows and cols must be 1-D arrays of one length"),
    ],
)
def test_beam_points__refuses_indices_outside_the_image(
    rows: list[float], cols: list[int], error: type, match: str
) -> None:
    with pytest.raises(error, match=match):
        beam_points(_scan(), np.array(rows), np.array(cols))
    np.testing.assert_array_equal(beam_points(_scan(), [3], [4]), _scan().points()[-1:])  # type: ignore[arg-type]
    assert beam_points(_scan(), [], []).shape == (0, 3)  # type: ignore[arg-type]  # [] is float64


def _map() -> FuzzyElevationMap:
    u = UnevenPartition.geometric(k=2, u_max_m=5.0)
    return FuzzyElevationMap(
        SugenoSurface(u, np.zeros(u.shape)), SugenoSurface(u, np.ones(u.shape))
    )


_XY_CALLS: list[Callable[[object, object], object]] = [
    lambda x, y: _map().elevation(x, y),  # type: ignore[arg-type]
    lambda x, y: _map().reliability(x, y),  # type: ignore[arg-type]
    lambda x, y: _map().masked_elevation(x, y),  # type: ignore[arg-type]
    lambda x, y: _map().elevation_and_reliability(x, y),  # type: ignore[arg-type]
    lambda x, y: _map().sample(x, y),  # type: ignore[arg-type]
    lambda x, y: _map().gradient(x, y),  # type: ignore[arg-type]
    lambda x, y: _map().partition.contains(x, y),  # type: ignore[arg-type]
    lambda x, y: _map().elevation_surface(x, y),  # type: ignore[arg-type]
]


@pytest.mark.parametrize("call", _XY_CALLS)
def test_coordinates__one_shape_of_real_numbers(call: Callable[[object, object], object]) -> None:
    """Was: numpy's "shape mismatch: objects cannot be broadcast", "could not convert string to
    float", and numeric strings ("1", "2") or bools taken as coordinates silently."""
    with pytest.raises(
        ValueError,
        match=r"^x and y must have shapes that broadcast to one, got "
        r"\(3,\) and \(2,\)\.$",
    ):
        call([1.0, 2.0, 3.0], [1.0, 2.0])
    with pytest.raises(TypeError, match=r"^x must be real coordinates in metres, got dtype <U1\.$"):
        call("1", 2.0)
    with pytest.raises(
        TypeError, match=r"^y must be real coordinates in metres, got dtype bool\.$"
    ):
        call(1.0, [True])
    out = call(np.float32(1.0), np.array([[1.0], [2.0]]))  # float32, broadcasting shapes: fine
    arrays = (
        list(out.values()) if isinstance(out, dict) else out if isinstance(out, tuple) else [out]
    )
    assert [np.shape(a) for a in arrays] == [(2, 1)] * len(arrays)


def test_trusted__z_and_v_of_one_shape() -> None:
    with pytest.raises(ValueError, match=r"^z and v must have shapes .* got \(3,\) and \(2,\)"):
        _map().trusted(np.zeros(3), np.zeros(2))
    with pytest.raises(TypeError, match=r"^z must be real numbers, got dtype <U1"):
        _map().trusted("a", np.zeros(2))  # type: ignore[arg-type]
    np.testing.assert_array_equal(_map().trusted(np.zeros(2), np.array([0.0, 1.0])), [False, True])


@pytest.mark.parametrize(
    ("height", "error"),
    [
        ("abc", TypeError),
        (None, TypeError),
        (np.array([1.0, 2.0]), TypeError),
        (True, TypeError),
        (np.inf, ScanFormatError),
    ],
)
def test_range_scan__sensor_height_is_a_number_or_nan(height: object, error: type) -> None:
    """Was: numpy's "could not convert string to float", or True and inf stored silently; a
    0-d NaN array (as an .npz holds it) was refused as "must be a finite number, got nan"."""
    rng = np.full((4, 5), 2.0, dtype=np.float32)
    with pytest.raises(error, match=r"^<array>: sensor_height_m must be a finite number"):
        RangeScan(rng, np.linspace(-1, 1, 5), np.linspace(-1.2, -0.5, 4), sensor_height_m=height)  # type: ignore[arg-type]
    for unknown in (np.nan, np.float32(np.nan), np.array(np.nan)):
        scan = RangeScan(
            rng, np.linspace(-1, 1, 5), np.linspace(-1.2, -0.5, 4), sensor_height_m=unknown
        )  # type: ignore[arg-type]
        assert type(scan.sensor_height_m) is float and np.isnan(scan.sensor_height_m)
    with pytest.raises(TypeError, match=r"^source must be a str .* got NoneType\.$"):
        RangeScan(rng, np.linspace(-1, 1, 5), np.linspace(-1.2, -0.5, 4), source=None)  # type: ignore[arg-type]


def test_hybrid_helpers__name_what_is_wrong() -> None:
    """Was: project_peaks([1, .5, 0], .1) said "min_gap_m must be in (0, -0.5]" (the peaks were
    at fault), and peak_gradient("s", ...) reached str.partition ("no attribute 'contains'")."""
    from fuzzyterrain.fuzzy.hybrid import peak_gradient, project_peaks

    with pytest.raises(ValueError, match=r"^peaks_m must end above where they start"):
        project_peaks([1.0, 0.5, 0.0], 0.1)
    with pytest.raises(TypeError, match=r"^min_gap_m must be a finite number > 0, got 'a'"):
        project_peaks([0.0, 0.5, 1.0], "a")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^min_gap_m must be in \(0, 0.5\] for these 3 peaks"):
        project_peaks([0.0, 0.5, 1.0], 0.6)
    with pytest.raises(TypeError, match=r"^surface must be a SugenoSurface, got str\.$"):
        peak_gradient("s", PTS)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("weights", "match"),
    [
        (-np.ones(50), r"^weights must be finite and >= 0, got 50 of 50 values that are not\.$"),
        (np.r_[np.nan, np.ones(49)], r"^weights must be finite and >= 0, got 1 of 50 values"),
        (np.ones(3), r"^weights must be 50 values \(one per point\), got shape \(3,\)\.$"),
    ],
)
def test_search_structure__weights_messages_say_what_is_wrong(
    weights: np.ndarray, match: str
) -> None:
    """Was: "weights must be 300 finite values >= 0, got shape (300,)" for negative weights."""
    from fuzzyterrain.fuzzy.structure import search_structure

    with pytest.raises(ValueError, match=match):
        search_structure(PTS, UnevenPartition.geometric(k=2, u_max_m=5.0), weights=weights)


def test_normal_equations__weights_messages_are_those_of_the_structure_search() -> None:
    """One check (``point_weights``): was "weights must be finite and >= 0." without a count,
    and "weights must be 50 finite values >= 0, got 50 values" for a NaN in ``reweighted``."""
    from fuzzyterrain.fuzzy.normal_equations import NormalEquations

    part = UnevenPartition.geometric(k=2, u_max_m=5.0)
    x, y, z = PTS.T
    bad = np.r_[np.nan, np.ones(PTS.shape[0] - 1)]
    n = PTS.shape[0]
    with pytest.raises(ValueError, match=rf"^weights must be finite and >= 0, got 1 of {n} "):
        NormalEquations.from_points(part, x, y, z, weights=bad)
    with pytest.raises(TypeError, match=r"^weights must be real numbers, got dtype bool"):
        NormalEquations.from_points(part, x, y, z, weights=np.ones(n, dtype=bool))
    ne = NormalEquations.from_points(part, x, y, z)
    with pytest.raises(ValueError, match=rf"^weights must be finite and >= 0, got 1 of {n} "):
        ne.reweighted(bad)
    with pytest.raises(ValueError, match=rf"^weights must be {n} values \(one per point\)"):
        ne.reweighted(np.ones(3))


def test_simulation_helpers__refuse_bad_arguments_by_name() -> None:
    """Was: numpy's "SeedSequence expects int", "'<=' not supported between 'float' and 'str'",
    ufunc 'sin' TypeError, "'str' object is not callable", "cannot reshape array of size 7"."""
    from fuzzyterrain.simulate import (
        Rock,
        beam_directions,
        make_terrain,
        obstacle_to_dict,
        place_obstacle,
        scan_time_s,
        simulate_scan,
    )

    cases: list[tuple[Callable[[], object], type[Exception], str]] = [
        (lambda: make_terrain(seed="a"), TypeError, r"^seed must be an int in \[0, 2\*\*63 - 1\]"),  # type: ignore[arg-type]
        (lambda: make_terrain(seed=-1), ValueError, r"^seed must be an int in \[0, 2\*\*63 - 1\]"),
        (lambda: make_terrain("cfg"), TypeError, r"^config must be a TerrainConfig or None"),  # type: ignore[arg-type]
        (lambda: simulate_scan("cfg"), TypeError, r"^config must be a SimulationConfig or None"),  # type: ignore[arg-type]
        (lambda: scan_time_s("a"), TypeError, r"^dpsi_deg must be a finite number, got 'a'"),  # type: ignore[arg-type]
        (
            lambda: beam_directions(np.zeros((2, 2)), np.zeros(3)),
            ValueError,
            r"^phi_rad must be a 1-D array of angles \(rad\), got shape \(2, 2\)",
        ),
        (
            lambda: beam_directions(np.zeros(2), np.array([0.0, np.nan])),
            ValueError,
            r"^psi_rad must be finite, got 1 of 2 NaN or infinite\.$",
        ),
        (
            lambda: beam_directions(np.array(["a"]), np.zeros(2)),
            TypeError,
            r"^phi_rad must be real numbers \(angles, rad\), got dtype <U1",
        ),
        (
            lambda: place_obstacle(Rock(x_m=1, y_m=2), "f"),
            TypeError,
            r"^ground_z_m must be a function",
        ),  # type: ignore[arg-type]
        (
            lambda: place_obstacle(Rock(x_m=1, y_m=2), lambda x, y: np.zeros(7)),
            ValueError,
            r"^ground_z_m\(x, y\) must return one height, got float64 \(7,\)",
        ),
        (
            lambda: obstacle_to_dict("r"),
            TypeError,
            r"^obstacle must be a Person, Rock or TreeTrunk",
        ),  # type: ignore[arg-type]
    ]
    for call, error, match in cases:
        with pytest.raises(error, match=match):
            call()
    assert place_obstacle(Rock(x_m=1, y_m=2), lambda x, y: np.float32(-1.5)).base_z_m == -1.5


def test_check_grid__names_a_layer_or_step_that_is_no_number() -> None:
    """Was: ``step_m=np.float32(0.5)`` refused as "must be a finite number > 0, got 0.5",
    ``step_m=True`` taken as 1, string axes a numpy UFuncTypeError, string layers written."""
    import dataclasses

    from fuzzyterrain.export.geotiff import band_names, raster_bands
    from fuzzyterrain.export.grid import check_grid, sample_grid

    grid = sample_grid(_map(), step_m=1.0)
    check_grid(dataclasses.replace(grid, step_m=np.float32(1.0)))  # type: ignore[arg-type]
    cases: list[tuple[dict[str, object], str]] = [
        ({"step_m": True}, r"^grid.step_m must be a finite number > 0, got True \(bool\)"),
        ({"x_m": grid.x_m.astype(str)}, r"^grid.x_m must be a numpy array of real numbers, got <U"),
        ({"x_m": list(grid.x_m)}, r"^grid.x_m must be a numpy array of real numbers, got list"),
        ({"elevation_m": grid.elevation_m.astype(str)}, r"^grid.elevation_m must be a numpy array"),
    ]
    for change, match in cases:
        with pytest.raises(TypeError, match=match):
            check_grid(dataclasses.replace(grid, **change))  # type: ignore[arg-type]
    # float32 axes 1 km from the origin, 0.1 m apart: equally spaced within their own rounding
    # (6e-5 m; was refused as "must be finite and equally spaced"); a 1 mm slip is refused
    fine = sample_grid(_map(), step_m=0.1)
    far = dataclasses.replace(fine, x_m=(fine.x_m + 1000.0).astype(np.float32))
    assert not np.allclose(np.diff(far.x_m.astype(np.float64)), 0.1, rtol=1e-6, atol=0.0)
    check_grid(far)
    slipped = far.x_m.copy()
    slipped[3:] += np.float32(0.001)
    with pytest.raises(ValueError, match=r"^grid.x_m must be finite and equally spaced"):
        check_grid(dataclasses.replace(far, x_m=slipped))
    # float32 too coarse for the step (5e6 m: 0.5 m steps of rounding), constant or reversed
    utm = dataclasses.replace(fine, x_m=(fine.x_m + 5e6).astype(np.float32))
    with pytest.raises(
        ValueError, match=r"^grid.x_m \(float32\) resolves its coordinates only to 0.5 m"
    ):
        check_grid(utm)
    at_3_km = dataclasses.replace(fine, x_m=(fine.x_m + 3000.0).astype(np.float32))
    check_grid(at_3_km)  # last place 2.4e-4 m: 0.24 % of the step (was refused at 0.0014 m)
    for bad_axis in (np.full(fine.x_m.size, 1000.0, np.float32), far.x_m[::-1].copy()):
        with pytest.raises(ValueError, match=r"^grid.x_m must be finite and equally spaced"):
            check_grid(dataclasses.replace(far, x_m=bad_axis))
    ints = sample_grid(_map(), step_m=1.0)
    check_grid(dataclasses.replace(ints, x_m=ints.x_m.astype(np.int64)))  # exact integer axes
    for call in (band_names, raster_bands):
        with pytest.raises(
            TypeError, match=r"^grid must be a MapGrid \(see sample_grid\), got str"
        ):
            call("g")  # type: ignore[arg-type]


def test_small_helpers__validate_what_they_were_given() -> None:
    """Was: a step of 0.0 after update_step(increase_rate=0), StepState(-1.0) and ("a")
    accepted, choose_smoothing(refine_steps=-1) and fit_first_order_anfis(window=0) accepted,
    uneven_peaks(symmetric="no") taken as True, occupancy_grid dropping NaN points silently."""
    from fuzzyterrain.baselines.anfis_first_order import fit_first_order_anfis
    from fuzzyterrain.fuzzy.normal_equations import NormalEquations
    from fuzzyterrain.fuzzy.partition import uneven_peaks
    from fuzzyterrain.fuzzy.selection import choose_smoothing
    from fuzzyterrain.fuzzy.step_rule import StepState, step_schedule, update_step

    u = UnevenPartition.geometric(k=2, u_max_m=5.0)
    errors = [1.0, 0.9, 0.8, 0.7, 0.6]
    cases: list[tuple[Callable[[], object], type[Exception], str]] = [
        (
            lambda: update_step(errors, StepState(0.01), increase_rate=0),
            ValueError,
            r"^increase_rate",
        ),
        (lambda: update_step(errors, "s"), TypeError, r"^state must be a StepState, got str"),  # type: ignore[arg-type]
        (
            lambda: update_step([1.0, np.nan], StepState(0.01)),
            ValueError,
            r"^errors must be finite, got 1 of 2 NaN or infinite\.$",
        ),
        (
            lambda: step_schedule([1.0, np.inf, 2.0]),
            ValueError,
            r"^errors must be finite, got 1 of 3 NaN or infinite\.$",
        ),
        (lambda: StepState(-1.0), ValueError, r"^step must be a finite number > 0, got -1\.0"),
        (lambda: StepState("a"), TypeError, r"^step must be a finite number > 0, got 'a'"),  # type: ignore[arg-type]
        (lambda: StepState(0.1, last_increase=-1), ValueError, r"^last_increase must be"),
        (
            lambda: choose_smoothing(
                NormalEquations.from_points(u, PTS[:, 0], PTS[:, 1], PTS[:, 2]), refine_steps=-1
            ),
            ValueError,
            r"^refine_steps must be an integer >= 0",
        ),
        (
            lambda: fit_first_order_anfis(PTS, window=0),
            ValueError,
            r"^window must be an integer >= 1",
        ),
        (
            lambda: uneven_peaks(3, 1.3, 10.0, symmetric="no"),
            TypeError,
            r"^symmetric must be True or False",
        ),  # type: ignore[arg-type]
        (
            lambda: occupancy_grid(np.r_[PTS, [[np.nan, 1.0, 0.0]]], u),
            ValueError,
            r"^points_m must have finite x, y; 1 of 51 rows",
        ),
    ]
    for call, error, match in cases:
        with pytest.raises(error, match=match):
            call()


def test_map_queries__scalars_give_0d_arrays_and_far_points_nan_without_warnings() -> None:
    """Was: ``reliability(20.0, 10.0)`` an ``np.float64`` where ``elevation`` gives a 0-d array,
    and ``elevation(1e308, 1.0)`` a RuntimeWarning (overflow in the partition's lookup)."""
    import warnings

    u = UnevenPartition.geometric(k=7, u_max_m=10.0)  # gaps < 1 m: the lookup scales by > 2
    fmap = FuzzyElevationMap(
        SugenoSurface(u, np.zeros(u.shape)), SugenoSurface(u, np.ones(u.shape))
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for call in (fmap.elevation, fmap.reliability, fmap.masked_elevation):
            inside, outside = call(1.0, 1.0), call(20.0, 10.0)
            assert type(inside) is np.ndarray and inside.shape == ()
            assert type(outside) is np.ndarray and np.isnan(outside)
            assert np.isnan(call(1e308, 1.0)) and np.isnan(call(-1e308, 1e308))
