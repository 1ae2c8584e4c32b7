"""End-to-end acceptance on the real scans of ``../shared/data`` (skipped where absent)."""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.cli.main import main
from fuzzyterrain.errors import FitWarning
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import MapResult, build_map
from fuzzyterrain.scan import read_scan
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.pose import map_from_input, read_transform
from fuzzyterrain.scan.range_scan import RangeScan, drop_above
from fuzzyterrain.scan.read import read
from fuzzyterrain.scan.readers import read_point_cloud

CsfGround = Callable[[np.ndarray], np.ndarray]

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def _data(sub: str) -> Path:
    path = DATA / sub
    if not path.exists():
        pytest.skip(f"real data not present at {path}")
    return path


def test_husky__elevation_matches_traversed_ground_within_3cm() -> None:
    d = _data("ouster-offroad")
    tf = d / "husky.base_link_from_sensor.txt"
    cloud = read_point_cloud(d / "husky.pcd", transform=tf, frame="rep103", min_range_m=0.5)
    with pytest.warns(FitWarning, match=r"^4 of 120 elevation consequents lie far outside"):
        fmap = build_map(
            cloud, MapConfig.paper(p=0.5)
        ).map  # wild rules at the edges, hidden by the mask
    ground = np.loadtxt(d / "husky.traversed_ground_xyz_sensor.txt")
    T = map_from_input(read_transform(tf), frame="rep103")
    g = ground @ T[:3, :3].T + T[:3, 3]
    z, v = fmap.elevation_and_reliability(g[:, 0], g[:, 1])
    assert np.all(np.isfinite(z)) and np.all(v >= fmap.v_min)
    rms = float(np.sqrt(np.mean((z - g[:, 2]) ** 2)))
    assert rms < 0.03  # measured: 0.0142 m


