"""The seen reliability ``V`` (issue 9 section 5): reliable where the ground was observed."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from fuzzyterrain.errors import FitWarning, MapFormatError
from fuzzyterrain.export.map_json import load_map, save_map
from fuzzyterrain.fuzzy.faces import cell_slopes
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.pipeline import MapResult, build_map, universe_points
from fuzzyterrain.mapping.reliability import (
    fit_reliability,
    fit_seen,
    ground_returns,
    occupancy_grid,
    seen_partition,
)
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.range_scan import RangeScan
from fuzzyterrain.simulate import SimulationConfig, simulate_scan
from fuzzyterrain.simulate.obstacles import Rock
from fuzzyterrain.simulate.scanner import ScannerConfig

# the paper's scanner without the beams that cannot reach the front box (psi > 0, |phi| > 90°):
# the same returns in the box, in half the time
SCANNER = ScannerConfig(psi_max_deg=0.0, phi_min_deg=-90.0, phi_max_deg=90.0)


@pytest.fixture(scope="module")
def scans() -> dict[str, RangeScan]:
    return {
        s: simulate_scan(SimulationConfig(scene=s, seed=0, scanner=SCANNER))[0]
        for s in ("none", "close-front")
    }


def _build(scan: RangeScan, config: MapConfig) -> MapResult:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        return build_map(scan, config, evaluate=False)


def _shares(scan: RangeScan, fmap: FuzzyElevationMap) -> tuple[float, float]:
    """(reliable share of nodes with a return within 0.15 m, unreliable share of nodes with none
    within 0.3 m) on the 0.1 m grid of cell centres, as tools/measure_reliability.py."""
    x0, x1, y0, y1 = fmap.partition.bounds_m
    X, Y = (
        a.ravel() for a in np.meshgrid(np.arange(x0 + 0.05, x1, 0.1), np.arange(y0 + 0.05, y1, 0.1))
    )
    raw = universe_points(scan, fmap.partition)
    dist, _ = cKDTree(raw[:, :2]).query(np.c_[X, Y], distance_upper_bound=0.3)
    v = fmap.reliability(X, Y)
    seen, empty = dist <= 0.15, ~np.isfinite(dist)
    return float(np.mean(v[seen] >= fmap.v_min)), float(np.mean(v[empty] < fmap.v_min))


# fast H (the V does not depend on it): least squares without REML; the box and cell the
# defaults choose for the whole scan
FAST = {"train": "lse", "smoothing": 0.0, "universe": "front", "u_max_m": 10.0, "cell_m": 0.1}


@pytest.mark.parametrize(("p", "want"), [(0.5, 0.95), (0.1, 0.90)])
def test_seen_v__observed_ground_is_reliable_at_any_p(
    scans: dict[str, RangeScan], p: float, want: float
) -> None:
    """Catches the paper's V as the default (79 % at p = 0.5, 11 % at p = 0.1: it measures the
    training points' density) and a seen V fitted to the sub-sample instead of all returns."""
    res = _build(scans["none"], MapConfig(p=p, **FAST))
    assert res.config.reliability == "seen"
    seen_reliable, _ = _shares(scans["none"], res.map)
    assert seen_reliable >= want  # measured: 0.990 at both p (the paper's V: 0.786, 0.111)


def test_seen_v__ground_without_returns_stays_unreliable(scans: dict[str, RangeScan]) -> None:
    """Catches a V that is 1 everywhere or too coarse to follow the gaps (e.g. the observation
    fitted on H's partition: the shadows and far gaps of 0.5–1.5 m then come out reliable)."""
    res = _build(scans["close-front"], MapConfig(p=0.5, **FAST))
    _, empty_unreliable = _shares(scans["close-front"], res.map)
    assert empty_unreliable >= 0.8  # measured: 0.980 (the paper's V: 0.916)


def test_paper_preset__keeps_the_papers_v_exactly(scans: dict[str, RangeScan]) -> None:
    """Catches a paper preset (or ``reliability="paper"``) that no longer fits the training
    points' 0.1 m occupancy on H's partition (reproduce's paper rows would change)."""
    res = _build(scans["close-front"], MapConfig.paper(p=0.5))
    assert res.config.reliability == "paper"
    part = res.map.partition
    pts = res.sample.points_m
    train = pts[part.contains(pts[:, 0], pts[:, 1])]
    old = fit_reliability(train, part, cell_m=0.1, ridge=1e-6)
    assert res.map.reliability_surface.partition is part
    np.testing.assert_array_equal(res.map.reliability_surface.consequents, old.consequents)


