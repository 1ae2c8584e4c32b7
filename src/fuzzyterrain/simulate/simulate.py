"""Simulate one scan: terrain + obstacles seen by the pitching rangefinder, with exact occlusion.

Every beam returns the first surface it meets: obstacle solids are intersected analytically, the
terrain by conservative marching with bisection (see :mod:`fuzzyterrain.simulate._raycast`), and
the nearer of the two wins, so obstacles and terrain bumps cast shadows. Beams are processed in
chunks of :data:`CHUNK_BEAMS` to bound memory. Noise is drawn for every beam of the range image in
row-major order, so it does not depend on what the beams hit.

Accuracy of the noise-free ranges: obstacle hits are exact (closed-form quadrics); terrain hits are
within 0.1 mm of the first crossing of the bilinear surface, and a crossing can be missed only if
the beam dips less than about ``0.5 mm * (1 + max slope)`` into the terrain (see ``_raycast``).
Ranges are stored as float32 (about 2 um at 30 m).
"""

from __future__ import annotations

import functools
import logging
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import boolean, constraint, validate_fields
from fuzzyterrain._constraints import InstanceOf, Seed, TupleOf
from fuzzyterrain._files import checked_path, shown_as, write_error
from fuzzyterrain._limits import SEED_MAX
from fuzzyterrain.errors import OutputExistsError, OutputWriteError
from fuzzyterrain.scan import RangeScan, write_scan
from fuzzyterrain.simulate._raycast import TerrainTracer, build_tracer, trace_terrain
from fuzzyterrain.simulate._solids import Solid, intersect_solids
from fuzzyterrain.simulate.heightfield import HeightField
from fuzzyterrain.simulate.obstacles import (
    Obstacle,
    Person,
    Rock,
    TreeTrunk,
    footprint_mask,
    place_obstacle,
)
from fuzzyterrain.simulate.scanner import ScannerConfig, beam_directions
from fuzzyterrain.simulate.scenes import Scene, get_scene
from fuzzyterrain.simulate.terrain import TerrainConfig, make_terrain
from fuzzyterrain.simulate.truth import (
    GroundTruth,
    SimulationInfo,
    truth_path_for,
    write_ground_truth,
)

__all__ = [
    "CHUNK_BEAMS",
    "SimulationConfig",
    "default_demo_scan",
    "simulate_scan",
    "simulation_extras",
    "write_simulation",
]

logger = logging.getLogger(__name__)

