"""End-to-end simulation: flat-ground known answers, shadows, occlusion, determinism, realism."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.errors import OutputExistsError
from fuzzyterrain.scan import RangeScan, read_scan
from fuzzyterrain.simulate import (
    GroundTruth,
    Person,
    ScannerConfig,
    Scene,
    SimulationConfig,
    TerrainConfig,
    TreeTrunk,
    list_scenes,
    read_ground_truth,
    simulate_scan,
    write_simulation,
)
from fuzzyterrain.simulate.simulate import _terrain

Sim = tuple[RangeScan, GroundTruth]


def _dirs(scan: RangeScan) -> np.ndarray:
    phi, psi = np.meshgrid(scan.phi_rad, scan.psi_rad)
    return np.stack([np.sin(phi), np.cos(phi) * np.cos(psi), np.cos(phi) * np.sin(psi)], axis=-1)


def test_simulate__flat_ground_is_minus_one_exactly_without_noise(flat_noise_free: Sim) -> None:
    scan, truth = flat_noise_free
    pts = scan.points()
    assert pts.shape[0] > 10_000
    np.testing.assert_allclose(pts[:, 2], -1.0, atol=1e-5)  # float32 ranges, up to 30 m
    assert np.all(truth.surface_id[~np.isnan(scan.range_m)] == 0)


def test_simulate__flat_ground_is_minus_one_within_noise(flat_noisy: Sim) -> None:
    scan, truth = flat_noisy
    r = scan.range_m.astype(np.float64)
    ok = ~np.isnan(r)
    dz = _dirs(scan)[..., 2]
    sigma = truth.info.scanner.range_sigma_m(r)
    z = r * dz
    err = (z + 1.0)[ok] / (sigma * np.abs(dz))[ok]  # standardised range error
    assert np.max(np.abs(err)) < 5.5
    assert abs(float(np.mean(err))) < 0.02 and 0.97 < float(np.std(err)) < 1.03


def test_simulate__beam_counts_angles_and_nan_pattern(flat_noise_free: Sim) -> None:
    scan, truth = flat_noise_free
    assert scan.shape == (64, 1081) == truth.surface_id.shape
    np.testing.assert_allclose(np.rad2deg(scan.phi_rad), -135.0 + 0.25 * np.arange(1081))
    np.testing.assert_allclose(np.rad2deg(scan.psi_rad), -90.0 + 2.12 * np.arange(64))
    assert scan.sensor_height_m == 1.0
    dz = _dirs(scan)[..., 2]
    with np.errstate(divide="ignore"):
        expected = np.where(dz < 0, -1.0 / dz, np.inf)
    expected[(expected > 30.0) | (expected < 0.1)] = np.nan
    np.testing.assert_array_equal(np.isnan(scan.range_m), np.isnan(expected))
    np.testing.assert_allclose(scan.range_m, expected, rtol=1e-6)
    assert np.all((truth.surface_id == -1) == np.isnan(scan.range_m))


def _wedge(pts: np.ndarray, x: float, y: float, lateral_m: tuple[float, float]) -> np.ndarray:
    """Points behind (x, y) seen under lateral offsets in ``lateral_m`` at the distance of (x, y)."""
    dist = math.hypot(x, y)
    off = (np.arctan2(pts[:, 0], pts[:, 1]) - math.atan2(x, y)) * dist
    lo, hi = lateral_m
    return (np.hypot(pts[:, 0], pts[:, 1]) > dist + 0.3) & (np.abs(off) >= lo) & (np.abs(off) <= hi)


def test_simulate__person_leaves_a_shadow(
    small_terrain: TerrainConfig, small_close_front: Sim
) -> None:
    scan, truth = small_close_front
    person = truth.obstacles[0]
    assert isinstance(person, Person) and (person.x_m, person.y_m) == (0.05, 2.94)
    sid = truth.surface_id[~np.isnan(scan.range_m)]
    pts = scan.points()
    ground = pts[sid == 0]
    # the torso (and, lower, the legs) hide every lateral offset in [0.04, 0.16] m
    assert not np.any(_wedge(ground, 0.05, 2.94, (0.04, 0.16)))
    assert np.count_nonzero(sid == 1) > 500  # the person itself is seen
    empty, _ = simulate_scan(
        SimulationConfig(scene="none", terrain=small_terrain, scanner=ScannerConfig(dpsi_deg=0.5))
    )
    assert np.count_nonzero(_wedge(empty.points(), 0.05, 2.94, (0.04, 0.16))) > 200
    # the footprint covers the person (ground under the torso stays visible between the legs)
    assert truth.obstacle_mask(0.05, 2.94) and not truth.obstacle_mask(0.05, 3.3)
    assert np.count_nonzero(truth.obstacle_mask(ground[:, 0], ground[:, 1])) < 100


def test_simulate__tree_trunk_occludes_and_is_hit_at_its_surface(flat_noise_free: Sim) -> None:
    cfg = SimulationConfig(
        scene="none",
        obstacles=(TreeTrunk(x_m=0.0, y_m=5.0, radius_m=0.2),),
        terrain=TerrainConfig.flat(),
        scanner=flat_noise_free[1].info.scanner,
    )
    scan, truth = simulate_scan(cfg)
    sid = truth.surface_id
    assert np.count_nonzero(sid == 1) > 10
    pts = scan.points()
    ground = pts[sid[~np.isnan(scan.range_m)] == 0]
    assert not np.any(_wedge(ground, 0.0, 5.0, (0.0, 0.19)))
    trunk = pts[sid[~np.isnan(scan.range_m)] == 1]
    np.testing.assert_allclose(np.hypot(trunk[:, 0], trunk[:, 1] - 5.0), 0.2, atol=1e-4)


def _write(tmp: Path, cfg: SimulationConfig) -> tuple[bytes, bytes]:
    scan, truth = simulate_scan(cfg)
    tmp.mkdir()
    a, b = write_simulation(tmp / "scan.npz", scan, truth)
    return a.read_bytes(), b.read_bytes()


def test_simulate__same_seed_gives_byte_identical_files(
    tmp_path: Path, small_terrain: TerrainConfig
) -> None:
    cfg = SimulationConfig(
        scene="far", terrain=small_terrain, scanner=ScannerConfig(dpsi_deg=3.0), seed=42
    )
    first = _write(tmp_path / "a", cfg)
    _terrain.cache_clear()  # regenerate the terrain from scratch
    second = _write(tmp_path / "b", cfg)
    assert first == second
    other = _write(
        tmp_path / "c",
        SimulationConfig(scene="far", terrain=small_terrain, scanner=cfg.scanner, seed=43),
    )
    assert other[0] != first[0] and other[1] != first[1]


def test_simulate__scenes_share_terrain_and_record_metadata(tmp_path: Path) -> None:
    cfgs = [
        SimulationConfig(
            scene=name,
            terrain=TerrainConfig(half_extent_m=12.0),
            scanner=ScannerConfig(dpsi_deg=4.24),
            seed=5,
        )
        for name in list_scenes()
    ]
    truths = [simulate_scan(c)[1] for c in cfgs]
    assert all(t.terrain.z_m.tobytes() == truths[0].terrain.z_m.tobytes() for t in truths)
    assert [len(t.obstacles) for t in truths] == [0, 1, 1, 1]
    scan, truth = simulate_scan(cfgs[1])
    path, truth_path = write_simulation(tmp_path / "s.npz", scan, truth)
    assert truth_path.name == "s.truth.npz"
    with np.load(path) as data:
        assert str(data["sim_scene"]) == "close-front" and int(data["sim_seed"]) == 5
        assert float(data["sim_scan_time_s"]) == pytest.approx(1.54)
        assert float(data["sim_dpsi_deg"]) == 4.24
        assert float(data["sim_noise_sigma_near_m"]) == 0.01
        assert str(data["sim_truth_file"]) == "s.truth.npz"
    back = read_scan(path)
    np.testing.assert_array_equal(back.range_m, scan.range_m)
    assert read_ground_truth(truth_path).info == truth.info


def test_simulate__generator_seed_is_recorded_and_reproducible() -> None:
    scanner = ScannerConfig(dpsi_deg=4.24)
    terrain = TerrainConfig(half_extent_m=12.0)
    scan, truth = simulate_scan(
        SimulationConfig(
            scene="none", terrain=terrain, scanner=scanner, seed=np.random.default_rng(1)
        )
    )
    again, _ = simulate_scan(
        SimulationConfig(scene="none", terrain=terrain, scanner=scanner, seed=truth.info.seed)
    )
    np.testing.assert_array_equal(scan.range_m, again.range_m)


def test_simulate__write_refuses_to_overwrite(tmp_path: Path, flat_noise_free: Sim) -> None:
    scan, truth = flat_noise_free
    write_simulation(tmp_path / "s.npz", scan, truth)
    with pytest.raises(OutputExistsError, match=r"already exists \(pass overwrite=True"):
        write_simulation(tmp_path / "s.npz", scan, truth)
    write_simulation(tmp_path / "s.npz", scan, truth, overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.npz", "s.truth.npz"]
    before = (tmp_path / "s.truth.npz").read_bytes()
    with pytest.raises(ValueError, match=r"^path must not end in '.truth.npz' \(the name of a "):
        write_simulation(tmp_path / "s.truth.npz", scan, truth, overwrite=True)
    assert (tmp_path / "s.truth.npz").read_bytes() == before  # s.npz's truth kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.npz", "s.truth.npz"]


def test_simulate__custom_scene_and_bad_configs() -> None:
    scene = Scene(name="mine", obstacles=(Person(x_m=1.0, y_m=4.0),))
    cfg = SimulationConfig(
        scene=scene, terrain=TerrainConfig.flat(), scanner=ScannerConfig(dpsi_deg=4.24)
    )
    _, truth = simulate_scan(cfg)
    assert truth.info.scene == "mine" and truth.obstacles[0].base_z_m == -1.0
    with pytest.raises(ValueError, match=r"unknown scene 'nowhere'. Must be one of: \['none'"):
        SimulationConfig(scene="nowhere")
    with pytest.raises(
        TypeError, match=r"seed must be an int in \[0, 2\*\*63 - 1\], a numpy Generator or None"
    ):
        SimulationConfig(seed=1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"seed must be an int in \[0, 2\*\*63 - 1\], .*got -1"):
        SimulationConfig(seed=-1)
    with pytest.raises(TypeError, match=r"obstacles\[0\] must be a Person, Rock or TreeTrunk"):
        SimulationConfig(obstacles=("tree",))  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="scanner must be a ScannerConfig"):
        SimulationConfig(scanner={"dpsi_deg": 1.0})  # type: ignore[arg-type]


def test_simulate__obstacle_on_the_scanner_is_refused() -> None:
    from fuzzyterrain.simulate import Person, ScannerConfig, SimulationConfig, simulate_scan

    config = SimulationConfig(
        scene="none", obstacles=(Person(x_m=0.0, y_m=0.0),), scanner=ScannerConfig(dpsi_deg=4.24)
    )
    with pytest.raises(  # was: "obstacle Person(x_m=0.0, ...) stands on the scanner", a repr
        ValueError,
        match=r"^the person at XY \(0, 0\) m stands on the scanner \(its footprint covers",
    ):
        simulate_scan(config)
