from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np
import pytest

from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan import RangeScan, beam_points
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.simulate import SimulationConfig, simulate_scan
from fuzzyterrain.simulate.scanner import ScannerConfig
from fuzzyterrain.subsample.cloud import spherical_subsample_cloud
from fuzzyterrain.subsample.resolution import estimate_resolution_rad
from fuzzyterrain.subsample.spherical import spherical_subsample

SCENES = ("none", "far", "close-side", "close-front")


def _as_cloud(scan: RangeScan) -> PointCloud:
    """A range image written as an organized cloud: every beam, NaN for no return, axis X."""
    rows, cols = np.divmod(np.arange(scan.range_m.size), scan.shape[1])
    return PointCloud(beam_points(scan, rows, cols), grid_shape=scan.shape, rotation_axis=(1, 0, 0))


def _fibonacci_sphere(n: int, radius_m: float = 5.0) -> np.ndarray:
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    lon = math.pi * (1.0 + 5**0.5) * k
    r = np.sqrt(1.0 - z**2)
    return radius_m * np.stack([r * np.cos(lon), r * np.sin(lon), z], axis=1)


def _simulated(scene: str, dpsi_deg: float) -> RangeScan:
    return simulate_scan(SimulationConfig(scene=scene, scanner=ScannerConfig(dpsi_deg=dpsi_deg)))[0]


def _masked_rms_m(scan: RangeScan, cloud: PointCloud, p: float) -> tuple[float, float]:
    """RMS difference of the two masked maps where both are reliable, and that area's share."""
    a = build_map(scan, MapConfig.paper(p=p)).map
    b = build_map(cloud, MapConfig.paper(p=p)).map
    x, y = np.meshgrid(np.linspace(-9.95, 9.95, 200), np.linspace(0.05, 9.95, 100))
    za, zb = a.masked_elevation(x, y), b.masked_elevation(x, y)
    both = np.isfinite(za) & np.isfinite(zb)
    assert both.any()
    assert np.mean(np.isfinite(za) != np.isfinite(zb)) < 0.005  # the masks agree
    return math.sqrt(float(np.mean((za - zb)[both] ** 2))), float(both.mean())


def _check_equivalence(scan: RangeScan) -> None:
    """Issue 5: counts within 2 % and masked maps within 1 mm RMS, p = 1, 0.5, 0.1."""
    cloud = _as_cloud(scan)
    for p in (1.0, 0.5, 0.1):
        image = spherical_subsample(scan, p)
        sample = spherical_subsample_cloud(cloud, p)
        assert sample.n_points == pytest.approx(image.n_points, rel=0.02), p
        assert sample.source_shape == scan.shape  # flat indices into the same range image
        common = np.intersect1d(sample.index, image.index).size
        assert common >= 0.99 * image.n_points, p  # the same beams, not just as many
        rms_m, _ = _masked_rms_m(scan, cloud, p)
        assert rms_m <= 1e-3, p


@pytest.mark.filterwarnings("ignore::fuzzyterrain.errors.FitWarning")  # wild rules of both maps
@pytest.mark.parametrize("scene", SCENES)
def test_cloud_method__simulated_scene_gives_the_range_image_map(scene: str) -> None:
    # 151 pitch lines 0.9° apart: no target midway between two lines (an exact tie, which the
    # range-image method resolves by floating-point rounding)
    _check_equivalence(_simulated(scene, 0.9))


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::fuzzyterrain.errors.FitWarning")  # wild rules of both maps
@pytest.mark.parametrize("scene", SCENES)
def test_cloud_method__full_resolution_scene_gives_the_range_image_map(scene: str) -> None:
    _check_equivalence(_simulated(scene, 0.278))  # 486 x 1081 beams