@pytest.mark.parametrize(
    ("value", "exc"), [("visible", ValueError), ("", ValueError), (1, TypeError), (None, TypeError)]
)
def test_map_config__refuses_bad_reliability(value: object, exc: type[Exception]) -> None:
    """Catches an unchecked option (a typo would silently select one of the models)."""
    with pytest.raises(exc, match=r"MapConfig\.reliability must be one of \['seen', 'paper'\]"):
        MapConfig(reliability=value)  # type: ignore[arg-type]


def test_fit_seen__full_cover_is_one_and_a_gap_is_zero() -> None:
    """Catches a V that is not the fit of the occupancy (e.g. unclipped overshoot above 1, or
    a gap not followed): the 1 m wide strip without returns is unreliable, the rest 1; and a
    normal-equation solve that is singular on a one-cell universe."""
    part = seen_partition(MapConfig.paper().partition(), 0.1)
    assert part.shape == (68, 34)  # peaks ≈ 0.3 m apart, within MAX_RULES
    xs, ys = np.meshgrid(np.arange(-9.95, 10, 0.1), np.arange(0.05, 10, 0.1), indexing="ij")
    pts = np.c_[xs.ravel(), ys.ravel()]
    V = fit_seen(pts, MapConfig.paper().partition())
    np.testing.assert_allclose(V.consequents, 1.0, atol=1e-9)
    gap = pts[np.abs(pts[:, 0] - 2.0) > 0.5]
    V = fit_seen(gap, MapConfig.paper().partition())
    assert V.consequents.min() >= 0 and V.consequents.max() <= 1
    assert V(2.0, 5.0) < 0.1 and V(0.0, 5.0) > 0.99 and V(4.0, 5.0) > 0.99
    tiny = UnevenPartition.from_peaks([0.0, 0.1], [0.0, 0.1])  # one cell, two peaks per axis
    np.testing.assert_allclose(fit_seen([[0.05, 0.05]], tiny).consequents, 1.0)


def test_map_json__round_trip_keeps_the_seen_v(scans: dict[str, RangeScan], tmp_path: Path) -> None:
    """Catches a map.json that drops V's own peaks (the V read back would be on H's partition,
    or refused) and a reader that accepts peaks of another universe."""
    fmap = _build(scans["close-front"], MapConfig(p=0.5, **FAST)).map
    back = load_map(save_map(tmp_path / "map.json", fmap))
    for a, b in ((fmap, back),):
        va, vb = a.reliability_surface, b.reliability_surface
        np.testing.assert_array_equal(va.partition.x.peaks_m, vb.partition.x.peaks_m)
        np.testing.assert_array_equal(va.partition.y.peaks_m, vb.partition.y.peaks_m)
        np.testing.assert_array_equal(va.consequents, vb.consequents)
    x, y = np.random.default_rng(0).uniform([-10, 0], [10, 10], (1000, 2)).T
    np.testing.assert_array_equal(back.reliability(x, y), fmap.reliability(x, y))
    data = json.loads((tmp_path / "map.json").read_text())
    data["reliability_x_peaks_m"][-1] = 11.0
    (tmp_path / "bad.json").write_text(json.dumps(data))
    with pytest.raises(MapFormatError, match="must span the universe"):
        load_map(tmp_path / "bad.json")
    del data["reliability_x_peaks_m"]
    (tmp_path / "half.json").write_text(json.dumps(data))
    with pytest.raises(MapFormatError, match="must be given together"):
        load_map(tmp_path / "half.json")


# ------------------------------------------------ V counts only the returns on the ground H

ROCK = Rock(x_m=0.0, y_m=4.0, radius_m=0.8, height_m=0.4)  # a top 0.4 m above the ground


@pytest.fixture(scope="module")
def rock_map() -> FuzzyElevationMap:
    scan = simulate_scan(SimulationConfig(scene="none", seed=0, scanner=SCANNER, obstacles=(ROCK,)))
    return _build(scan[0], MapConfig(p=0.5, **{**FAST, "train": "robust"})).map


