"""QSlim baseline: grid-max points → 2.5D Delaunay mesh → quadric edge collapse (section 3.3).

Preprocessing, as in the paper: the highest point of every ``cell_m`` (δ = 0.1 m) cell of the
universe, triangulated by Delaunay in XY. The mesh is then simplified to ``n_faces`` triangles by
Garland–Heckbert quadric-error edge collapse, with MeshLab's implementation (``pymeshlab``,
filter ``meshing_decimation_quadric_edge_collapse``: optimal vertex placement, boundary and
topology preservation, normal check). ``pymeshlab`` is an optional dependency:
``pip install 'fuzzyterrain[mesh]'``.

No fold-over in XY. MeshLab's normal check refuses a collapse that turns a face normal by more
than 90°, which for a 2.5D mesh with steep faces (obstacle sides, hull slivers) does not stop a
face from flipping in XY: on smooth synthetic terrain 1–4 of 1000 faces came out folded. So the
result is verified exactly (:func:`~fuzzyterrain.baselines.planar_mesh.xy_fold_overs`) and, if it
folds, the decimation is repeated on the mesh with ``z`` scaled by ``quadric_z_scale`` ×0.1,
×0.01, … (then ``z`` scaled back). Compressing ``z`` makes every normal nearly vertical, so the
90° normal check becomes an XY orientation check, and the quadric of a face tends to the squared
*vertical* distance (Garland–Heckbert's height-field error, the error the RMSE measures). The
scale used and the number of repeats are recorded in the result (``quadric_z_scale``,
``retries``): the scale changes the mesh and its RMSE, so report it with every number. If no
scale gives a valid mesh, :class:`TrainingError`.

``quadric_z_scale=1`` (the default) starts from the plain 3D quadric of QSlim. The reproduction
(:class:`~fuzzyterrain.evaluation.config.ExperimentConfig`, ``qslim_z_scale``) starts every mesh
from the same ``0.1`` instead, so that all scenes are decimated by one algorithm: on the
simulated close-front scene the plain quadric folds over at both face counts, on the other scenes
it does not.

Elevation at a point is the linear interpolation on the triangle that contains its XY; outside
the mesh footprint it is NaN and flagged in the returned mask (count them, never drop them).
Parameters are counted as the paper does: 3 per vertex plus 3 per face.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import Delaunay, QhullError

from fuzzyterrain.baselines.planar_mesh import TriangleLocator, xy_fold_overs, xy_signed_areas
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.subsample.gridmax import DEFAULT_BOUNDS_M, grid_max_subsample

__all__ = ["QSlimMesh", "delaunay_mesh", "fit_qslim"]

logger = logging.getLogger(__name__)

_INSTALL_HINT = "the QSlim baseline needs pymeshlab: pip install 'fuzzyterrain[mesh]'"
_Z_SCALE_RETRIES = 4


def _pymeshlab() -> Any:
    try:
        import pymeshlab
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(_INSTALL_HINT) from exc
    return pymeshlab


@dataclass(frozen=True, slots=True, eq=False)
class QSlimMesh:
    """A decimated 2.5D terrain mesh.

    Parameters
    ----------
    vertices_m : (v, 3) float64
        Vertex coordinates, metres.
    faces : (f, 3) intp
        Triangles, counter-clockwise in XY, no fold-over.
    n_target_faces : int
        Requested number of faces (MeshLab may stop one or two short).
    n_grid_points : int
        Grid-max points (vertices of the initial Delaunay mesh).
    quadric_z_scale : float
        Scale of ``z`` during the decimation that was kept (1 = the plain 3D quadric error).
    preprocess_time_s : float
        Grid-max sub-sampling and Delaunay triangulation, seconds.
    decimate_time_s : float
        Edge collapse, including repeats and the fold-over checks, seconds.
    retries : int, default 0
        Decimations repeated with a smaller ``z`` scale because the previous result folded
        over in XY (0: the requested scale gave a valid mesh).
    """

    vertices_m: NDArray[np.float64]
    faces: NDArray[np.intp]
    n_target_faces: int
    n_grid_points: int
    quadric_z_scale: float
    preprocess_time_s: float
    decimate_time_s: float
    retries: int = 0
    _locator: TriangleLocator = field(init=False, repr=False)

    def __post_init__(self) -> None:
        v = np.array(self.vertices_m, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 3:
            msg = f"vertices_m must have shape (v, 3), got {v.shape}."
            raise ValueError(msg)
        locator = TriangleLocator(v, self.faces)  # validates faces and orientation
        v.setflags(write=False)
        object.__setattr__(self, "vertices_m", v)
        object.__setattr__(self, "faces", locator.faces)
        object.__setattr__(self, "_locator", locator)

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return int(self.vertices_m.shape[0])

    @property
    def n_faces(self) -> int:
        """Number of faces."""
        return int(self.faces.shape[0])

    @property
    def n_parameters(self) -> int:
        """3 coordinates per vertex plus 3 indices per face (the paper's count)."""
        return 3 * self.n_vertices + 3 * self.n_faces

    @property
    def fit_time_s(self) -> float:
        """Total time, preprocessing included, seconds."""
        return self.preprocess_time_s + self.decimate_time_s

    @property
    def footprint_area_m2(self) -> float:
        """XY area covered by the mesh, square metres."""
        return float(xy_signed_areas(self.vertices_m, self.faces).sum())

    def elevation(
        self, x: ArrayLike, y: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Elevation by linear interpolation on the triangle below each point.

        Parameters
        ----------
        x, y : array_like of float, broadcastable
            Metres.

        Returns
        -------
        z : float64 array, broadcast shape
            Metres; NaN outside the footprint.
        inside : bool array, broadcast shape
            Whether the point's XY lies on the mesh.
        """
        face, bary = self._locator.locate(x, y)
        inside = face >= 0
        z = np.full(face.shape, np.nan)
        zv = self.vertices_m[:, 2][self.faces[face[inside]]]  # (k, 3)
        z[inside] = np.einsum("kv,kv->k", zv, bary[inside])
        return z, inside


def delaunay_mesh(points_m: NDArray[np.float64]) -> NDArray[np.intp]:
    """Counter-clockwise XY Delaunay triangles of ``(n, 3)`` points, degenerate ones removed.

    Returns
    -------
    (f, 3) intp
        Vertex indices into ``points_m``.
    """
    if points_m.shape[0] < 3:
        msg = f"a mesh needs at least 3 grid-max points, got {points_m.shape[0]}."
        raise TrainingError(msg)
    try:
        tri = Delaunay(points_m[:, :2])
    except QhullError as exc:  # collinear or too few distinct points
        msg = f"cannot triangulate {points_m.shape[0]} grid-max points: {exc}"
        raise TrainingError(msg) from exc
    faces = np.asarray(tri.simplices, dtype=np.intp)
    area = xy_signed_areas(points_m, faces)
    faces[area < 0] = faces[area < 0][:, [0, 2, 1]]
    return np.asarray(faces[area != 0], dtype=np.intp)


def _decimate(
    vertices: NDArray[np.float64], faces: NDArray[np.intp], n_faces: int, z_scale: float
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    pml = _pymeshlab()
    scaled = vertices * np.array([1.0, 1.0, z_scale])
    ms = pml.MeshSet()
    ms.add_mesh(pml.Mesh(vertex_matrix=scaled, face_matrix=faces.astype(np.int32)))
    ms.meshing_decimation_quadric_edge_collapse(
        targetfacenum=int(n_faces),
        preserveboundary=True,
        preservenormal=True,
        preservetopology=True,
        optimalplacement=True,
        planarquadric=False,
        autoclean=True,
    )
    mesh = ms.current_mesh()
    v = np.array(mesh.vertex_matrix(), dtype=np.float64)
    v[:, 2] /= z_scale
    return v, np.asarray(mesh.face_matrix(), dtype=np.intp)


def fit_qslim(
    points_m: ArrayLike,
    *,
    n_faces: int = 1000,
    cell_m: float = 0.1,
    bounds_m: tuple[float, float, float, float] = DEFAULT_BOUNDS_M,
    quadric_z_scale: float = 1.0,
) -> QSlimMesh:
    """Build the QSlim terrain mesh of a raw point cloud.

    Parameters
    ----------
    points_m : (..., 3) array_like of float
        Raw points (x right, y forward, z up; metres); non-finite rows are skipped.
    n_faces : int, default 1000
        Target number of faces (>= 2).
    cell_m : float, default 0.1
        Grid-max cell δ, metres.
    bounds_m : (x_min, x_max, y_min, y_max), default (-10, 10, 0, 10)
        Universe, metres.
    quadric_z_scale : float, default 1
        Scale of ``z`` for the first decimation (> 0, <= 1); repeats divide it by 10.

    Returns
    -------
    QSlimMesh

    Raises
    ------
    TrainingError
        With fewer than 3 grid-max points, or if every repeat still folds over.
    ImportError
        Without pymeshlab.
    """
    if isinstance(n_faces, bool) or not isinstance(n_faces, int | np.integer) or n_faces < 2:
        msg = f"n_faces must be an integer >= 2, got {n_faces!r}."
        raise ValueError(msg)
    if not (
        isinstance(quadric_z_scale, int | float)
        and math.isfinite(quadric_z_scale)
        and 0 < quadric_z_scale <= 1
    ):
        msg = f"quadric_z_scale must be a number in (0, 1], got {quadric_z_scale!r}."
        raise ValueError(msg)
    _pymeshlab()
    t0 = time.perf_counter()
    grid = grid_max_subsample(points_m, cell_m=cell_m, bounds_m=bounds_m)
    vertices = np.array(grid.points_m)
    faces = delaunay_mesh(vertices)
    t1 = time.perf_counter()
    for attempt in range(_Z_SCALE_RETRIES):
        scale = float(quadric_z_scale) / 10.0**attempt  # exact decimals: 0.1 / 10 == 0.01
        v, f = _decimate(vertices, faces, int(n_faces), scale)
        report = xy_fold_overs(v, f)
        if report.ok:
            break
        logger.info(
            "QSlim to %d faces, z scale %g: %d inverted, %d overlapping pairs; retrying",
            n_faces,
            scale,
            report.n_inverted,
            report.overlapping_pairs.shape[0],
        )
        if attempt == _Z_SCALE_RETRIES - 1:
            msg = (
                f"quadric decimation to {n_faces} faces folds over in XY even with z scaled by "
                f"{scale:g} ({report.n_inverted} inverted faces)."
            )
            raise TrainingError(msg)
    t2 = time.perf_counter()
    return QSlimMesh(
        vertices_m=v,
        faces=f,
        n_target_faces=int(n_faces),
        n_grid_points=grid.n_points,
        quadric_z_scale=scale,
        preprocess_time_s=t1 - t0,
        decimate_time_s=t2 - t1,
        retries=attempt,
    )
