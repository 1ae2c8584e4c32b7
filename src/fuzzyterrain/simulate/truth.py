"""Ground truth of a simulated scan and its NPZ file (``scan.npz`` -> ``scan.truth.npz``).

File keys (all written with fixed timestamps, so equal truths give byte-identical files):

=================== ====================== =================================================
key                 type                   meaning
=================== ====================== =================================================
``format``          0-d str                ``"fuzzyterrain.ground_truth/1"``
``grid_x0_m``       float64 scalar         X of node column 0
``grid_y0_m``       float64 scalar         Y of node row 0
``grid_cell_m``     float64 scalar         node spacing
``ground_z_m``      (ny, nx) float32       terrain heights without obstacles (bilinear)
``surface_id``      (n_psi, n_phi) int16   -1 no return, 0 terrain, i >= 1 ``obstacles[i-1]``
``obstacles_json``  0-d str                JSON list of placed obstacles
``info_json``       0-d str                JSON of :class:`SimulationInfo`
=================== ====================== =================================================
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._coordinates import xy_arrays
from fuzzyterrain._files import atomic_file, checked_path, read_npz_arrays
from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.npz import write_npz
from fuzzyterrain.simulate.heightfield import HeightField
from fuzzyterrain.simulate.obstacles import (
    Obstacle,
    footprint_mask,
    obstacle_from_dict,
    obstacle_to_dict,
)
from fuzzyterrain.simulate.scanner import ScannerConfig

__all__ = [
    "TRUTH_FORMAT",
    "GroundTruth",
    "SimulationInfo",
    "read_ground_truth",
    "truth_path_for",
    "write_ground_truth",
]

TRUTH_FORMAT = "fuzzyterrain.ground_truth/1"
"""Value of the ``format`` key of ground-truth files."""


@dataclass(frozen=True, slots=True, kw_only=True)
class SimulationInfo:
    """How a scan was simulated.

    Parameters
    ----------
    scene : str
        Scene name.
    seed : int
        The integer seed actually used (re-running with it reproduces the scan exactly).
    scan_time_s : float
        Time the real scanner would take (see :func:`fuzzyterrain.simulate.scan_time_s`).
    scanner : ScannerConfig
        Scanner geometry and noise.
    """

    scene: str
    seed: int
    scan_time_s: float
    scanner: ScannerConfig

    def __post_init__(self) -> None:
        seed = self.seed
        if not isinstance(seed, int | np.integer) or isinstance(seed, bool) or seed < 0:
            msg = f"SimulationInfo.seed must be an int >= 0, got {seed!r}."
            raise ValueError(msg)
        object.__setattr__(self, "seed", int(seed))  # numpy integers too; JSON takes only int
        if not (isinstance(self.scan_time_s, int | float) and self.scan_time_s > 0):
            msg = f"SimulationInfo.scan_time_s must be > 0, got {self.scan_time_s!r}."
            raise ValueError(msg)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        scanner = {f.name: getattr(self.scanner, f.name) for f in fields(self.scanner)}
        return {
            "scene": self.scene,
            "seed": self.seed,
            "scan_time_s": self.scan_time_s,
            "scanner": scanner,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SimulationInfo:
        """Inverse of :meth:`to_dict` (``ValueError``/``TypeError`` on bad content)."""
        return cls(
            scene=str(data["scene"]),
            seed=data["seed"],
            scan_time_s=data["scan_time_s"],
            scanner=ScannerConfig(**data["scanner"]),
        )


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class GroundTruth:
    """What a simulated scan really saw.

    Parameters
    ----------
    terrain : HeightField
        The terrain without obstacles (sensor frame).
    obstacles : tuple of Obstacle
        Placed obstacles (``base_z_m`` set).
    surface_id : (n_psi, n_phi) array_like of int
        Per beam: -1 no return, 0 terrain, ``i >= 1`` the obstacle ``obstacles[i - 1]``.
    info : SimulationInfo
    """

    terrain: HeightField
    obstacles: tuple[Obstacle, ...]
    surface_id: NDArray[np.int16]
    info: SimulationInfo

    def __post_init__(self) -> None:
        obstacles = tuple(self.obstacles)
        unplaced = [ob for ob in obstacles if ob.base_z_m is None]
        if unplaced:
            msg = f"GroundTruth.obstacles must be placed (base_z_m set), got {unplaced!r}."
            raise ValueError(msg)
        sid = np.array(self.surface_id)
        shape = (self.info.scanner.n_psi, self.info.scanner.n_phi)
        if sid.shape != shape or sid.dtype.kind not in "iu":
            msg = (
                f"surface_id must be an integer array of shape (n_psi, n_phi) = {shape}, got "
                f"{sid.dtype} {sid.shape}."
            )
            raise ValueError(msg)
        if sid.size and (int(sid.min()) < -1 or int(sid.max()) > len(obstacles)):
            msg = (
                f"surface_id values must be in [-1, {len(obstacles)}] (number of obstacles), got "
                f"[{int(sid.min())}, {int(sid.max())}]."
            )
            raise ValueError(msg)
        sid = sid.astype(np.int16)
        sid.setflags(write=False)
        object.__setattr__(self, "obstacles", obstacles)
        object.__setattr__(self, "surface_id", sid)

    @property
    def sensor_height_m(self) -> float:
        """Optical centre above the ground under it."""
        return self.info.scanner.sensor_height_m

    def ground_z_m(self, x_m: ArrayLike, y_m: ArrayLike) -> NDArray[np.float64]:
        """True terrain z (sensor frame, obstacles excluded) at broadcastable ``x_m``, ``y_m``.

        Returns
        -------
        ndarray of float64
            The broadcast shape; NaN outside the terrain grid.
        """
        x, y = xy_arrays(x_m, y_m, names=("x_m", "y_m"))
        return self.terrain.height_m(x, y)

    def obstacle_mask(
        self, x_m: ArrayLike, y_m: ArrayLike, *, margin_m: float = 0.0
    ) -> NDArray[np.bool_]:
        """Whether XY lies inside an obstacle footprint (XY projection of any of its solids).

        Parameters
        ----------
        x_m, y_m : array_like of float
            Broadcastable coordinates.
        margin_m : float
            Grow every footprint ellipse by this much along its semi-axes.

        Returns
        -------
        ndarray of bool
            The broadcast shape.
        """
        if not (math.isfinite(margin_m) and margin_m >= 0):
            msg = f"margin_m must be finite and >= 0, got {margin_m!r}."
            raise ValueError(msg)
        x, y = xy_arrays(x_m, y_m, names=("x_m", "y_m"))
        return footprint_mask(self.obstacles, x, y, margin_m)


def truth_path_for(scan_path: str | os.PathLike[str]) -> Path:
    """``dir/name.npz`` -> ``dir/name.truth.npz``."""
    p = checked_path("scan_path", scan_path)
    if p.suffix.lower() != ".npz":
        msg = f"scan files must end in '.npz', got {str(p)!r}."
        raise ValueError(msg)
    return p.with_name(p.stem + ".truth.npz")


def _payload(truth: GroundTruth) -> dict[str, NDArray[np.generic]]:
    t = truth.terrain
    return {
        "format": np.asarray(TRUTH_FORMAT),
        "grid_x0_m": np.asarray(t.x0_m, dtype=np.float64),
        "grid_y0_m": np.asarray(t.y0_m, dtype=np.float64),
        "grid_cell_m": np.asarray(t.cell_m, dtype=np.float64),
        "ground_z_m": np.asarray(t.z_m, dtype=np.float32),
        "surface_id": np.asarray(truth.surface_id, dtype=np.int16),
        "obstacles_json": np.asarray(
            json.dumps([obstacle_to_dict(ob) for ob in truth.obstacles], sort_keys=True)
        ),
        "info_json": np.asarray(json.dumps(truth.info.to_dict(), sort_keys=True)),
    }


def write_ground_truth(path: str | os.PathLike[str], truth: GroundTruth) -> Path:
    """Write ``truth`` atomically (temporary file, then rename); returns the path."""
    p = checked_path("path", path)
    if p.suffix.lower() != ".npz":
        msg = f"ground-truth files must end in '.npz', got {str(p)!r}."
        raise ValueError(msg)
    with atomic_file(p) as tmp, open(tmp, "wb") as fh:
        write_npz(fh, _payload(truth))
    return p


def _str(src: str, data: dict[str, NDArray[np.generic]], key: str) -> str:
    v = data[key]
    if v.dtype.kind != "U" or v.shape != ():
        msg = f"{src}: {key} must be a 0-d string, got {v.dtype} {v.shape}."
        raise ScanFormatError(msg)
    return str(v)


def _scalar(src: str, data: dict[str, NDArray[np.generic]], key: str) -> float:
    v = data[key]
    if v.dtype.kind != "f" or v.shape != () or not math.isfinite(float(v)):
        msg = f"{src}: {key} must be a finite float scalar, got {v.dtype} {v.shape}."
        raise ScanFormatError(msg)
    return float(v)


def read_ground_truth(path: str | os.PathLike[str]) -> GroundTruth:
    """Read a ground-truth NPZ written by :func:`write_ground_truth`.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ScanFormatError
        If the file is not a valid ground-truth NPZ (the message names the file and the problem).
    """
    data = read_npz_arrays(path, "Ground-truth", _payload_keys())
    src = str(Path(path))
    keys = list(_payload_keys())
    missing = [k for k in keys if k not in data]
    if missing:
        msg = f"{src}: missing key(s) {missing}; a ground-truth NPZ needs {keys}."
        raise ScanFormatError(msg)
    fmt = _str(src, data, "format")
    if fmt != TRUTH_FORMAT:
        msg = f"{src}: format must be {TRUTH_FORMAT!r}, got {fmt!r}."
        raise ScanFormatError(msg)
    z = data["ground_z_m"]
    if z.dtype != np.float32 or z.ndim != 2:
        msg = f"{src}: ground_z_m must be a 2-D float32 array, got {z.dtype} {z.shape}."
        raise ScanFormatError(msg)
    if data["surface_id"].dtype.kind not in "iu":
        msg = f"{src}: surface_id must be an integer array, got {data['surface_id'].dtype}."
        raise ScanFormatError(msg)
    try:
        terrain = HeightField(
            x0_m=_scalar(src, data, "grid_x0_m"),
            y0_m=_scalar(src, data, "grid_y0_m"),
            cell_m=_scalar(src, data, "grid_cell_m"),
            z_m=np.asarray(z, dtype=np.float32),
        )
        raw_obstacles = json.loads(_str(src, data, "obstacles_json"))
        if not isinstance(raw_obstacles, list):
            msg = f"obstacles_json must hold a JSON list, got {type(raw_obstacles).__name__}"
            raise ValueError(msg)
        obstacles = tuple(obstacle_from_dict(ob) for ob in raw_obstacles)
        info = SimulationInfo.from_dict(json.loads(_str(src, data, "info_json")))
        return GroundTruth(
            terrain=terrain,
            obstacles=obstacles,
            surface_id=np.asarray(data["surface_id"], dtype=np.int16),
            info=info,
        )
    except ScanFormatError:
        raise
    except (ValueError, TypeError, KeyError) as exc:
        msg = f"{src}: invalid ground truth ({exc})."
        raise ScanFormatError(msg) from exc


def _payload_keys() -> tuple[str, ...]:
    return (
        "format",
        "grid_x0_m",
        "grid_y0_m",
        "grid_cell_m",
        "ground_z_m",
        "surface_id",
        "obstacles_json",
        "info_json",
    )