def test_cloud_method__same_beams_as_the_range_image_around_holes() -> None:
    """A target whose nearest beam has no return gives no point, in the cloud method too."""
    phi = np.deg2rad(np.arange(-540, 541) * 0.25)  # ±135°: beams behind the pole
    psi = np.deg2rad(-90.0 + np.arange(121) * 1.1)
    rng = np.random.default_rng(7)
    ranges = rng.uniform(2.0, 20.0, (psi.size, phi.size)).astype(np.float32)
    ranges[rng.random(ranges.shape) < 0.2] = np.nan  # scattered no-returns
    ranges[:, :3] = ranges[-2:, :] = ranges[40:50, 500:600] = np.nan  # edges and a shadow
    scan = RangeScan(range_m=ranges, phi_rad=phi, psi_rad=psi)
    for p in (1.0, 0.7, 0.5, 0.2):
        np.testing.assert_array_equal(
            spherical_subsample_cloud(_as_cloud(scan), p).index,
            np.sort(spherical_subsample(scan, p).index),
        )


def test_cloud_method__a_rigid_motion_of_a_pitching_scan_keeps_the_beams() -> None:
    scan = _simulated("close-front", 1.2)
    cloud = _as_cloud(scan)
    angle = 0.6
    c, s = math.cos(angle), math.sin(angle)
    tf = np.array([[c, 0, s, 1.0], [0, 1, 0, -2.0], [-s, 0, c, 0.5], [0, 0, 0, 1]])
    moved = cloud.transformed(tf)
    assert not np.allclose(moved.rotation_axis, [1.0, 0.0, 0.0])
    for p in (1.0, 0.5):
        a = spherical_subsample_cloud(cloud, p).index
        b = spherical_subsample_cloud(moved, p).index
        assert np.intersect1d(a, b).size >= 0.999 * a.size


