from __future__ import annotations

import re
import warnings
from collections.abc import Callable

import numpy as np
import pytest

from fuzzyterrain.errors import FitWarning, InputWarning, ScanFormatError, TrainingError
from fuzzyterrain.export.grid import sample_grid
from fuzzyterrain.fuzzy.hybrid import fit_elevation_hybrid
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.fuzzy.training import fit_elevation
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.metrics import evaluate, evaluate_inside
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.mapping.reliability import fit_reliability
from fuzzyterrain.mapping.training_checks import elevation_limits
from fuzzyterrain.scan import RangeScan
from fuzzyterrain.scan.cloud import PointCloud


def test_build_map__flat_ground_is_recovered(make_ground_scan: Callable[..., RangeScan]) -> None:
    scan = make_ground_scan(dpsi_deg=0.5, slope=(0.02, -0.03))
    result = build_map(scan, MapConfig.paper(p=0.5))
    m = result.map
    assert result.evaluation.rmse_m < 1e-4  # noise-free plane: exact up to the ridge
    assert m.elevation(0.0, 0.0) == pytest.approx(-1.0, abs=1e-4)
    gx, gy = m.gradient(np.array([1.0, -3.0]), np.array([2.0, 6.0]))
    np.testing.assert_allclose(gx, 0.02, atol=1e-4)
    np.testing.assert_allclose(gy, -0.03, atol=1e-4)
    s = result.summary()
    assert s["rules"] == 120 and s["parameters"] == 143 and s["rule_grid"] == "15x8"
    assert s["training_points"] == m.training_points > 0
    for key in (
        "subsample_time_s",
        "train_time_s",
        "mask_time_s",
        "rmse_m",
        "raw_points_in_universe",
    ):
        assert key in s