def _floor_plane(pts: np.ndarray, band_m: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares plane through the floor points, found by refitting to points within band_m."""
    sel = pts[:, 2] < -0.3
    for _ in range(30):
        A = np.c_[pts[sel, :2], np.ones(sel.sum())]
        coef = np.linalg.lstsq(A, pts[sel, 2], rcond=None)[0]
        new = np.abs(pts[:, 2] - np.c_[pts[:, :2], np.ones(len(pts))] @ coef) < band_m
        if np.array_equal(new, sel):
            break
        sel = new
    return coef, sel


@pytest.mark.parametrize("name", ["scan000", "scan001", "scan002"])
def test_pitching_sick__mapped_floor_is_planar_within_2cm(name: str) -> None:
    scan = read_scan(_data("pitching-sick-indoor") / f"{name}.npz", max_range_m=80.0)
    with pytest.warns(FitWarning, match=r"^1[013] of 120 elevation consequents lie far outside"):
        fmap = build_map(
            drop_above(scan, -0.33), MapConfig.paper(p=0.5)
        ).map  # walls, ceiling removed
    pts = scan.points()
    pts = pts[fmap.partition.contains(pts[:, 0], pts[:, 1])]
    coef, floor = _floor_plane(pts)
    f = pts[floor]
    z, v = fmap.elevation_and_reliability(f[:, 0], f[:, 1])
    reliable = v >= fmap.v_min
    assert reliable.mean() > 0.9
    plane = np.c_[f[:, :2], np.ones(len(f))] @ coef
    rms = float(np.sqrt(np.mean((z - plane)[reliable] ** 2)))
    assert rms < 0.02  # measured: 0.0173, 0.0122, 0.0142 m
    assert -0.45 < coef[2] < -0.3  # the floor lies ≈ 0.35–0.4 m below the sensor


@pytest.mark.parametrize("name", ["cloud00000.xyz", "cloud00002.ply"])
def test_rotating_sick__maps_end_to_end(name: str, tmp_path: Path) -> None:
    src = _data("rotating-sick-outdoor") / name
    out = tmp_path / "out"
    assert (
        main(
            [
                "-q",
                "map",
                str(src),
                "--out",
                str(out),
                "--preset",
                "paper",
                "--smoothing",
                "0.001",
                "--format",
                "json,grid,ply",
            ]
        )
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["training_points"] > 1000 and summary["wild_consequents"] == 0


@pytest.mark.parametrize("robot", ["husky", "tradr", "tradr2024"])
def test_ouster__maps_end_to_end_from_the_cli(robot: str, tmp_path: Path) -> None:
    d = _data("ouster-offroad")
    out = tmp_path / robot
    args = [
        "-q",
        "map",
        str(d / f"{robot}.pcd"),
        "--transform",
        str(d / f"{robot}.base_link_from_sensor.txt"),
        "--frame",
        "rep103",
        "--min-range",
        "0.5",
        "--out",
        str(out),
        "--no-plot",
    ]
    assert main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["training_points"] > 1000


# ------------------------------------------------ every file mapped with no options at all

THIRD_PARTY = [
    "autzen_trim.laz",
    "lone-star.laz",
    "pumpAVisualReferenceImage.e57",
    "velodyne_251370668.pcd",
    "cloudini_lidar.pcd",
]


@cache
def _default_source(sub: str) -> RangeScan | PointCloud:
    """``fuzzyterrain map FILE``'s input with no options."""
    path = _data(sub)
    with warnings.catch_warnings():  # feet, far origin, large coordinates: tested elsewhere
        warnings.simplefilter("ignore")
        return read(path)


@cache
def _default_map(sub: str) -> MapResult:
    """``fuzzyterrain map FILE`` with no options: read and map with the defaults."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_map(_default_source(sub))


def _ground_z(result: MapResult) -> np.ndarray:
    """Elevations of the training points the robust fit kept as ground (weight > 0)."""
    pts = result.sample.points_m
    train = pts[result.map.partition.contains(pts[:, 0], pts[:, 1])]
    assert result.ground is not None
    return train[result.ground.weights > 0, 2]


def _masked(result: MapResult) -> np.ndarray:
    return _masked_nodes(result)[1]


def _masked_nodes(result: MapResult) -> tuple[np.ndarray, np.ndarray]:
    """``(xy, z)``: the reliable nodes of a 201 × 201 grid of the universe, ``(n, 2)`` and
    ``(n,)``, metres."""
    x0, x1, y0, y1 = result.map.partition.bounds_m
    gx, gy = np.meshgrid(np.linspace(x0, x1, 201), np.linspace(y0, y1, 201))
    z = result.map.masked_elevation(gx.ravel(), gy.ravel())
    keep = np.isfinite(z)
    return np.c_[gx.ravel(), gy.ravel()][keep], z[keep]


@pytest.mark.slow
@pytest.mark.parametrize("name", THIRD_PARTY)
def test_third_party__maps_with_no_options_without_wild_consequents(name: str) -> None:
    """Was: autzen and lone-star failed in sub-sampling; pump room 1, velodyne 12 wild, then 1
    (a rule touched only by wall points: the fit started from least squares ramped up the wall)."""
    result = _default_map(f"third-party/{name}")
    assert result.map.training_points > 5000
    assert result.wild_consequents == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", THIRD_PARTY)
def test_third_party__map_json_reads_back(name: str, tmp_path: Path) -> None:
    """Was: lone-star's map (UTM, northings 4.9e6 m) was written and refused by load_map."""
    from fuzzyterrain.export.map_json import load_map, save_map

    fmap = _default_map(f"third-party/{name}").map
    back = load_map(save_map(tmp_path / "map.json", fmap))
    np.testing.assert_array_equal(back.partition.y.peaks_m, fmap.partition.y.peaks_m)
    x0, x1, y0, y1 = fmap.partition.bounds_m
    x, y = np.linspace(x0, x1, 7), np.linspace(y0, y1, 7)
    np.testing.assert_array_equal(back.elevation(x, y), fmap.elevation(x, y))


@pytest.mark.slow
@pytest.mark.parametrize("name", THIRD_PARTY)
def test_third_party__masked_map_lies_within_the_ground_range(name: str) -> None:
    """Was: lone-star's masked map reached 6.7 m above its highest ground point (the robust fit
    started from least squares kept tree crowns in its band); measured now 0.07 m."""
    result = _default_map(f"third-party/{name}")
    z, ground = _masked(result), _ground_z(result)
    lo, hi = float(ground.min()), float(ground.max())
    margin = 0.5 * (hi - lo)
    assert z.size >= 0.2 * 201**2  # measured: 28 %-82 % of the universe reliable
    assert lo - margin <= z.min() and z.max() <= hi + margin


@pytest.mark.slow
@pytest.mark.parametrize(
    "sub",
    [
        "ouster-offroad/husky.pcd",
        "ouster-offroad/tradr.pcd",
        "ouster-offroad/tradr2024.pcd",
        "pitching-sick-indoor/scan000.npz",
        "pitching-sick-indoor/scan001.npz",
        "pitching-sick-indoor/scan002.npz",
        "rotating-sick-outdoor/cloud00000.xyz",
        "rotating-sick-outdoor/cloud00002.ply",
    ],
)
def test_shared_scans__map_with_no_options_without_wild_consequents(sub: str) -> None:
    """Was: 18, 1 and 9 wild consequents on the pitching-SICK scans (data-less rules behind
    the walls extrapolated the walls' slope), then 1 on scan000 (a rule touched only by wall
    points: the robust fit started from least squares ramped up the wall)."""
    assert _default_map(sub).wild_consequents == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["cloud00000.xyz", "cloud00002.ply"])