def test_cloud_method__count_is_the_solid_angle_over_the_cell_area(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    """Analytic count: Σ over returns of the beam's solid angle, divided by Δθs²."""
    scan = make_ground_scan(dpsi_deg=0.5)
    dphi, dpsi = np.deg2rad(0.25), np.deg2rad(0.5)
    returns = ~np.isnan(scan.range_m)
    solid_angle = float(np.sum(np.abs(np.cos(scan.phi_rad))[None, :] * returns)) * dphi * dpsi
    for p in (1.0, 0.5):
        cells = solid_angle / (dpsi / p) ** 2
        assert spherical_subsample_cloud(_as_cloud(scan), p).n_points == pytest.approx(
            cells, rel=0.03
        )


def test_resolution__inferred_from_rows_and_columns(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    scan = make_ground_scan(dpsi_deg=0.5)
    np.testing.assert_allclose(np.rad2deg(estimate_resolution_rad(_as_cloud(scan))), [0.25, 0.5])


def test_resolution__staggered_rows_of_a_spinning_lidar() -> None:
    """Beams 1° apart in elevation, 0.5° in azimuth, each beam offset by up to ±3° in azimuth."""
    elev = np.deg2rad(np.arange(-15.0, 15.0, 1.0))
    offset = np.deg2rad(np.tile([-3.0, -1.0, 1.0, 3.0], elev.size // 4 + 1)[: elev.size])
    az = np.deg2rad(np.arange(0.0, 360.0, 0.5))[None, :] + offset[:, None]
    el = np.broadcast_to(elev[:, None], az.shape)
    xyz = 10.0 * np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1)
    cloud = PointCloud(xyz.reshape(-1, 3), grid_shape=az.shape)
    np.testing.assert_allclose(np.rad2deg(estimate_resolution_rad(cloud)), [1.0, 0.5], rtol=1e-6)


def test_resolution__unorganized_is_the_equivalent_square_spacing() -> None:
    step = np.deg2rad(0.5)
    el, az = np.meshgrid(np.arange(-40, 40) * step, np.arange(-120, 120) * step, indexing="ij")
    xyz = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1)
    spacing = estimate_resolution_rad(PointCloud(xyz.reshape(-1, 3)))
    assert spacing[0] == spacing[1] == pytest.approx(step, rel=0.1)
    with pytest.raises(
        ValueError, match=r"from 10 points .* give the resolution \(resolution_rad\)"
    ):
        estimate_resolution_rad(PointCloud(xyz.reshape(-1, 3)[:10], source="few"))


def test_full_sphere__equal_area_cells() -> None:
    cloud = PointCloud(_fibonacci_sphere(200_000), origin_m=(0.0, 0.0, 0.0))
    delta = np.deg2rad(2.0)
    sample = spherical_subsample_cloud(cloud, 1.0, resolution_rad=(delta, delta))
    assert sample.n_points == pytest.approx(4 * math.pi / delta**2, rel=0.01)
    z = sample.points_m[:, 2] / 5.0  # sin(latitude): uniform on a sphere of equal-area cells
    hist, _ = np.histogram(z, bins=4, range=(-1.0, 1.0))
    np.testing.assert_allclose(hist / hist.mean(), 1.0, atol=0.03)


def test_range_independent_and_deterministic() -> None:
    rng = np.random.default_rng(3)
    xyz = _fibonacci_sphere(20_000)
    scaled = xyz * rng.uniform(0.5, 40.0, size=(xyz.shape[0], 1))
    res = (np.deg2rad(1.5),) * 2
    a = spherical_subsample_cloud(PointCloud(xyz), 0.5, resolution_rad=res)
    b = spherical_subsample_cloud(PointCloud(scaled), 0.5, resolution_rad=res)
    np.testing.assert_array_equal(a.index, b.index)
    np.testing.assert_array_equal(a.index, np.unique(a.index))  # sorted, distinct
    c = spherical_subsample_cloud(PointCloud(scaled), 0.5, resolution_rad=res)
    np.testing.assert_array_equal(b.index, c.index)


def test_only_directions_from_the_origin_matter() -> None:
    xyz = _fibonacci_sphere(20_000)
    shift = np.array([100.0, -50.0, 3.0])
    res = (np.deg2rad(1.5),) * 2
    a = spherical_subsample_cloud(PointCloud(xyz), 0.5, resolution_rad=res)
    b = spherical_subsample_cloud(PointCloud(xyz + shift, origin_m=shift), 0.5, resolution_rad=res)
    assert len(np.intersect1d(a.index, b.index)) >= 0.99 * a.n_points


def test_rotating_everything_keeps_the_count() -> None:
    xyz = _fibonacci_sphere(50_000)
    angle = 0.7
    rot = np.array(
        [[1, 0, 0], [0, math.cos(angle), -math.sin(angle)], [0, math.sin(angle), math.cos(angle)]]
    )
    res = (np.deg2rad(2.0),) * 2
    a = spherical_subsample_cloud(PointCloud(xyz, rotation_axis=(0, 0, 1)), 1.0, resolution_rad=res)
    b = spherical_subsample_cloud(
        PointCloud(xyz @ rot.T, rotation_axis=rot @ [0, 0, 1]), 1.0, resolution_rad=res
    )
    assert b.n_points == pytest.approx(a.n_points, rel=0.02)


def test_points_at_the_poles_and_at_the_origin() -> None:
    xyz = np.array([[0, 0, 1.0], [0, 0, 2.0], [0, 0, -1.0], [0, 0, 0], [1.0, 0, 0]])
    sample = spherical_subsample_cloud(PointCloud(xyz), 0.5, resolution_rad=(0.1, 0.1))
    np.testing.assert_array_equal(sample.index, [0, 2, 4])  # one per pole; the origin has no ray


def test_very_fine_cells_fall_back_to_sparse_ids() -> None:
    xyz = _fibonacci_sphere(1000)
    sample = spherical_subsample_cloud(PointCloud(xyz), 1.0, resolution_rad=(1e-5, 1e-5))
    assert sample.n_points == 1000


@pytest.mark.parametrize("p", [0.0, 1.5, -0.5, math.nan])
def test_p_must_be_in_0_1(p: float) -> None:
    with pytest.raises(ValueError, match=r"p \(equalisation factor\) must be a finite number > 0"):
        spherical_subsample_cloud(PointCloud([[1.0, 0, 0]]), p)


@pytest.mark.parametrize("p", ["0.5", True, None])
def test_p_must_be_a_number(p: object) -> None:
    with pytest.raises(TypeError, match=r"p \(equalisation factor\) must be a finite number"):
        spherical_subsample_cloud(PointCloud([[1.0, 0, 0]]), p)  # type: ignore[arg-type]
    assert (
        spherical_subsample_cloud(
            PointCloud([[1.0, 0, 0]]), np.float32(0.5), resolution_rad=(0.1, 0.1)
        ).n_points
        == 1
    )


def test_resolution__an_array_is_accepted() -> None:
    xyz = _fibonacci_sphere(5000)
    as_tuple = spherical_subsample_cloud(PointCloud(xyz), 0.5, resolution_rad=(0.05, 0.05))
    as_array = spherical_subsample_cloud(
        PointCloud(xyz), 0.5, resolution_rad=np.array([0.05, 0.05])
    )
    np.testing.assert_array_equal(as_array.index, as_tuple.index)
    one = PointCloud(xyz, resolution_rad=np.array([0.05, 0.05]))  # stored on the cloud
    np.testing.assert_array_equal(spherical_subsample_cloud(one, 0.5).index, as_tuple.index)


@pytest.mark.parametrize(
    ("resolution", "exc", "match"),
    [
        ((0.1, 0.0), ValueError, r"resolution_rad\[1\] must be a finite number > 0 and <= 3.14159"),
        ((0.1, -0.2), ValueError, r"resolution_rad\[1\] must be a finite number > 0"),
        (np.array([0.1, np.nan]), ValueError, r"resolution_rad\[1\] must be a finite number"),
        ((0.1, math.inf), ValueError, r"resolution_rad\[1\] must be a finite number"),
        ((0.1, 4.0), ValueError, r"resolution_rad\[1\] must be .* <= 3.14159, got 4.0"),
        ((0.1, 0.1, 0.1), ValueError, r"resolution_rad must be a tuple of 2"),
        (np.full((2, 1), 0.1), TypeError, r"resolution_rad must be a tuple of 2"),
        (0.1, TypeError, r"resolution_rad must be a tuple of 2"),
        (("a", "b"), TypeError, r"resolution_rad\[0\] must be a finite number"),
    ],
)
def test_resolution_must_be_two_angles_up_to_pi(
    resolution: object, exc: type[Exception], match: str
) -> None:
    # one validator with PointCloud's bounds: more than pi was once accepted here
    with pytest.raises(exc, match=match):
        spherical_subsample_cloud(PointCloud([[1.0, 0, 0]]), 0.5, resolution_rad=resolution)  # type: ignore[arg-type]


def test_points_only_at_the_origin_give_an_empty_sample() -> None:
    sample = spherical_subsample_cloud(PointCloud([[0.0, 0, 0]]), 0.5, resolution_rad=(0.1, 0.1))
    assert sample.n_points == 0 and sample.source_shape == (1,)


def test_cloud_must_be_a_point_cloud() -> None:
    with pytest.raises(TypeError, match="cloud must be a PointCloud, got ndarray"):
        spherical_subsample_cloud(np.zeros((3, 3)), 0.5)  # type: ignore[arg-type]


@functools.cache
def _scene_returns() -> np.ndarray:
    scan = _simulated("close-front", 0.9)
    rows, cols = np.divmod(np.arange(scan.range_m.size), scan.shape[1])
    xyz = beam_points(scan, rows, cols)
    return xyz[np.isfinite(xyz[:, 0])]


def _unorganized_scene(n: int = 15_000) -> np.ndarray:
    """Distinct returns of the close-front scene, a random subset in random order."""
    xyz = _scene_returns()
    return xyz[np.random.default_rng(5).choice(xyz.shape[0], n, replace=False)]


def _copies(xyz: np.ndarray, how: str) -> np.ndarray:
    if how == "tiled":  # the whole cloud written three times
        return np.tile(xyz, (3, 1))
    if how == "repeated":  # every point written three times in a row
        return np.repeat(xyz, 3, axis=0)
    return np.tile(xyz, (3, 1))[np.random.default_rng(9).permutation(3 * xyz.shape[0])]


@pytest.mark.parametrize("how", ["tiled", "repeated", "permuted"])
@pytest.mark.parametrize("p", [1.0, 0.5])
def test_repeated_points__same_resolution_and_same_coordinates(how: str, p: float) -> None:
    """Was: the k-NN resolution counted the copies (a finer Δθs, about twice the points)."""
    xyz = _unorganized_scene()
    once = PointCloud(xyz, rotation_axis=(1, 0, 0))
    thrice = PointCloud(_copies(xyz, how), rotation_axis=(1, 0, 0))
    assert estimate_resolution_rad(thrice) == estimate_resolution_rad(once)
    a, b = spherical_subsample_cloud(once, p), spherical_subsample_cloud(thrice, p)
    assert b.n_points == a.n_points
    np.testing.assert_array_equal(np.unique(b.points_m, axis=0), np.unique(a.points_m, axis=0))
    np.testing.assert_array_equal(b.index, np.unique(b.index))  # sorted, distinct
    if how != "permuted":  # the first copy of each point, in the original order
        np.testing.assert_array_equal(b.points_m, a.points_m)


def test_repeated_points__negative_zero_equals_zero() -> None:
    xyz = _unorganized_scene(2000)
    xyz[:, 0] = np.where(np.abs(xyz[:, 0]) < 1.0, 0.0, xyz[:, 0])  # many exact zeros
    flipped = np.array(xyz)
    flipped[flipped == 0.0] = -0.0
    both = PointCloud(np.concatenate([xyz, flipped]), rotation_axis=(1, 0, 0))
    once = PointCloud(xyz, rotation_axis=(1, 0, 0))
    np.testing.assert_array_equal(
        spherical_subsample_cloud(both, 0.5).index, spherical_subsample_cloud(once, 0.5).index
    )


@pytest.mark.filterwarnings("ignore::fuzzyterrain.errors.FitWarning")  # one wild rule, both maps
@pytest.mark.parametrize("how", ["tiled", "repeated"])
def test_build_map__repeated_points_give_the_same_map(how: str) -> None:
    xyz = _unorganized_scene()
    a = build_map(PointCloud(xyz, rotation_axis=(1, 0, 0)))
    b = build_map(PointCloud(_copies(xyz, how), rotation_axis=(1, 0, 0)))
    assert b.map.training_points == a.map.training_points
    for surface in ("elevation_surface", "reliability_surface"):
        np.testing.assert_array_equal(
            getattr(b.map, surface).consequents, getattr(a.map, surface).consequents
        )
    assert b.evaluation.rmse_m == pytest.approx(a.evaluation.rmse_m, rel=1e-12)


@pytest.mark.parametrize("res", [(1e-300, 1e-300), (1e-7, 5e-7)])
def test_spherical_subsample_cloud__cells_finer_than_any_scanner_are_refused(
    res: tuple[float, float],
) -> None:
    """1e-300 rad overflowed the cell count (OverflowError); 5e-7 rad would allocate millions of
    bands. Both are clear ValueErrors naming the limit."""
    cloud = PointCloud(_unorganized_scene(), rotation_axis=(1, 0, 0))
    with pytest.raises(ValueError, match=r"finer than 1e-06 rad"):
        spherical_subsample_cloud(cloud, 1.0, resolution_rad=res)
