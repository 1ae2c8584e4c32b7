"""choose_universe: known answers on synthetic and simulated scans, and every real file."""

from __future__ import annotations

import math
import warnings
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.fuzzy.extension import follow_neighbours
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.selection import choose_smoothing
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.fuzzy.training import fit_elevation
from fuzzyterrain.mapping.reliability import fit_reliability
from fuzzyterrain.mapping.training_checks import wild_consequents
from fuzzyterrain.mapping.universe import (
    UniverseChoice,
    choose_universe,
    nice_value,
    universe_coverage_message,
)
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers import read_point_cloud
from fuzzyterrain.simulate import simulate_scan
from fuzzyterrain.simulate.simulate import SimulationConfig
from fuzzyterrain.subsample.cloud import spherical_subsample_cloud

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"


def _ring(n: int, radius_m: float, az_lo_deg: float, az_hi_deg: float) -> np.ndarray:
    """Ground points z = -1 at azimuths (0 = +Y, 90 = +X) and ranges up to radius_m."""
    rng = np.random.default_rng(0)
    az = np.radians(rng.uniform(az_lo_deg, az_hi_deg, n))
    r = radius_m * np.sqrt(rng.uniform(0.01, 1.0, n))
    return np.c_[r * np.sin(az), r * np.cos(az), np.full(n, -1.0)]


@pytest.mark.parametrize("scene", ["close-front", "far"])
def test_choose_universe__paper_scan_is_the_papers_box(scene: str) -> None:
    scan, _ = simulate_scan(SimulationConfig(scene=scene))
    choice = choose_universe(scan.points(), np.zeros(3))
    paper = UnevenPartition.geometric(k=7, r=1.3, u_max_m=10.0)
    assert choice.kind == "front"
    assert choice.u_max_m == 10.0
    assert choice.cell_m == 0.1
    np.testing.assert_array_equal(choice.x_peaks_m, paper.x.peaks_m)
    np.testing.assert_array_equal(choice.y_peaks_m, paper.y.peaks_m)
    assert 270 <= choice.statistics.azimuth_coverage_deg < 300  # phi in [-135, 135] deg
    assert "front" in choice.reason and "80th-percentile" in choice.reason


def test_choose_universe__full_circle_is_around_with_symmetric_peaks() -> None:
    pts = _ring(20_000, 18.0, -180.0, 180.0)  # 80th percentile of the range: 16.1 m
    choice = choose_universe(pts, np.zeros(3))
    assert choice.kind == "around"
    assert choice.u_max_m == 20.0
    np.testing.assert_array_equal(choice.x_peaks_m, choice.y_peaks_m)
    assert choice.y_peaks_m[0] == -20.0
    assert choice.cell_m == 0.2  # 40 m / 200


def test_choose_universe__around_is_centred_on_the_origin() -> None:
    origin = np.array([3.0, -2.0, 0.5])
    choice = choose_universe(_ring(5000, 4.0, -180, 180) + origin, origin)
    assert choice.kind == "around"
    assert choice.bounds_m == (-2.0, 8.0, -7.0, 3.0)


def test_choose_universe__georeferenced_and_airborne_clouds_get_their_extent() -> None:
    local = _ring(10_000, 30.0, -180.0, 180.0)
    utm = local + np.array([500_000.0, 5_000_000.0, 300.0])
    choice = choose_universe(utm, np.zeros(3))
    assert choice.kind == "extent" and "georeferenced" in choice.reason
    x0, x1, y0, y1 = choice.bounds_m
    inside = (utm[:, 0] >= x0) & (utm[:, 0] <= x1) & (utm[:, 1] >= y0) & (utm[:, 1] <= y1)
    assert inside.mean() >= 0.97  # measured: 0.980
    assert choice.x_peaks_m.size == 15  # 2k intervals along the longer side
    np.testing.assert_allclose(np.diff(choice.x_peaks_m), (x1 - x0) / 14, rtol=1e-9)
    airborne = choose_universe(local, np.array([0.0, 0.0, 500.0]))  # 30 m below 500 m
    assert airborne.kind == "extent" and "airborne" in airborne.reason


def test_choose_universe__partial_view_behind_is_extent() -> None:
    choice = choose_universe(_ring(5000, 5.0, 150.0, 210.0), np.zeros(3))
    assert choice.kind == "extent" and "away from +Y" in choice.reason