def test_seen_v__an_obstacles_returns_do_not_make_the_ground_under_it_seen(
    rock_map: FuzzyElevationMap,
) -> None:
    """Catches V fitted to every raw return with the robust H (the returns on the rock's top
    made 83 % of the nodes under its middle reliable), while the ground returns in front of the
    rock keep the ground there reliable."""
    x, y = np.meshgrid(np.arange(-0.75, 0.8, 0.1), np.arange(3.25, 4.8, 0.1))
    under = np.hypot(x - ROCK.x_m, y - ROCK.y_m) < 0.5 * ROCK.radius_m
    assert np.count_nonzero(under) >= 30
    assert np.all(rock_map.reliability(x[under], y[under]) < rock_map.v_min)  # measured: 0
    gx, gy = np.meshgrid(np.arange(-1.95, 2, 0.1), np.arange(1.05, 3, 0.1))
    assert np.all(rock_map.reliability(gx, gy) >= rock_map.v_min)


def test_seen_v__without_a_ground_model_counts_every_return(scans: dict[str, RangeScan]) -> None:
    """Catches the least-squares H (no robust scale) filtering the returns: ``train="lse"``
    keeps the occupancy of all raw returns in the universe."""
    res = _build(scans["close-front"], MapConfig(p=0.5, **FAST))
    assert res.ground is None
    raw = universe_points(scans["close-front"], res.map.partition)
    want = fit_seen(raw, res.map.partition, cell_m=0.1)
    np.testing.assert_array_equal(res.map.reliability_surface.consequents, want.consequents)


def _flat_ground() -> tuple[UnevenPartition, SugenoSurface, NDArray[np.float64]]:
    """The paper's universe, ``H = 0`` and one return per 0.1 m cell at ``z = 0``."""
    part = MapConfig.paper().partition()
    xs, ys = np.meshgrid(np.arange(-9.95, 10, 0.1), np.arange(0.05, 10, 0.1), indexing="ij")
    pts = np.c_[xs.ravel(), ys.ravel(), np.zeros(xs.size)]
    return part, SugenoSurface(part, np.zeros(part.shape)), pts


def test_ground_returns__keeps_the_band_about_h_and_nothing_outside() -> None:
    """Known answers: within the tolerance above and below ``H`` (inclusive) is ground; higher
    (an obstacle), lower (``H`` contradicted) or outside the universe is not."""
    flat = _flat_ground()[1]
    z = [0.0, 0.04, -0.04, 0.0401, -0.0401, 2.0, -1.0]
    pts = np.c_[np.zeros(len(z)), np.full(len(z), 5.0), z]
    pts = np.r_[pts, [[0.0, -1.0, 0.0]]]
    got = ground_returns(pts, flat(pts[:, 0], pts[:, 1]), tolerance_m=0.04)
    np.testing.assert_array_equal(got, [True, True, True, False, False, False, False, False])


def test_ground_returns__returns_far_below_h_do_not_make_it_seen() -> None:
    """Catches a V that counts returns below ``H`` as support (``r <= tolerance`` only, e.g. the
    returns no higher than an obstacle height): a 1 m strip whose returns lie 1 m below ``H`` is
    unreliable, the ground beside it reliable."""
    part, flat, pts = _flat_ground()
    strip = np.abs(pts[:, 0] - 2.0) <= 0.5
    pts[strip, 2] = -1.0
    v = fit_seen(pts[ground_returns(pts, flat(pts[:, 0], pts[:, 1]), tolerance_m=0.05)], part)
    assert v(2.0, 5.0) < 0.1 and v(0.0, 5.0) > 0.99 and v(4.0, 5.0) > 0.99
    assert fit_seen(pts, part)(2.0, 5.0) > 0.99  # all returns: the strip is "seen"