def test_rotating_sick__masked_map_lies_on_the_ground(name: str) -> None:
    """The data's README puts the ground at z = -1.0 m. Was, on cloud00000 (returns mostly
    crowns and facades): robust scale 4.05 m, no obstacle point, masked map -2.13 ... 9.03 m
    (H through the trees); the scale's upper bound (0.2 m) gives 6 mm and the ground."""
    result = _default_map(f"rotating-sick-outdoor/{name}")
    z = _masked(result)
    assert result.ground is not None
    assert result.ground.scale_m < 0.05  # measured: 6 mm, 5 mm
    assert result.ground.obstacle.mean() > 0.5  # measured: 74 %, 70 %
    assert z.size >= 0.1 * 201**2  # measured: 14 %, 20 %
    assert z.min() >= -1.6 and z.max() <= -0.2  # measured: -1.39 ... -0.48, -1.13 ... -0.29 m


@cache
def _base_link_cloud(robot: str) -> PointCloud:
    """An Ouster cloud in its robot's gravity-aligned base_link frame (REP-103)."""
    d = _data("ouster-offroad")
    tf = d / f"{robot}.base_link_from_sensor.txt"
    return read_point_cloud(d / f"{robot}.pcd", transform=tf, frame="rep103", min_range_m=0.5)


@cache
def _base_link_map(robot: str) -> MapResult:
    return build_map(_base_link_cloud(robot))


