"""Inputs of the reproduction: simulated scenes, range-image files (with optional ground truth),
point-cloud files and ROS bags."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.evaluation.paper import PAPER_SCENES
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.range_scan import RangeScan

if TYPE_CHECKING:
    from fuzzyterrain.scan.pose import Frame
    from fuzzyterrain.simulate.truth import GroundTruth

__all__ = ["SceneInput", "SimulatedScene", "load_scan_scene"]


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class SceneInput:
    """One scan to reproduce the tables on.

    Parameters
    ----------
    name : str
        Label in the tables (the scene name or the file stem).
    scan : RangeScan or PointCloud
        A range image, or a point cloud in the map frame (X right, Y forward, Z up).
    truth : GroundTruth or None
        What the scan really saw (range images only); enables the true-ground RMSE and the
        obstacle shares.
    source : str
        Where the scan came from (a path or ``"simulated none, seed 0, Δψ 0.278°"``).
    paper_scene : str or None
        The paper's scene whose published numbers go beside ours (one of
        :data:`~fuzzyterrain.evaluation.paper.PAPER_SCENES`), or ``None``.
    """

    name: str
    scan: RangeScan | PointCloud
    truth: GroundTruth | None
    source: str
    paper_scene: str | None

    def __post_init__(self) -> None:
        if not isinstance(self.scan, RangeScan | PointCloud):
            msg = f"scan must be a RangeScan or PointCloud, got {type(self.scan).__name__}."
            raise TypeError(msg)
        if self.truth is None:
            pass
        elif not isinstance(self.scan, RangeScan):
            msg = f"{self.source}: a ground truth needs a range-image scan, got a point cloud."
            raise ScanFormatError(msg)
        elif self.truth.surface_id.shape != self.scan.shape:
            msg = (
                f"{self.source}: the ground truth has surface_id of shape "
                f"{self.truth.surface_id.shape}, but the scan has shape {self.scan.shape}; "
                "it belongs to another scan."
            )
            raise ScanFormatError(msg)
        if self.paper_scene is not None and self.paper_scene not in PAPER_SCENES:
            msg = f"paper_scene must be in {list(PAPER_SCENES)} or None, got {self.paper_scene!r}."
            raise ValueError(msg)

    @property
    def nearest_obstacle_m(self) -> float | None:
        """Horizontal distance from the sensor to the nearest obstacle (``None``: none/unknown)."""
        if self.truth is None or not self.truth.obstacles:
            return None
        return min(math.hypot(ob.x_m, ob.y_m) for ob in self.truth.obstacles)


@dataclass(frozen=True, slots=True, kw_only=True)
class SimulatedScene:
    """A built-in simulated scene, simulated when :meth:`load` is called.

    Parameters
    ----------
    scene : str
        A name of :func:`fuzzyterrain.simulate.list_scenes`.
    seed : int
        Simulation seed (terrain and noise; the scenes share the terrain for one seed).
    dpsi_deg : float
        Pitch step Δψ in degrees (the paper's 0.278 by default).
    """

    scene: str
    seed: int = 0
    dpsi_deg: float = 0.278

    def __post_init__(self) -> None:
        from fuzzyterrain.simulate import get_scene

        get_scene(self.scene)  # raises ValueError listing the valid names
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            msg = f"seed must be an integer >= 0, got {self.seed!r}."
            raise ValueError(msg)

    @property
    def name(self) -> str:
        """The scene name."""
        return self.scene

    def load(self) -> SceneInput:
        """Simulate the scan and its ground truth."""
        from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan

        config = SimulationConfig(
            scene=self.scene, scanner=ScannerConfig(dpsi_deg=self.dpsi_deg), seed=self.seed
        )
        scan, truth = simulate_scan(config)
        return SceneInput(
            name=self.scene,
            scan=scan,
            truth=truth,
            source=f"simulated {self.scene}, seed {self.seed}, Δψ {self.dpsi_deg:g}°",
            paper_scene=self.scene if self.scene in PAPER_SCENES else None,
        )


def load_scan_scene(
    path: str | os.PathLike[str],
    *,
    transform: str | os.PathLike[str] | None = None,
    frame: Frame | None = None,
    min_range_m: float | None = None,
    max_height_m: float | None = None,
) -> SceneInput:
    """Read a scan file: a range-image NPZ (with ``NAME.truth.npz`` beside it, if any), a point
    cloud or a ROS bag.

    Parameters
    ----------
    path : path-like
        A ``.npz`` range image (see :func:`fuzzyterrain.scan.read_scan`), or anything
        :func:`fuzzyterrain.scan.readers.read_point_cloud` reads (``.pcd .ply .las .laz .e57
        .xyz .txt .csv .asc .npy``, ROS bags; first point-cloud topic, first message).
    transform : path-like, optional
        Point clouds: 4 × 4 text matrix from the input's frame to the robot frame.
    frame : {"paper", "rep103"}, optional
        Point clouds: convention of the robot frame; default ``"rep103"`` for ROS bags,
        ``"paper"`` otherwise (:func:`fuzzyterrain.scan.pose.default_frame`).
    min_range_m : float, optional
        Drop returns closer than this (robot self-hits; range images: default the limit stored
        in the file).
    max_height_m : float, optional
        Drop points higher than this above the map origin (ceilings, canopies).

    Returns
    -------
    SceneInput
        Named after the file stem; compared with the paper's scene named in the ground truth
        (simulated scans), if any. Point clouds have no ground truth.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ScanFormatError
        If the file (or its ground truth) is not valid, or the truth belongs to another scan.
    ValueError
        If ``transform`` or ``frame`` is given for a range image, or an option is invalid.
    """
    p = Path(path)
    if p.suffix.lower() != ".npz" or p.is_dir():
        from fuzzyterrain.scan.readers import read_point_cloud

        cloud = read_point_cloud(
            p, transform=transform, frame=frame, min_range_m=min_range_m, max_height_m=max_height_m
        )
        return SceneInput(
            name=p.stem or p.name, scan=cloud, truth=None, source=str(p), paper_scene=None
        )
    from fuzzyterrain.scan.npz import read_scan
    from fuzzyterrain.scan.range_scan import drop_above
    from fuzzyterrain.simulate.truth import read_ground_truth, truth_path_for

    if transform is not None or frame is not None:
        msg = f"{str(p)!r}: transform and frame apply to point clouds and bags, not range images."
        raise ValueError(msg)
    scan = read_scan(p, min_range_m=min_range_m)
    if max_height_m is not None:
        scan = drop_above(scan, max_height_m)
    truth_file = truth_path_for(p.with_suffix(".npz"))
    truth = read_ground_truth(truth_file) if truth_file.is_file() else None
    scene = truth.info.scene if truth is not None else None
    return SceneInput(
        name=p.stem,
        scan=scan,
        truth=truth,
        source=str(p) + (f" (truth {truth_file.name})" if truth is not None else ""),
        paper_scene=scene if scene in PAPER_SCENES else None,
    )