@pytest.mark.parametrize(
    ("slope_deg", "seen"), [(0.0, True), (30.0, True), (39.5, True), (40.5, False)]
)
def test_fit_seen__ground_steeper_than_the_limit_is_not_seen(slope_deg: float, seen: bool) -> None:
    """A plane rising diagonally (``∂H/∂x = ∂H/∂y``) with a return in every cell: seen up to
    40°, not beyond. Catches no slope limit (tradr2024: a wall's face confirmed as ground, the
    masked map at 9.46 m), the limit taken in radians (``tan(40 rad) < 0``: nothing seen) and a
    slope from one component of the gradient (40.5° reads as 31.1°)."""
    part, _, pts = _flat_ground()
    t = np.tan(np.radians(slope_deg)) / np.sqrt(2.0)
    px, py = np.meshgrid(part.x.peaks_m, part.y.peaks_m, indexing="ij")
    plane = SugenoSurface(part, t * (px + py))  # piecewise bilinear: the plane exactly
    v = fit_seen(pts, part, ground=plane)(pts[:, 0], pts[:, 1])
    np.testing.assert_allclose(v, 1.0 if seen else 0.0, atol=1e-9)
    assert fit_seen(pts, part, ground=plane, max_slope_deg=90.0)(0.0, 5.0) > 1 - 1e-9


def test_cell_slopes__equal_the_gradient_at_the_centre_of_cells_within_one_patch() -> None:
    """Oracle: ``H`` is bilinear between peaks, so the mean of each partial derivative over a
    cell inside one patch is its value at the centre (``SugenoSurface.gradient``). Catches the
    cell sizes swapped, differences along one edge only, a transposed grid or a forward
    difference at the corner instead of the mean."""
    part = UnevenPartition.from_peaks([-10.0, -3.05, 0.0, 2.95, 10.0], [0.0, 4.05, 10.25])
    a = np.random.default_rng(1).normal(0.0, 2.0, part.shape)
    surf = SugenoSurface(part, a)
    grid = occupancy_grid(np.zeros((1, 3)), part, cell_m=0.1)
    got = cell_slopes(surf, grid.x_centres_m.size, grid.y_centres_m.size)
    cx, cy = np.meshgrid(grid.x_centres_m, grid.y_centres_m, indexing="ij")
    gx, gy = surf.gradient(cx, cy)
    half_x, half_y = 20.0 / 200 / 2, 10.25 / 102 / 2  # cells of 0.1 and 0.1005 m
    peak_x = np.abs(cx[..., None] - part.x.peaks_m).min(-1) <= half_x + 1e-9
    peak_y = np.abs(cy[..., None] - part.y.peaks_m).min(-1) <= half_y + 1e-9
    inner = ~(peak_x | peak_y)
    assert got.shape == (200, 102) and inner.mean() > 0.9
    np.testing.assert_allclose(got[inner], np.hypot(gx, gy)[inner], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(
    ("points", "elevation", "tol", "exc", "match"),
    [
        (np.zeros((2, 2)), [0.0, 0.0], 0.1, ValueError, r"points_m must have shape \(n, 3\)"),
        ([[0.0, 5.0, np.nan]], [0.0], 0.1, ValueError, "points_m must be finite"),
        (np.zeros((2, 3)), [0.0], 0.1, ValueError, r"elevation_m must have shape \(2,\).*\(1,\)"),
        (np.zeros((1, 3)), None, 0.1, TypeError, "elevation_m must be real elevations in metres"),
        (np.zeros((1, 3)), [0.0], 0.0, ValueError, "tolerance_m must be"),
        (np.zeros((1, 3)), [0.0], np.nan, ValueError, "tolerance_m must be"),
    ],
)
def test_ground_returns__rejects_bad_input(
    points: object, elevation: object, tol: float, exc: type[Exception], match: str
) -> None:
    with pytest.raises(exc, match=match):
        ground_returns(points, elevation, tolerance_m=tol)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("options", "exc", "match"),
    [
        ({"max_slope_deg": 0.0}, ValueError, "max_slope_deg must be"),
        ({"max_slope_deg": 90.5}, ValueError, "max_slope_deg must be"),
        ({"max_slope_deg": np.nan}, ValueError, "max_slope_deg must be"),
        ({"ground": "H"}, TypeError, "ground must be a SugenoSurface or None, got str"),
        ({"ground": "small"}, ValueError, r"ground must cover the universe \[-10.0, 10.0, 0.0"),
    ],
)
def test_fit_seen__rejects_a_bad_slope_limit(
    options: dict[str, object], exc: type[Exception], match: str
) -> None:
    part = _flat_ground()[0]
    if options.get("ground") == "small":
        small = UnevenPartition.from_peaks([0.0, 1.0], [0.0, 1.0])
        options = {"ground": SugenoSurface(small, np.zeros(small.shape))}
    with pytest.raises(exc, match=match):
        fit_seen(np.zeros((1, 3)), part, **options)  # type: ignore[arg-type]