def test_choose_universe__overrides_are_used() -> None:
    pts = _ring(5000, 18.0, -180.0, 180.0)
    choice = choose_universe(pts, np.zeros(3), kind="front", u_max_m=10.0, cell_m=0.25)
    assert (choice.kind, choice.u_max_m, choice.cell_m) == ("front", 10.0, 0.25)
    assert choice.y_peaks_m[0] == 0.0 and "given" in choice.reason
    stepped = choose_universe(pts, np.zeros(3), angular_step_rad=0.01)  # x 16.1 m = 0.161 m
    assert stepped.cell_m == 0.2


@pytest.mark.parametrize(
    ("value", "up", "expected"),
    [(7.85, True, 10.0), (10.0, True, 10.0), (0.1, True, 0.1), (13.6, True, 20.0),
     (1.79, False, 1.0), (0.2, False, 0.2), (4.9, False, 2.0), (0.0123, True, 0.02)],
)  # fmt: skip
def test_nice_value__known_answers(value: float, up: bool, expected: float) -> None:
    assert math.isclose(nice_value(value, up=up), expected, rel_tol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"kind": "half"}, ValueError, r"kind must be one of \['auto', 'front', 'around'"),
        ({"k": 0}, ValueError, "k must be an integer >= 1"),
        ({"u_max_m": -1.0}, ValueError, "u_max_m must be a finite number >= 0.001"),
        ({"cell_m": 0.0}, ValueError, "cell_m must be a finite number > 0"),
        ({"angular_step_rad": "1"}, TypeError, "angular_step_rad must be a finite number"),
    ],
)
def test_choose_universe__bad_options(kwargs: dict, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        choose_universe(_ring(10, 1.0, 0, 90), np.zeros(3), **kwargs)


def test_choose_universe__bad_points_and_origin() -> None:
    with pytest.raises(ValueError, match=r"points_m must have shape \(n, 3\)"):
        choose_universe(np.zeros((4, 2)), np.zeros(3))
    with pytest.raises(ValueError, match="at least one point, got none"):
        choose_universe(np.zeros((0, 3)), np.zeros(3))
    with pytest.raises(ValueError, match=r"origin_m must be a finite \(3,\) vector, got \[0.0"):
        choose_universe(np.zeros((4, 3)), [0.0, np.nan, 0.0])


def test_universe_coverage_message__names_the_extent_and_the_fix() -> None:
    pts = _ring(1000, 100.0, -30.0, 30.0)  # ranges 10-100 m, 80 % within 89.5 m
    assert universe_coverage_message(pts, choose_universe(pts, np.zeros(3))) is None
    small = choose_universe(pts, np.zeros(3), u_max_m=5.0)
    msg = universe_coverage_message(pts, small)
    assert msg is not None
    assert msg.startswith("0 of 1000 returns (0.0%) lie in the front universe x in [-5, 5] m")
    assert "the data span x in [" in msg and "in the map frame" in msg
    assert "u_max_m=100 (80 % of the returns lie within" in msg
    # u_max_m was given: the extent universe refuses it (was: suggested alone, then refused)
    assert "universe='extent' (the data's bounding box) with u_max_m=None or " in msg
    derived = choose_universe(pts, np.zeros(3), kind="front")
    assert derived.u_max_given is False and small.u_max_given is True
    far = pts * [1.0, -1.0, 1.0]  # all behind a front box of derived size
    msg = universe_coverage_message(far, choose_universe(far, np.zeros(3), kind="front"))
    assert msg is not None and "universe='extent' (the data's bounding box) or " in msg
    with pytest.raises(TypeError, match="choice must be a UniverseChoice, got str"):
        universe_coverage_message(pts, "front")  # type: ignore[arg-type]


def test_universe_coverage_message__no_u_max_beyond_its_limit() -> None:
    """Was: ``u_max_m=1e+09`` suggested for returns 5e8 m away, which MapConfig then refused
    (``u_max_m <= 1e6``); the extent stays the fix."""
    far = _ring(1000, 5e8, -30.0, 30.0)
    msg = universe_coverage_message(far, choose_universe(far, np.zeros(3), kind="front"))
    assert msg is not None and "universe='extent'" in msg and "u_max_m=" not in msg
    near = _ring(1000, 5e5, -30.0, 30.0)  # 80 % within 4.5e5 m: 5e5 <= 1e6 is still suggested
    msg = universe_coverage_message(near, choose_universe(near, np.zeros(3), u_max_m=5.0))
    assert msg is not None and "u_max_m=500000 (80 % of the returns" in msg


def test_choose_universe__u_max_with_an_extent_universe_is_an_error() -> None:
    """Was: ignored silently (the map took the data's extent, summary.json recorded the u_max)."""
    with pytest.raises(
        ValueError,
        match=r"^u_max_m=5 is the half-width of a front or around box, "
        r"but the universe is the data's extent \(kind 'extent' was given\)",
    ):
        choose_universe(_ring(100, 5.0, -180, 180), np.zeros(3), kind="extent", u_max_m=5.0)
    utm = _ring(1000, 30.0, -180.0, 180.0) + np.array([500_000.0, 5_000_000.0, 300.0])
    with pytest.raises(ValueError, match=r"a georeferenced cloud\); use universe='around' or "):
        choose_universe(utm, np.zeros(3), u_max_m=5.0)  # auto chooses the extent
    assert choose_universe(utm, np.zeros(3), kind="around", u_max_m=5.0).u_max_m == 5.0


# ---------------------------------------------------------------- real files of other projects

_WALLS = (
    "walls in view: plain least squares ramps up rules that wall points touch (3, 4, 3, 9 wild "
    "with GCV; the defaults' robust fit has 0, 1, 0, 0: tests/test_real_data.py)"
)
REAL = [  # file, kind, zero wild consequents with GCV smoothing (plain least squares)
    ("third-party/autzen_trim.laz", "extent", True),
    ("third-party/lone-star.laz", "extent", True),
    ("third-party/pumpAVisualReferenceImage.e57", "extent", False),
    ("third-party/velodyne_251370668.pcd", "around", False),
    ("third-party/cloudini_lidar.pcd", "around", False),
    ("ouster-offroad/husky.pcd", "around", True),
    ("ouster-offroad/tradr.pcd", "around", False),
    ("ouster-offroad/tradr2024.pcd", "around", True),
    ("rotating-sick-outdoor/cloud00000.xyz", "around", True),
    ("rotating-sick-outdoor/cloud00002.ply", "around", True),
]


@cache
def _real(name: str) -> tuple[PointCloud, UniverseChoice]:
    path = DATA / name
    if not path.exists():
        pytest.skip(f"real data not present at {path}")
    with warnings.catch_warnings():  # georeferenced files: origin and feet warnings (tested below)
        warnings.simplefilter("ignore")
        cloud = read_point_cloud(path)
    return cloud, choose_universe(cloud.points(), cloud.origin_m)


@pytest.mark.parametrize(("name", "kind", "_"), REAL)
def test_choose_universe__real_files_kind_and_coverage(name: str, kind: str, _: bool) -> None:
    cloud, choice = _real(name)
    assert choice.kind == kind, choice.reason
    pts = cloud.points()
    share = float(choice.partition().contains(pts[:, 0], pts[:, 1]).mean())
    assert share >= (0.97 if kind == "extent" else 0.85)  # measured: 0.980-0.981, 0.889-0.965
    assert universe_coverage_message(pts, choice) is None


@pytest.mark.parametrize(
    ("name", "kind"),
    [
        (n, k) if clean else pytest.param(n, k, marks=pytest.mark.xfail(strict=True, reason=_WALLS))
        for n, k, clean in REAL
    ],
)
def test_choose_universe__real_files_map_without_wild_consequents(name: str, kind: str) -> None:
    cloud, choice = _real(name)
    part = choice.partition()
    if kind == "extent":  # spherical sub-sampling needs the scanner, which these files lack
        train = cloud.points()
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # sub-sampling's resolution notes
            train = spherical_subsample_cloud(cloud, 0.5).points_m
    train = train[part.contains(train[:, 0], train[:, 1])]
    fit_elevation(train, part)  # the plain LSE fit works on this partition
    smooth = choose_smoothing(NormalEquations.from_points(part, *train.T))
    a = smooth.path.consequents(smooth.smoothing).reshape(part.shape)
    touched = np.diag(NormalEquations.from_points(part, *train.T).gram).reshape(part.shape) > 0
    surface = SugenoSurface(part, follow_neighbours(part, a, touched))  # as build_map does
    assert wild_consequents(surface.consequents, train[:, 2]) == 0
    mask = fit_reliability(train, part, cell_m=choice.cell_m)
    x0, x1, y0, y1 = choice.bounds_m
    gx, gy = (g.ravel() for g in np.meshgrid(np.linspace(x0, x1, 101), np.linspace(y0, y1, 101)))
    z = surface(gx, gy)[mask(gx, gy) >= 0.1]
    lo, hi = float(train[:, 2].min()), float(train[:, 2].max())
    assert z.size >= 0.1 * gx.size  # measured: 17 %-93 % of the box reliable
    assert lo - 0.5 * (hi - lo) <= z.min() and z.max() <= hi + 0.5 * (hi - lo)