@pytest.mark.slow
def test_tradr2024__the_masked_map_does_not_climb_the_walls_face() -> None:
    """Catches a pipeline without the 40° limit (the masked map then reaches 9.46 m on the face of
    the wall, 4.78 m in the sensor frame), one with the limit in the seen ``V`` only (the wall's
    returns stay ground: 21 % of those above 3 m with full weight, ``H`` at 5.89 m under the
    mask) and a limit so low that it drops the ground too (30°: 20.9 % reliable, 20°: 15.8 %,
    measured with the limit in ``V``)."""
    result = _base_link_map("tradr2024")
    z = _masked(result)
    assert z.max() < 3.0  # measured: 2.52 m
    assert z.size >= 0.21 * 201**2  # measured: 22.0 %
    pts = result.sample.points_m
    train = pts[result.map.partition.contains(pts[:, 0], pts[:, 1])]
    wall = (train[:, 0] < -4) & (train[:, 1] > 2) & (train[:, 2] > 3)  # 100 training points
    assert result.ground is not None and wall.sum() >= 50
    assert result.ground.obstacle[wall].all()  # without the refit: 72 %, 21 % full weight
    assert result.map.elevation(-8.0, 5.0) < 3.5  # measured: 2.70 m (5.89 m without the refit)
    sensor_frame = _default_map("ouster-offroad/tradr2024.pcd")
    assert _masked(sensor_frame).max() < 4.0  # measured: 3.45 m
    # refits until none finds new steep points: 102 after the first, 133 after the third
    assert sensor_frame.summary()["steep_ground_points"] >= 120  # measured: 133


# ------------------------------------- the ground's range, from an independent ground filter


def _case(case: str) -> tuple[RangeScan | PointCloud, MapResult]:
    """``"robot base_link"`` (an Ouster cloud in base_link) or a file mapped with no options."""
    if case.endswith(" base_link"):
        robot = case.removesuffix(" base_link")
        return _base_link_cloud(robot), _base_link_map(robot)
    return _default_source(case), _default_map(case)


@cache
def _csf_ground_in_universe(case: str, csf: CsfGround) -> np.ndarray:
    """``(n, 3)``: the returns in the universe that ``csf`` (the fixture) classes as ground,
    metres."""
    source, result = _case(case)
    if not isinstance(source, PointCloud):  # not an AssertionError: the xfails expect one
        raise TypeError(f"{case}: expected a PointCloud, got {type(source).__name__}")
    xyz = np.asarray(source.xyz_m, dtype=np.float64).reshape(-1, 3)
    xyz = xyz[np.isfinite(xyz).all(axis=1)]
    inside = result.map.partition.contains(xyz[:, 0], xyz[:, 1])
    return xyz[csf(xyz) & inside]


def _csf_range(case: str, csf: CsfGround) -> tuple[float, float]:
    """``(lo, hi)``: the range of the returns in the universe that CSF classes as ground."""
    z = _csf_ground_in_universe(case, csf)[:, 2]
    return float(z.min()), float(z.max())


@pytest.mark.slow
def test_tradr2024__csf_ground_and_the_maps_low_end(csf_ground: CsfGround) -> None:
    """The reference of the tradr2024 check below, pinned (a change of the filter must be seen),
    and what of the range the map meets: its low end and its reliable share."""
    lo, hi = _csf_range("tradr2024 base_link", csf_ground)
    assert -1.40 < lo < -1.35 and 1.85 < hi < 1.95  # measured: -1.373, 1.896 m
    z = _masked(_base_link_map("tradr2024"))
    assert z.size >= 0.2 * 201**2  # measured: 22.0 % (24.1 % without the slope limit)
    assert lo - 0.05 <= z.min()  # measured: -1.378 m (5 mm below the lowest ground return)


class OutsideGroundRangeError(AssertionError):
    """The masked map leaves the ground's range: the one failure the strict xfails expect."""


def _outside(reason: str) -> pytest.MarkDecorator:
    return pytest.mark.xfail(strict=True, raises=OutsideGroundRangeError, reason=reason)


# measured misses of the strict xfails below: (nodes outside, worst distance outside, m)
_RANGE_MISSES = {
    "tradr2024 base_link": (105, 0.627),
    "ouster-offroad/tradr2024.pcd": (53, 1.507),
    "husky base_link": (126, 0.696),
    "ouster-offroad/husky.pcd": (1, 0.144),
    "third-party/cloudini_lidar.pcd": (35, 0.690),
    "third-party/autzen_trim.laz": (32, 0.84),
}