CHUNK_BEAMS = 65536
"""Beams traced at once (bounds the working memory to a few tens of MB)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class SimulationConfig:
    """Everything a simulated scan depends on.

    Parameters
    ----------
    scene : str or Scene
        A built-in scene name (see :func:`list_scenes`) or a :class:`Scene`.
        Default ``"close-front"``, the project's default input.
    obstacles : tuple of Obstacle
        Extra obstacles added to the scene's.
    terrain : TerrainConfig
    scanner : ScannerConfig
    seed : int >= 0, numpy.random.Generator or None
        Source of all randomness (terrain and noise). A Generator or None is turned into an
        integer seed first, which is recorded in :class:`SimulationInfo`. The four scenes share
        the terrain for a given seed.
    """

    scene: str | Scene = field(default="close-front", metadata=constraint(InstanceOf((str, Scene))))
    obstacles: tuple[Obstacle, ...] = field(
        default=(), metadata=constraint(TupleOf(InstanceOf((Person, Rock, TreeTrunk))))
    )
    terrain: TerrainConfig = field(
        default_factory=TerrainConfig, metadata=constraint(InstanceOf(TerrainConfig))
    )
    scanner: ScannerConfig = field(
        default_factory=ScannerConfig, metadata=constraint(InstanceOf(ScannerConfig))
    )
    seed: int | np.random.Generator | None = field(default=0, metadata=constraint(Seed()))

    def __post_init__(self) -> None:
        validate_fields(self)
        if isinstance(self.scene, str):
            object.__setattr__(self, "scene", get_scene(self.scene))

    @property
    def scene_name(self) -> str:
        """Name of the scene."""
        scene = self.scene
        return scene.name if isinstance(scene, Scene) else scene


def _resolve_seed(seed: int | np.random.Generator | None) -> int:
    if isinstance(seed, int):
        return seed
    gen = seed if seed is not None else np.random.default_rng()
    return int(gen.integers(0, SEED_MAX, endpoint=True))


@functools.lru_cache(maxsize=2)
def _terrain(
    cfg: TerrainConfig, seed: int, sensor_height_m: float
) -> tuple[HeightField, TerrainTracer]:
    terrain_seq = np.random.SeedSequence(seed).spawn(2)[0]
    hf = make_terrain(cfg, seed=np.random.default_rng(terrain_seq), sensor_height_m=sensor_height_m)
    return hf, build_tracer(hf)


def simulate_scan(config: SimulationConfig | None = None) -> tuple[RangeScan, GroundTruth]:
    """Simulate the scan described by ``config``.

    Parameters
    ----------
    config : SimulationConfig, optional
        Defaults to ``SimulationConfig()`` (close-front scene, full resolution, seed 0).

    Returns
    -------
    scan : RangeScan
        ``(n_psi, n_phi)`` range image (float32 ranges, NaN = no return).
    truth : GroundTruth
        Terrain, placed obstacles, per-beam surface ids and the simulation info.
    """
    if config is not None and not isinstance(config, SimulationConfig):
        msg = f"config must be a SimulationConfig or None, got {type(config).__name__}."
        raise TypeError(msg)
    cfg = config if config is not None else SimulationConfig()
    sc = cfg.scanner
    seed = _resolve_seed(cfg.seed)
    hf, tracer = _terrain(cfg.terrain, seed, sc.sensor_height_m)
    scene = cfg.scene if isinstance(cfg.scene, Scene) else get_scene(cfg.scene)
    x0, x1, y0, y1 = hf.bounds_m
    for ob in (*scene.obstacles, *cfg.obstacles):
        if not (x0 <= ob.x_m <= x1 and y0 <= ob.y_m <= y1):
            msg = (
                f"the {ob.kind} at XY ({ob.x_m:g}, {ob.y_m:g}) m lies outside the terrain, x in "
                f"[{x0:g}, {x1:g}] m, y in [{y0:g}, {y1:g}] m."
            )
            raise ValueError(msg)
    obstacles = tuple(place_obstacle(ob, hf.height_m) for ob in (*scene.obstacles, *cfg.obstacles))
    for ob in obstacles:
        if footprint_mask((ob,), 0.0, 0.0, margin_m=0.05):
            msg = (
                f"the {ob.kind} at XY ({ob.x_m:g}, {ob.y_m:g}) m stands on the scanner (its "
                "footprint covers XY (0, 0))."
            )
            raise ValueError(msg)
    solids: list[Solid] = []
    owner: list[int] = []
    for k, ob in enumerate(obstacles):
        for solid in ob.solids():
            solids.append(solid)
            owner.append(k + 1)
    owner_id = np.array([*owner, 0], dtype=np.int16)  # index -1 (a miss) -> 0, overwritten below

    phi, psi = sc.phi_rad(), sc.psi_rad()
    dirs = beam_directions(phi, psi)
    origin = np.zeros(3)
    n = dirs.shape[0]
    t_true = np.empty(n)
    surface = np.empty(n, dtype=np.int16)
    t_limit = sc.max_range_m + 0.1
    for start in range(0, n, CHUNK_BEAMS):
        d = dirs[start : start + CHUNK_BEAMS]
        t_obs, which = intersect_solids(tuple(solids), origin, d)
        t_ter = trace_terrain(tracer, origin, d, np.minimum(t_obs, t_limit))
        terrain_first = t_ter <= t_obs
        t_true[start : start + d.shape[0]] = np.where(terrain_first, t_ter, t_obs)
        surface[start : start + d.shape[0]] = np.where(terrain_first, 0, owner_id[which])
    surface[~np.isfinite(t_true)] = -1

    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[1])
    shape = (psi.size, phi.size)
    ranges = t_true.reshape(shape)
    if not sc.noise_free:
        with np.errstate(invalid="ignore"):
            ranges = ranges + sc.range_sigma_m(ranges) * rng.standard_normal(shape)
    ranges = np.where(np.isfinite(ranges), ranges, np.nan)
    scan = RangeScan(
        range_m=ranges.astype(np.float32),
        phi_rad=phi,
        psi_rad=psi,
        sensor_height_m=sc.sensor_height_m,
        min_range_m=sc.min_range_m,
        max_range_m=sc.max_range_m,
        source=f"<simulated {scene.name} seed={seed}>",
    )
    surface_id = np.where(np.isnan(scan.range_m), -1, surface.reshape(shape)).astype(np.int16)
    info = SimulationInfo(scene=scene.name, seed=seed, scan_time_s=sc.scan_time_s(), scanner=sc)
    truth = GroundTruth(terrain=hf, obstacles=obstacles, surface_id=surface_id, info=info)
    logger.debug("simulated %s: %d of %d beams returned", scene.name, scan.n_returns, n)
    return scan, truth


def default_demo_scan() -> RangeScan:
    """The project's default input: the close-front scene at full resolution, seed 0."""
    return simulate_scan(SimulationConfig(scene="close-front", seed=0))[0]