def _ground_and_face(limit_deg: float) -> MapResult:
    """Ground at z = 0 for y < 6 m, then a 50° face (one return per 0.1 m cell everywhere)."""
    xs, ys = np.meshgrid(np.arange(-9.95, 10, 0.1), np.arange(0.05, 10, 0.1), indexing="ij")
    z = np.tan(np.radians(50.0)) * np.maximum(ys - 6.0, 0.0)
    cloud = PointCloud(np.c_[xs.ravel(), ys.ravel(), z.ravel()], origin_m=[0.0, 0.0, 1.0])
    config = MapConfig(
        p=None, universe="front", u_max_m=10.0, cell_m=0.1, max_ground_slope_deg=limit_deg
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        return build_map(cloud, config, evaluate=False)


def test_build_map__ground_steeper_than_the_limit_is_neither_ground_nor_seen() -> None:
    """Without the limit the robust ``H`` rests on the face (where its rules are coarse, |x| >=
    6 m; in the middle the fit already takes the face as an obstacle) and the face's returns
    make it reliable; with it, the face's points are obstacles of weight 0, ``H`` runs on at the
    ground's level and nothing there is reliable. Catches a pipeline without the refit
    (``fuzzy.faces``) or one that refits but keeps the face's weights, and a limit that drops
    gentle ground too."""
    xs, on_face = np.linspace(-8.0, 8.0, 33), np.full(33, 8.5)
    limited, unlimited = _ground_and_face(40.0), _ground_and_face(90.0)
    confirmed = unlimited.map.reliability(xs, on_face) > 0.99
    assert confirmed.sum() >= 8  # measured: 10 of 33 (|x| >= 6 m)
    assert np.all(unlimited.map.elevation(xs, on_face)[confirmed] > 2.5)  # on the face: 2.98 m
    assert np.abs(limited.map.elevation(xs, on_face)).max() < 0.05  # measured: 0.0
    assert np.all(limited.map.reliability(xs, on_face) < 1e-4)  # measured: 5e-6 at most
    for res in (limited, unlimited):  # the ground: measured 0.970 at least in both
        assert np.all(res.map.reliability(xs, np.full(33, 3.0)) > 0.95)
    face = limited.sample.points_m[:, 1] > 6.5
    assert limited.ground is not None and unlimited.ground is not None
    assert np.all(limited.ground.weights[face] == 0.0) and limited.ground.obstacle[face].all()
    assert np.mean(unlimited.ground.weights[face] > 0) > 0.3  # measured: 0.49
    assert limited.ground.excluded is not None and unlimited.ground.excluded is None
    steep = int(np.count_nonzero(limited.ground.excluded))
    assert steep > 0 and limited.summary()["steep_ground_points"] == steep
    assert unlimited.summary()["steep_ground_points"] == 0


def test_build_map__hands_h_and_the_slope_limit_to_the_seen_v(
    scans: dict[str, RangeScan], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The seen ``V``'s own slope limit (a safety net behind the refit: where the refit leaves a
    steep ``H``, its returns do not confirm it) gets the robust ``H`` and
    ``max_ground_slope_deg``; with ``train="lse"`` there is no ground model and no limit."""
    import fuzzyterrain.mapping.pipeline as pipeline

    calls: list[dict[str, object]] = []

    def spy(*args: object, **kwargs: object) -> SugenoSurface:
        calls.append(kwargs)
        return fit_seen(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(pipeline, "fit_seen", spy)
    res = _build(scans["none"], MapConfig(p=0.5, max_ground_slope_deg=33.0))
    assert calls[-1]["ground"] is not None and calls[-1]["max_slope_deg"] == 33.0
    ground = calls[-1]["ground"]
    assert isinstance(ground, SugenoSurface)
    np.testing.assert_array_equal(ground.consequents, res.map.elevation_surface.consequents)
    _build(scans["none"], MapConfig(p=0.5, **FAST))
    assert calls[-1]["ground"] is None