def _miss(
    case: str, count: int, worst_m: float, measured: dict[str, tuple[float, ...]], text: str
) -> None:
    """Raise the expected failure while the count of nodes outside stays within 1.5 times its
    measured value plus 2 and the worst distance within 0.1 m of its, else a plain
    AssertionError: a strict xfail then fails when the map gets worse, not only better."""
    known = measured.get(case)
    if known is not None and count <= 1.5 * known[0] + 2 and worst_m <= known[1] + 0.1:
        raise OutsideGroundRangeError(text)
    raise AssertionError(f"{text}; measured before: {known} (worse, or not expected)")


_GROUND_RANGE_CASES = [
    # measured: masked map vs CSF's ground in the universe, m (autzen: converted from feet)
    pytest.param("tradr base_link", id="tradr-base_link"),  # -0.272 ... 0.667 vs -0.270 ... 0.918
    pytest.param("ouster-offroad/tradr.pcd", id="tradr"),  # -2.059 ... 1.431 vs -2.106 ... 1.423
    pytest.param("rotating-sick-outdoor/cloud00000.xyz", id="cloud00000"),  # -1.39 ... -0.48
    pytest.param("rotating-sick-outdoor/cloud00002.ply", id="cloud00002"),  # -1.13 ... -0.29
    pytest.param("third-party/velodyne_251370668.pcd", id="velodyne"),  # vs -2.728 ... -0.613
    pytest.param("third-party/lone-star.laz", id="lone-star"),  # 2323.16 ... 2325.47
    pytest.param(
        "tradr2024 base_link",
        id="tradr2024-base_link",
        marks=_outside(
            "the masked map reaches 2.52 m where the highest return CSF classes as ground lies "
            "at 1.90 m (x = -8.2, y = 0.6 m): 105 of the 8,890 reliable nodes lie more than "
            "5 cm above it, all at x in [-9.1, -5.7], y in [0.4, 2.1] m, the top of a slope at "
            "the edge of the data and a bank of 29-40 deg below the wall, where H follows "
            "returns that CSF leaves out (its cloth lies 0.5-0.9 m below them at x = -9 m); "
            "was 9.46 m on the wall's face"
        ),
    ),
    pytest.param(
        "ouster-offroad/tradr2024.pcd",
        id="tradr2024",
        marks=_outside(
            "sensor frame: 3.45 m vs CSF's top 1.94 m; 53 of the 7,125 reliable nodes, at "
            "x in [-2.1, -0.9], y in [5.8, 8.6] m, where H rests on the lowest returns (2.0 m) "
            "of the wall, its foot unseen"
        ),
    ),
    pytest.param(
        "husky base_link",
        id="husky-base_link",
        marks=_outside(
            "1.37 m vs CSF's top 0.67 m: 126 of the 28,640 reliable nodes, in islands at "
            "x in [-4.9, -2.4], y in [-5.0, -1.9] m, where H rests on bushes (returns 1.05-1.45 "
            "m; CSF's ground beside them at 0.5-0.6 m), V 0.10-0.39"
        ),
    ),
    pytest.param(
        "ouster-offroad/husky.pcd",
        id="husky",
        marks=_outside(
            "one of the 29,807 reliable nodes, the universe's corner (0, 5 m): 1.00 m vs CSF's "
            "top 0.86 m (V 0.11, returns 0.77-1.07 m there, none classed ground)"
        ),
    ),
    pytest.param(
        "third-party/cloudini_lidar.pcd",
        id="cloudini",
        marks=_outside(
            "-3.02 ... 0.77 m vs CSF's -2.34 ... 0.08 m: 26 of the 16,059 reliable nodes lie "
            "below, at x in [4.2, 5.4], y in [-7.4, -6.6] m, where H follows the lowest returns "
            "(to -3.04 m) at the foot of a structure; 9 lie above, at the universe's edge "
            "(y = -20 m, V 0.10-0.17 from two returns)"
        ),
    ),
    pytest.param(
        "third-party/autzen_trim.laz",
        id="autzen",
        marks=_outside(
            "122.99 m vs CSF's lowest 123.83 m: 32 of the 22,068 reliable nodes lie below, "
            "under buildings and trees toward the universe's north edge (V 0.10-0.42)"
        ),
    ),
]