def test_build_map__rmse_is_that_of_the_exact_residuals_on_a_noisy_slope(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    """On a sloped plane with 2 cm range noise the map's RMSE equals the RMS of the exact
    residuals (raw z minus the true plane, 10.97 mm) to 0.1 % (measured: 0.004 %), over every
    raw point in the universe.

    Fails for a constant map (88.6 mm), a map 1 mm off everywhere (0.4 % high), a mean absolute
    error instead of the root mean square, and an evaluation over the training points only.
    """
    scan = make_ground_scan(dpsi_deg=0.5, noise_m=0.02, slope=(0.02, -0.03))
    result = build_map(scan, MapConfig.paper(k=3, p=1.0))
    pts = scan.points()
    pts = pts[(np.abs(pts[:, 0]) <= 10.0) & (pts[:, 1] >= 0.0) & (pts[:, 1] <= 10.0)]
    residual = pts[:, 2] - (-1.0 + 0.02 * pts[:, 0] - 0.03 * pts[:, 1])
    assert result.evaluation.raw_points_in_universe == pts.shape[0] > result.map.training_points
    assert result.evaluation.rmse_m == pytest.approx(np.sqrt(np.mean(residual**2)), rel=1e-3)


def test_build_map__all_points_and_masked_elevation(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    scan = make_ground_scan(dpsi_deg=1.0, psi_deg=(-90.0, -20.0))
    result = build_map(scan, MapConfig.paper(p=None, k=3))
    assert result.sample.method == "all"
    m = result.map
    # psi ≥ -20° is not scanned, so far ground (y > 1/tan 20° ≈ 2.75 m ahead) has no data
    assert m.reliability(0.0, 1.0) > 0.5
    assert m.reliability(0.0, 9.5) < m.v_min
    assert np.isnan(m.masked_elevation(0.0, 9.5))
    assert np.isfinite(m.masked_elevation(0.0, 1.0))


def test_build_map__no_point_in_universe_is_a_clear_error() -> None:
    phi = np.deg2rad(np.arange(-10.0, 10.0, 1.0))
    psi = np.deg2rad(np.arange(10.0, 20.0, 1.0))  # looking up: hits a ceiling 3 m above
    rng = np.full((psi.size, phi.size), 3.0 / np.sin(np.deg2rad(15.0)), np.float32)
    scan = RangeScan(range_m=rng, phi_rad=phi, psi_rad=psi)
    with pytest.raises(
        ScanFormatError,
        match=r"<array>: the scan has no return inside the universe x in \[-5, 5\] m, y in "
        r"\[0, 5\] m; the data span x in \[-2\.01278, 1\.81325\], y in \[10\.7931, 11\.415\] m "
        r"in the map frame: use universe='auto' \(from the data\) or a universe that reaches",
    ):
        build_map(scan, MapConfig.paper(u_max_m=5.0))


def test_build_map__few_returns_in_the_universe_warn_with_the_extent_and_the_fix() -> None:
    """Was: silent (5 % of the returns mapped), and the empty universe named no option."""
    rng = np.random.default_rng(0)
    az, r = rng.uniform(-np.pi, np.pi, 20_000), rng.uniform(1.0, 60.0, 20_000)
    z = -1.0 + 0.01 * rng.standard_normal(az.size)
    cloud = PointCloud(np.c_[r * np.sin(az), r * np.cos(az), z])
    with pytest.warns(InputWarning) as rec:
        build_map(cloud, MapConfig(universe="around", u_max_m=2.0))
    assert len(rec) == 1 and rec[0].filename == __file__
    assert re.fullmatch(
        r"<array>: 415 of 7737 returns \(5\.4%\) lie in the around universe x in \[-2, 2\] m, "
        r"y in \[-2, 2\] m; the data span x in \[-59\.\d+, 59\.\d+\], y in \[-58\.\d+, "
        r"59\.\d+\], z in \[-1\.\d+, -0\.9\d+\] m in the map frame; use universe='extent' "
        r"\(the data's bounding box\) with u_max_m=None or u_max_m=50 \(80 % of the returns lie "
        r"within 29\.13 m\)\.",
        str(rec[0].message),
    )
    with pytest.raises(ScanFormatError, match=r"<array>: 0 of 7737 returns \(0\.0%\) lie in"):
        build_map(cloud, MapConfig(universe="around", u_max_m=0.5))


def test_build_map__tiny_p_without_training_points_says_raise_p(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    # the only target beam (phi = -50°, psi = -55°) hits x = -1.45 m, outside |x| <= 1 m
    scan = make_ground_scan(
        dphi_deg=1.0, dpsi_deg=1.0, phi_deg=(-60.0, -20.0), psi_deg=(-60.0, -50.0)
    )
    with pytest.raises(
        TrainingError,
        match=r"0 of the 1 sub-sampled points lie in the universe .*, which holds \d+ of the "
        r"\d+ valid returns; at least 4 training points are needed: use a larger p or all points "
        r"\(p=None\)",
    ):
        build_map(scan, MapConfig.paper(p=0.02, k=1, u_max_m=1.0))


@pytest.mark.parametrize(
    ("kw", "exc", "match"),
    [
        ({"p": 0.0}, ValueError, r"MapConfig\.p must be a finite number > 0 and <= 1, or None"),
        ({"p": 2.0}, ValueError, "p .* got 2.0"),
        ({"k": 0}, ValueError, "k must be"),
        ({"r": 0.9}, ValueError, "r "),
        ({"r": 1e45}, ValueError, r"r \(expansion ratio\) must be in \(1, 31.6228\] for k = 7"),
        ({"k": 2, "r": 1e200}, ValueError, r"must be in \(1, 1e\+09\] for k = 2 .*got 1e\+200"),
        ({"u_max_m": 1e-300}, ValueError, r"u_max_m must be .* >= 0.001 and <= 1e\+06"),
        (
            {"cell_m": 0.0},
            ValueError,
            r"MapConfig\.cell_m must be a finite number > 0, or None, got 0.0",
        ),
        ({"cell_m": 20.0}, ValueError, r"cell_m .* must be a finite number > 0 and <= 10, got 20"),
        ({"v_min": 1.5}, ValueError, r"v_min must be a finite number >= 0 and <= 1, got 1.5"),
        ({"smoothing": -1.0}, ValueError, "smoothing"),
        ({"ridge": "x"}, TypeError, r"ridge must be a finite number >= 0, got 'x' \(str\)"),
        ({"k": 50}, ValueError, "at most 2500 rules"),
    ],
)
def test_map_config__validates(kw: dict[str, object], exc: type[Exception], match: str) -> None:
    with pytest.raises(exc, match=match):
        MapConfig.paper(**kw)  # type: ignore[arg-type]


def test_evaluate__rmse_against_all_raw_points() -> None:
    part = UnevenPartition.geometric(k=3)
    h = SugenoSurface(part, np.zeros(part.shape))
    v = SugenoSurface(part, np.ones(part.shape))
    m = FuzzyElevationMap(h, v)
    pts = np.array([[0.0, 1.0, 0.3], [1.0, 2.0, -0.4], [50.0, 1.0, 100.0]])
    ev = evaluate(m, pts)
    assert ev.raw_points_in_universe == 2
    assert ev.rmse_m == pytest.approx(np.sqrt((0.09 + 0.16) / 2))
    assert ev.max_abs_error_m == pytest.approx(0.4)
    with pytest.raises(TrainingError, match="no raw point"):
        evaluate(m, pts[2:])


def test_evaluate_inside__a_given_elevation_is_used_as_h() -> None:
    """The pipeline passes ``H`` at the raw returns, evaluated once: the RMSE is that of the
    given elevations (a wrong one gives a wrong RMSE), V still the map's own."""
    part = UnevenPartition.geometric(k=3)
    h = SugenoSurface(part, np.zeros(part.shape))
    v_part = UnevenPartition.from_peaks(np.linspace(-10, 10, 9), np.linspace(0, 10, 5))
    m = FuzzyElevationMap(h, SugenoSurface(v_part, np.ones(v_part.shape)))
    pts = np.array([[0.0, 1.0, 0.3], [1.0, 2.0, -0.4]])
    own = evaluate_inside(m, pts)
    same = evaluate_inside(m, pts, elevation_m=m.elevation(pts[:, 0], pts[:, 1]))
    assert same == own
    shifted = evaluate_inside(m, pts, elevation_m=np.array([0.3, -0.4]))
    assert shifted.rmse_m == 0.0 and shifted.reliable_points == 2
    with pytest.raises(ValueError, match=r"elevation_m must have shape \(2,\), got \(3,\)"):
        evaluate_inside(m, pts, elevation_m=np.zeros(3))
    with pytest.raises(ValueError, match=r"elevation_m must be finite .*got 1 non-finite"):
        evaluate_inside(m, pts, elevation_m=np.array([0.0, np.nan]))
    listed = evaluate_inside(m, pts, elevation_m=[0.3, -0.4])  # type: ignore[arg-type]
    assert listed == shifted


@pytest.mark.parametrize(
    ("sel", "error", "match"),
    [
        ([[100.0, 100.0, 0.0]], ValueError, r"^sel must lie in the universe x in \[-10, 10\] m"),
        ([[0.0, 2.0, np.nan]], ValueError, r"^sel must be finite .* 1 of 1 rows"),
        ([[0.0, 2.0, 1e200]], ValueError, r"^sel must be finite and within ±1e\+09 m"),
        ([[0.0, 2.0, -2e9]], ValueError, r"^sel must be finite and within ±1e\+09 m; 1 of 1"),
        ([[True, True, False]], TypeError, r"^sel must be real numbers .* got dtype bool"),
        ([[0.0, 2.0]], ValueError, r"^sel must have shape \(n, 3\)"),
    ],
)
def test_evaluate_inside__refuses_points_it_cannot_score(
    sel: list[list[float]], error: type[Exception], match: str
) -> None:
    """Was: a point outside the universe or a NaN gave ``rmse_m = nan``, 1e200 gave ``inf``, a
    list an AttributeError, all silently or unclearly."""
    part = UnevenPartition.geometric(k=3)
    m = FuzzyElevationMap(
        SugenoSurface(part, np.zeros(part.shape)), SugenoSurface(part, np.ones(part.shape))
    )
    with pytest.raises(error, match=match):
        evaluate_inside(m, sel)  # type: ignore[arg-type]
    assert evaluate_inside(m, [[0.0, 2.0, 0.5]]).rmse_m == 0.5  # type: ignore[arg-type]


def test_fuzzy_elevation_map__validates() -> None:
    part = UnevenPartition.geometric(k=3)
    other = UnevenPartition.geometric(k=2, u_max_m=5.0)
    h = SugenoSurface(part, np.zeros(part.shape))
    with pytest.raises(ValueError, match="must span one universe"):
        FuzzyElevationMap(h, SugenoSurface(other, np.zeros(other.shape)))
    with pytest.raises(ValueError, match=r"reliability consequents must lie in \[0, 1\]"):
        FuzzyElevationMap(h, SugenoSurface(part, np.full(part.shape, 2.0)))
    with pytest.raises(ValueError, match="v_min"):
        FuzzyElevationMap(h, SugenoSurface(part, np.ones(part.shape)), v_min=-0.1)


def test_build_map__hybrid_training_is_fit_elevation_hybrid_on_the_training_points(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    """``train="hybrid"`` gives exactly :func:`fit_elevation_hybrid` on the training points with
    the configured epochs, and the reliability mask on its moved partition.

    Fails if the pipeline ignores ``epochs``, fits the least-squares surface instead, or fits the
    reliability on the initial peaks (the learning itself is tested in tests/fuzzy/test_hybrid.py).
    """
    scan = make_ground_scan(dpsi_deg=1.0, noise_m=0.01)
    config = MapConfig.paper(k=3, p=0.8, train="hybrid", epochs=5)
    hyb = build_map(scan, config)
    pts = hyb.sample.points_m
    train = pts[config.partition().contains(pts[:, 0], pts[:, 1])]
    direct = fit_elevation_hybrid(train, config.partition(), epochs=5)
    assert direct.history.best_epoch > 0  # the peaks moved
    part = hyb.map.partition
    np.testing.assert_array_equal(part.x.peaks_m, direct.surface.partition.x.peaks_m)
    np.testing.assert_array_equal(part.y.peaks_m, direct.surface.partition.y.peaks_m)
    np.testing.assert_array_equal(hyb.map.elevation_surface.consequents, direct.surface.consequents)
    assert hyb.map.reliability_surface.partition is part
    np.testing.assert_array_equal(
        hyb.map.reliability_surface.consequents, fit_reliability(train, part).consequents
    )
    with pytest.raises(ValueError, match=r"train must be one of \['lse', 'hybrid', 'robust'\]"):
        MapConfig.paper(train="sgd")
    with pytest.raises(ValueError, match="epochs must be an integer >= 1"):
        MapConfig.paper(epochs=0)


def test_masked_elevation__hides_values_outside_the_elevation_limits() -> None:
    part = UnevenPartition.geometric(k=3)
    a = np.zeros(part.shape)
    a[3, 2] = -50.0  # a wild consequent
    h = SugenoSurface(part, a)
    v = SugenoSurface(part, np.ones(part.shape))
    loose = FuzzyElevationMap(h, v)
    guarded = FuzzyElevationMap(h, v, elevation_limits_m=(-2.0, 2.0))
    x, y = part.x.peaks_m[3], part.y.peaks_m[2]
    assert loose.masked_elevation(x, y) == -50.0
    assert np.isnan(guarded.masked_elevation(x, y))
    assert guarded.masked_elevation(-9.0, 0.5) == 0.0
    with pytest.raises(ValueError, match="elevation_limits_m"):
        FuzzyElevationMap(h, v, elevation_limits_m=(2.0, -2.0))


def test_build_map__sets_elevation_limits_from_the_training_points(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    result = build_map(make_ground_scan(dpsi_deg=1.0, slope=(0.0, 0.05)), MapConfig.paper(k=3))
    low, high = result.map.elevation_limits_m  # type: ignore[misc]
    z = result.sample.points_m[:, 2]
    inside = result.map.partition.contains(
        result.sample.points_m[:, 0], result.sample.points_m[:, 1]
    )
    margin = max(0.1 * (z[inside].max() - z[inside].min()), 0.1)
    assert low == pytest.approx(z[inside].min() - margin)
    assert high == pytest.approx(z[inside].max() + margin)


def _coarse_cloud(scan: RangeScan, resolution_deg: float) -> PointCloud:
    """The scan as an unorganized cloud whose stated angular resolution is ``resolution_deg``."""
    res = float(np.deg2rad(resolution_deg))
    return PointCloud(scan.points(), rotation_axis=[1.0, 0.0, 0.0], resolution_rad=(res, res))


@pytest.fixture
def fan_scan(make_ground_scan: Callable[..., RangeScan]) -> RangeScan:
    """1° beams over ground 1 m below, ±60° in plane: 10219 of its 10663 returns in the universe."""
    return make_ground_scan(dphi_deg=1.0, dpsi_deg=1.0, phi_deg=(-60.0, 60.0), noise_m=0.01)


def test_build_map__fewer_than_four_training_points_is_an_error(fan_scan: RangeScan) -> None:
    with pytest.raises(
        TrainingError,
        match=r"3 of the 3 sub-sampled points lie in the universe x in \[-10, 10\] m, y in "
        r"\[0, 10\] m, which holds 10219 of the 10663 valid returns; at least 4 training points",
    ):
        build_map(_coarse_cloud(fan_scan, 40.0), MapConfig.paper(k=1, p=0.5))


def test_build_map__warns_when_sub_sampling_keeps_almost_nothing(fan_scan: RangeScan) -> None:
    with pytest.warns(FitWarning) as record:
        result = build_map(_coarse_cloud(fan_scan, 15.0), MapConfig.paper(k=1, p=0.5))
    assert [str(w.message) for w in record] == [
        "<array>: 13 of the 13 sub-sampled points lie in the universe x in [-10, 10] m, y in "
        "[0, 10] m, which holds 10219 of the 10663 valid returns: only 0.127% of the raw points "
        "there are training points, less than 0.01 x p² = 0.250%; sub-sampling kept almost none "
        "of them (gross outliers far from the scanner or a wrong angular resolution do this): "
        "check the input, or use all points (p=None)."
    ]
    assert record[0].filename == __file__  # points at the caller of build_map
    assert result.map.training_points == 13


def test_build_map__warns_when_training_points_are_fewer_than_rules(fan_scan: RangeScan) -> None:
    with pytest.warns(FitWarning) as record:
        build_map(_coarse_cloud(fan_scan, 15.0), MapConfig.paper(k=3, p=0.5))
    assert len(record) == 2
    assert str(record[1].message) == (
        "<array>: 13 training points cannot determine 28 rules (those without data take the mean "
        "elevation); use fewer rules (smaller k) or a larger p."
    )


def test_build_map__a_small_cloud_without_scanner_keeps_all_its_returns() -> None:
    """An extent universe of 5 returns far from any scanner: all 5 train (was 1, its extreme x
    and y cut by interpolated 0.5 %/99.5 % quantiles, then "at least 4 training points are
    needed: use universe='extent'", the universe it had), and the remedy offers no p, which
    such a cloud does not use."""
    rng = np.random.default_rng(1)
    xyz = np.c_[rng.uniform(0.0, 10.0, (5, 2)) + 1e5, rng.normal(0.0, 0.01, 5)]
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        result = build_map(PointCloud(xyz, origin_m=[0.0, 0.0, 0.0]), MapConfig())
    assert result.map.training_points == 5
    assert result.summary()["universe"].startswith("extent")
    x0, x1, y0, y1 = result.map.partition.bounds_m
    assert (x0, y0) == (xyz[:, 0].min(), xyz[:, 1].min())  # the extreme returns are the bounds
    assert x1 >= xyz[:, 0].max() and y1 >= xyz[:, 1].max()
    rules = [str(w.message) for w in record if "cannot determine" in str(w.message)]
    assert len(rules) == 1 and rules[0].endswith("use fewer rules (smaller k).")


def test_choose_universe__a_small_clouds_extent_holds_every_return() -> None:
    """About 0 the upper bound ``lo + (hi - lo)`` rounds 1 ulp below ``hi`` (found in review: 337
    of 2,000 random 5-point clouds in [-5, 5] lost their extreme return)."""
    from fuzzyterrain.mapping.universe import choose_universe

    rng = np.random.default_rng(7)
    for _ in range(300):
        pts = np.c_[rng.uniform(-5.0, 5.0, (5, 2)), np.zeros(5)]
        part = choose_universe(pts, [0.0, 0.0, 50.0], kind="extent").partition()
        assert part.contains(pts[:, 0], pts[:, 1]).all()


def test_build_map__wild_consequents_are_a_fit_warning(fan_scan: RangeScan) -> None:
    with pytest.warns(FitWarning, match=r"8 of 28 elevation consequents lie far outside") as rec:
        result = build_map(_coarse_cloud(fan_scan, 8.0), MapConfig.paper(k=3, p=0.5))
    assert len(rec) == 1 and rec[0].filename == __file__
    assert str(rec[0].message).endswith("consider smoothing='auto' or a weight > 0 (e.g. 0.001).")
    assert "--" not in str(rec[0].message)  # the library names no CLI flag
    assert result.wild_consequents == 8
    with pytest.warns(FitWarning, match=r"^10 of 28 elevation consequents") as rec:
        build_map(_coarse_cloud(fan_scan, 8.0), MapConfig.paper(k=3, p=0.5, smoothing=1e-9))
    assert str(rec[0].message).endswith(  # was: suggested smoothing 0.001 whatever was in use
        "the smoothing weight is already 1e-09: use fewer rules (k) or a smaller universe "
        "(u_max_m), or remove walls and ceilings above the ground (max_height_m)."
    )


def test_build_map__evaluate_false_skips_only_the_evaluation(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    scan = make_ground_scan(dpsi_deg=1.0, noise_m=0.01)
    full = build_map(scan, MapConfig.paper(k=3))
    fast = build_map(scan, MapConfig.paper(k=3), evaluate=False)
    assert full.evaluation is not None and fast.evaluation is None
    np.testing.assert_array_equal(
        fast.map.elevation_surface.consequents, full.map.elevation_surface.consequents
    )
    np.testing.assert_array_equal(
        fast.map.reliability_surface.consequents, full.map.reliability_surface.consequents
    )
    s_full, s_fast = full.summary(), fast.summary()
    assert s_fast.keys() == s_full.keys()
    evaluated = {"rmse_m", "raw_points_in_universe", "max_abs_error_m", "reliable_rmse_m"}
    for key in evaluated | {"reliable_raw_points"}:
        assert s_full[key] is not None and s_fast[key] is None
    assert s_fast["training_points"] == s_full["training_points"]
    with pytest.raises(TypeError, match="evaluate must be True or False, got 1"):
        build_map(scan, MapConfig.paper(k=3), evaluate=1)  # type: ignore[arg-type]


@pytest.mark.parametrize("train", ["lse", "hybrid"])
@pytest.mark.parametrize("dz_m", [10.0, 1000.0])
def test_build_map__z_translation_of_the_cloud_translates_every_grid_node(
    make_ground_scan: Callable[..., RangeScan], dz_m: float, train: str
) -> None:
    # rough ground seen ±50° in plane: many rules have no data
    scan = make_ground_scan(dpsi_deg=0.5, phi_deg=(-50.0, 50.0), slope=(0.05, -0.1), noise_m=0.02)
    pts = scan.points()
    shift = np.array([0.0, 0.0, dz_m])
    config = MapConfig.paper(k=3, train=train, epochs=3)
    base = build_map(PointCloud(pts, rotation_axis=[1.0, 0.0, 0.0]), config)
    moved = build_map(
        PointCloud(pts + shift, origin_m=shift, rotation_axis=[1.0, 0.0, 0.0]), config
    )
    assert moved.map.training_points == base.map.training_points
    assert moved.wild_consequents == base.wild_consequents
    np.testing.assert_allclose(
        np.subtract(moved.map.elevation_limits_m, base.map.elevation_limits_m), dz_m, atol=1e-9
    )
    g0, g1 = sample_grid(base.map), sample_grid(moved.map)
    np.testing.assert_array_equal(g1.x_m, g0.x_m)
    np.testing.assert_array_equal(g1.y_m, g0.y_m)
    np.testing.assert_allclose(g1.elevation_m - dz_m, g0.elevation_m, rtol=0, atol=1e-6)
    np.testing.assert_allclose(g1.reliability, g0.reliability, rtol=0, atol=1e-9)
    assert np.isnan(g0.masked_elevation_m).any() and not np.isnan(g0.masked_elevation_m).all()
    np.testing.assert_allclose(g1.masked_elevation_m - dz_m, g0.masked_elevation_m, atol=1e-6)
    assert moved.evaluation.rmse_m == pytest.approx(base.evaluation.rmse_m, rel=1e-6)


def _fitted_map(pts: np.ndarray, part: UnevenPartition) -> FuzzyElevationMap:
    return FuzzyElevationMap(
        fit_elevation(pts, part),
        fit_reliability(pts, part),
        elevation_limits_m=elevation_limits(pts[:, 2]),
    )


@pytest.mark.parametrize("d_m", [10.0, 1000.0])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_fitted_map__translation_translates_every_grid_node(
    make_ground_scan: Callable[..., RangeScan], d_m: float, axis: int
) -> None:
    scan = make_ground_scan(dpsi_deg=0.5, phi_deg=(-50.0, 50.0), slope=(0.05, -0.1), noise_m=0.02)
    pts = scan.points()
    part = UnevenPartition.geometric(k=3)
    shift = np.zeros(3)
    shift[axis] = d_m
    moved_part = UnevenPartition.from_peaks(part.x.peaks_m + shift[0], part.y.peaks_m + shift[1])
    g0 = sample_grid(_fitted_map(pts, part))
    g1 = sample_grid(_fitted_map(pts + shift, moved_part))
    np.testing.assert_allclose(g1.x_m - shift[0], g0.x_m, rtol=0, atol=1e-9)
    np.testing.assert_allclose(g1.y_m - shift[1], g0.y_m, rtol=0, atol=1e-9)
    np.testing.assert_allclose(g1.elevation_m - shift[2], g0.elevation_m, rtol=0, atol=1e-6)
    np.testing.assert_allclose(g1.reliability, g0.reliability, rtol=0, atol=1e-9)
    assert 0 < np.isnan(g0.masked_elevation_m).sum() < g0.masked_elevation_m.size
    np.testing.assert_allclose(
        g1.masked_elevation_m - shift[2], g0.masked_elevation_m, rtol=0, atol=1e-6
    )


def test_build_map__rules_without_data_behind_a_wall_follow_their_neighbours() -> None:
    """Was: 16 wild consequents, the wall's slope extrapolated to 16 m behind it (smoothing > 0)."""
    rng = np.random.default_rng(0)
    ground = np.c_[rng.uniform(-5, 1.9, 4000), rng.uniform(0.2, 5, 4000), np.full(4000, -1.0)]
    wall = np.c_[rng.uniform(1.9, 2.0, 2000), rng.uniform(0.2, 5, 2000), rng.uniform(-1, 1.5, 2000)]
    pts = np.r_[ground, wall]
    cfg = MapConfig.paper(train="lse", smoothing=1e-3, u_max_m=5.0, p=None)
    result = build_map(PointCloud(pts), cfg)
    part = result.map.partition
    plain = fit_elevation(pts, part, smoothing=1e-3)  # the fit without the extension
    assert result.wild_consequents == 0
    a = result.map.elevation_surface.consequents
    touched = part.x.peaks_m < 3.0  # up to the peak at 2.57 m, whose cells hold the wall
    assert plain.consequents.max() > 16.0 and a.max() == a[touched].max() < 3.8
    np.testing.assert_array_equal(a[touched], plain.consequents[touched])
    np.testing.assert_array_equal(result.map.elevation(*pts[:, :2].T), plain(*pts[:, :2].T))