def simulation_extras(
    truth: GroundTruth, *, truth_file: str = ""
) -> dict[str, NDArray[np.generic]]:
    """Metadata arrays stored in the scan NPZ beside the range image (keys start with ``sim_``)."""
    info = truth.info
    sc = info.scanner
    return {
        "sim_scene": np.asarray(info.scene),
        "sim_seed": np.asarray(info.seed, dtype=np.int64),
        "sim_scan_time_s": np.asarray(info.scan_time_s, dtype=np.float64),
        "sim_dphi_deg": np.asarray(sc.dphi_deg, dtype=np.float64),
        "sim_dpsi_deg": np.asarray(sc.dpsi_deg, dtype=np.float64),
        "sim_noise_sigma_near_m": np.asarray(sc.noise_sigma_near_m, dtype=np.float64),
        "sim_noise_sigma_far_m": np.asarray(sc.noise_sigma_far_m, dtype=np.float64),
        "sim_noise_switch_range_m": np.asarray(sc.noise_switch_range_m, dtype=np.float64),
        "sim_truth_file": np.asarray(truth_file),
    }


def write_simulation(
    path: str | os.PathLike[str],
    scan: RangeScan,
    truth: GroundTruth,
    *,
    overwrite: bool = False,
) -> tuple[Path, Path]:
    """Write the scan NPZ (with :func:`simulation_extras`) and its ground truth beside it.

    Both files are written under temporary names and renamed at the end, so an error never leaves
    a partial file (nor replaces an existing one).

    Parameters
    ----------
    path : path-like
        Scan file, ending in ``.npz``; the truth goes to :func:`truth_path_for` of it.
    scan : RangeScan
    truth : GroundTruth
    overwrite : bool
        Replace existing files (otherwise :class:`~fuzzyterrain.errors.OutputExistsError`).

    Returns
    -------
    (Path, Path)
        The scan and truth files.

    Raises
    ------
    ValueError
        If ``path`` does not end in ``.npz`` or ends in ``.truth.npz`` (a scan's ground truth).
    OutputExistsError
        If a file exists and ``overwrite`` is false (a ``FileExistsError``).
    OutputWriteError
        If the disk is full or another I/O error stops the write.
    """
    scan_path = checked_path("path", path)
    if scan_path.name.lower().endswith(".truth.npz"):  # another scan's truth file, replaced
        msg = (
            f"path must not end in '.truth.npz' (the name of a scan's ground truth: 'x.npz' "
            f"keeps it in 'x.truth.npz'), got {str(scan_path)!r}."
        )
        raise ValueError(msg)
    truth_path = truth_path_for(scan_path)
    if not boolean("overwrite", overwrite):  # was: truthiness ("no" overwrote)
        for p in (scan_path, truth_path):
            if p.exists():
                msg = f"{str(p)!r} already exists (pass overwrite=True to replace it)."
                raise OutputExistsError(msg)
    extras = simulation_extras(truth, truth_file=truth_path.name)
    tmp_files: list[Path] = []
    try:
        scan_path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(2):
            fd, tmp = tempfile.mkstemp(
                prefix=f".{scan_path.name}.", suffix=".tmp.npz", dir=scan_path.parent
            )
            os.close(fd)
            tmp_files.append(Path(tmp))
        with shown_as(tmp_files[1], truth_path), shown_as(tmp_files[0], scan_path):
            write_ground_truth(tmp_files[1], truth)
            write_scan(tmp_files[0], scan, extra=extras)
        os.replace(tmp_files[1], truth_path)
        os.replace(tmp_files[0], scan_path)
    except OSError as exc:
        if isinstance(exc, OutputWriteError):
            raise
        raise write_error(scan_path, exc) from exc
    finally:
        for tmp_path in tmp_files:
            tmp_path.unlink(missing_ok=True)
    return scan_path, truth_path