@pytest.mark.slow
@pytest.mark.parametrize("case", _GROUND_RANGE_CASES)
def test_outdoor__reliable_elevations_stay_within_the_grounds_range(
    case: str, csf_ground: CsfGround
) -> None:
    """Issue 9: trunks, crowns, walls and bushes stand in the universes of the outdoor clouds;
    the masked map must not climb them (nor sink below the ground). The ground's range is that
    of the returns in the universe which an independent ground filter of the field classes as
    ground (CSF with its R wrapper's defaults, the fixture ``csf_ground``), with 5 cm
    to spare. On tradr2024, CSF's slope post-processing puts its top at 2.54 m, but that return
    lies on a vertical face (x = 3.9, y = 7.2 m: returns from 1.4 to 6.3 m at one horizontal
    range, 7.2-8.6 m), the lowest half-metre of which the class threshold keeps: no ground's
    range. Catches a masked map through the crowns (cloud00000: was -2.13 ... 9.03 m), up the
    walls (velodyne: was up to 2.74 m; tradr2024: 9.46 m) or the trees (lone-star: 2335.68 m).
    """
    lo, hi = _csf_range(case, csf_ground)
    z = _masked(_case(case)[1])
    if not (lo - 0.05 <= z.min() and z.max() <= hi + 0.05):
        below, above = int(np.sum(z < lo - 0.05)), int(np.sum(z > hi + 0.05))
        worst = max(lo - z.min(), z.max() - hi)
        text = (
            f"masked map {z.min():.3f} ... {z.max():.3f} vs CSF's ground {lo:.3f} ... {hi:.3f}: "
            f"{below} nodes below, {above} above, of {z.size} reliable"
        )
        _miss(case, below + above, worst, _RANGE_MISSES, text)


_LOCAL_RADIUS_M = 2.0
_LOCAL_TOLERANCE_M = 0.1


def _off_local_ground(case: str, csf: CsfGround) -> tuple[np.ndarray, np.ndarray, int]:
    """``(xy, off_m, unchecked)``: how far each reliable node of the case's map lies outside the
    range of CSF's ground returns within ``_LOCAL_RADIUS_M`` of it (0 inside that range), and
    how many nodes have no such return (those only the global range above checks)."""
    xy, z = _masked_nodes(_case(case)[1])
    return xy, *_off_local(_csf_ground_in_universe(case, csf), xy, z)


def _off_local(ground: np.ndarray, xy: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, int]:
    """``(off_m, unchecked)`` of :func:`_off_local_ground` for nodes ``xy`` ``(n, 2)`` at
    elevations ``z`` ``(n,)`` against ``ground`` ``(m, 3)``. In blocks of nodes: the index lists
    of all nodes at once peaked at 10.4 GB on ``tradr.pcd`` (217 million indices for its 22,633
    nodes), in blocks of 1,000 at 1.6 GB (peak ``ru_maxrss`` of the process)."""
    from scipy.spatial import cKDTree

    tree = cKDTree(ground[:, :2])
    off = np.zeros(z.size)
    unchecked = 0
    for start in range(0, z.size, 1000):
        block = tree.query_ball_point(xy[start : start + 1000], _LOCAL_RADIUS_M)
        for i, idx in enumerate(block, start):
            if not idx:
                unchecked += 1
                continue
            g = ground[idx, 2]
            off[i] = max(g.min() - z[i], z[i] - g.max(), 0.0)
    return off, unchecked


