"""Inputs of the reproduction: simulated scenes or range-image files, with optional ground truth."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.evaluate.paper import PAPER_SCENES
from fuzzyterrain.scan.range_scan import RangeScan

if TYPE_CHECKING:
    from fuzzyterrain.simulate.truth import GroundTruth

__all__ = ["SceneInput", "SimulatedScene", "load_scan_scene"]


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class SceneInput:
    """One scan to reproduce the tables on.

    Parameters
    ----------
    name : str
        Label in the tables (the scene name or the file stem).
    scan : RangeScan
    truth : GroundTruth or None
        What the scan really saw; enables the true-ground RMSE and the obstacle shares.
    source : str
        Where the scan came from (a path or ``"simulated none, seed 0, Δψ 0.278°"``).
    paper_scene : str or None
        The paper's scene whose published numbers go beside ours (one of
        :data:`~fuzzyterrain.evaluate.paper.PAPER_SCENES`), or ``None``.
    """

    name: str
    scan: RangeScan
    truth: GroundTruth | None
    source: str
    paper_scene: str | None

    def __post_init__(self) -> None:
        if not isinstance(self.scan, RangeScan):
            msg = f"scan must be a RangeScan, got {type(self.scan).__name__}."
            raise TypeError(msg)
        if self.truth is not None and self.truth.surface_id.shape != self.scan.shape:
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


def load_scan_scene(path: str | os.PathLike[str]) -> SceneInput:
    """Read a range-image NPZ and, if ``NAME.truth.npz`` lies beside it, its ground truth.

    Parameters
    ----------
    path : path-like
        A ``.npz`` range image (see :func:`fuzzyterrain.scan.read_scan`).

    Returns
    -------
    SceneInput
        Named after the file stem; compared with the paper's scene named in the ground truth
        (simulated scans), if any.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ScanFormatError
        If the file (or its ground truth) is not valid, or the truth belongs to another scan.
    """
    from fuzzyterrain.scan.npz import read_scan
    from fuzzyterrain.simulate.truth import read_ground_truth, truth_path_for

    p = Path(path)
    if p.suffix.lower() != ".npz":
        msg = f"{str(p)!r}: reproduce reads range-image .npz files, got {p.suffix or 'no'} suffix."
        raise ScanFormatError(msg)
    scan = read_scan(p)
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