# measured: (nodes > 10 cm outside CSF's ground within 2 m, worst m, nodes without such ground)
_LOCAL_MISSES = {
    "ouster-offroad/tradr.pcd": (1, 0.148, 0),  # at x = -4.2, y = -1.2 m
    "third-party/lone-star.laz": (2, 0.119, 0),  # one spot
    "tradr2024 base_link": (90, 0.627, 0),  # x -9.1 ... 0.2, y -3.1 ... 2.1 m
    "ouster-offroad/tradr2024.pcd": (303, 1.322, 856),  # the wall
    "husky base_link": (104, 0.706, 0),  # the bush islands
    "ouster-offroad/husky.pcd": (3, 0.239, 0),  # the universe's corner (0, 5 m)
    "third-party/cloudini_lidar.pcd": (102, 0.818, 41),
    # under buildings and trees; rules 24.4 m apart, relief the map's resolution cannot follow
    "third-party/autzen_trim.laz": (2574, 2.124, 1062),
}


def _local_reason(case: str) -> str:
    off, worst, unchecked = _LOCAL_MISSES[case]
    return (
        f"{off} reliable nodes more than 10 cm outside CSF's ground within 2 m (worst "
        f"{worst:.3f} m; {unchecked} nodes without CSF ground within 2 m)"
    )


_LOCAL_GROUND_CASES = [
    pytest.param(
        p.values[0],
        id=p.id,
        marks=[_outside(_local_reason(p.values[0]))] if p.values[0] in _LOCAL_MISSES else [],
    )
    for p in _GROUND_RANGE_CASES
]


@pytest.mark.slow
@pytest.mark.parametrize("case", _LOCAL_GROUND_CASES)
def test_outdoor__reliable_elevations_follow_the_local_ground(
    case: str, csf_ground: CsfGround
) -> None:
    """The ground's range above is global: on cloud00000 CSF's ground reaches 0.79 m and the
    masked map only -0.48 m, so a map 1.2 m up a crown there would pass it. Here each reliable
    node must lie within the range of CSF's ground returns within 2 m of it, with 10 cm to spare
    (more than twice the largest robust ground scale of these clouds, 4.46 cm on autzen); a node
    with no CSF ground return within 2 m is left to the global check, and their number may not
    grow (2 at most where none was measured)."""
    xy, off, unchecked = _off_local_ground(case, csf_ground)
    bad = off > _LOCAL_TOLERANCE_M
    measured = _LOCAL_MISSES.get(case, (0, 0.0, 0))
    assert unchecked <= 1.5 * measured[2] + 2, f"{unchecked} nodes unchecked, was {measured[2]}"
    if bad.any():
        (x0, y0), (x1, y1) = xy[bad].min(axis=0), xy[bad].max(axis=0)
        text = (
            f"{int(bad.sum())} of {off.size} reliable nodes lie more than "
            f"{_LOCAL_TOLERANCE_M:g} m outside CSF's ground within {_LOCAL_RADIUS_M:g} m "
            f"(worst {off.max():.3f} m; x {x0:.1f} ... {x1:.1f}, y {y0:.1f} ... {y1:.1f} m; "
            f"{unchecked} nodes without CSF ground nearby)"
        )
        _miss(case, int(bad.sum()), float(off.max()), _LOCAL_MISSES, text)


def test_miss__a_strict_xfail_fails_when_the_map_gets_worse() -> None:
    """The guard of the xfails above: the expected failure within the measured figures, a plain
    AssertionError (which the xfails do not expect) beyond them or for an unlisted case."""
    measured = {"c": (100, 0.5)}
    with pytest.raises(OutsideGroundRangeError):
        _miss("c", 152, 0.6, measured, "t")  # 1.5 x 100 + 2, 0.5 + 0.1
    for count, worst in [(153, 0.5), (10, 0.61)]:
        with pytest.raises(AssertionError) as info:
            _miss("c", count, worst, measured, "t")
        assert type(info.value) is AssertionError
    with pytest.raises(AssertionError) as info:
        _miss("other", 1, 0.0, measured, "t")
    assert type(info.value) is AssertionError
