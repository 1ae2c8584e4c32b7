"""Point location and fold-over checks for 2.5D triangle meshes (projection on XY).

:class:`TriangleLocator` finds the triangle of a mesh that contains each query point's XY with a
uniform bucket grid over the mesh's bounding box: every triangle is registered in the cells its
bounding box touches, and a query tests only the triangles of its cell (exact barycentric tests).
It works on the mesh's own connectivity, which a Delaunay triangulation of the vertices would not
reproduce, and it needs no optional dependency.

:func:`xy_fold_overs` tells whether the XY projection of a mesh is a valid planar triangulation:
every triangle counter-clockwise with positive area and no two triangles whose interiors overlap
(a separating-axis test on every pair of triangles that share a bucket, so it is exact up to the
tolerance and not a sampling test).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["FoldOverReport", "TriangleLocator", "xy_fold_overs", "xy_signed_areas"]

_BARY_TOL = 1e-9  # a point this close (in barycentric units) to a triangle counts as inside
_OVERLAP_TOL = 1e-9  # relative overlap, in units of the mesh extent, that counts as overlap
_FACES_PER_CELL = 1.0


def _check_mesh(
    vertices: ArrayLike, faces: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] not in (2, 3) or v.shape[0] < 3:
        msg = f"vertices must have shape (v, 2) or (v, 3) with v >= 3, got {v.shape}."
        raise ValueError(msg)
    if not np.all(np.isfinite(v)):
        msg = "vertices must be finite."
        raise ValueError(msg)
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] < 1 or not np.issubdtype(f.dtype, np.integer):
        msg = (
            f"faces must be an integer array of shape (f, 3) with f >= 1, got {f.dtype} {f.shape}."
        )
        raise ValueError(msg)
    if f.min() < 0 or f.max() >= v.shape[0]:
        msg = f"faces must index vertices 0..{v.shape[0] - 1}, got {f.min()}..{f.max()}."
        raise ValueError(msg)
    return v[:, :2], f.astype(np.intp)


def xy_signed_areas(vertices: ArrayLike, faces: ArrayLike) -> NDArray[np.float64]:
    """Signed XY area of every triangle (positive when counter-clockwise seen from +Z).

    Parameters
    ----------
    vertices : (v, 2) or (v, 3) array_like of float
    faces : (f, 3) array_like of int

    Returns
    -------
    (f,) float64
        Square metres.
    """
    xy, f = _check_mesh(vertices, faces)
    a, b, c = xy[f[:, 0]], xy[f[:, 1]], xy[f[:, 2]]
    return np.asarray(
        0.5
        * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    )


@dataclass(frozen=True, slots=True, eq=False)
class TriangleLocator:
    """Bucket-grid point location in the XY projection of a triangle mesh.

    Parameters
    ----------
    vertices : (v, 2) or (v, 3) array_like of float
        Vertex coordinates (only x, y are used), metres.
    faces : (f, 3) array_like of int
        Triangles, counter-clockwise in XY with positive area.
    """

    vertices: NDArray[np.float64]
    faces: NDArray[np.intp]
    _origin: NDArray[np.float64] = field(init=False, repr=False)
    _cell_m: float = field(init=False, repr=False)
    _grid: tuple[int, int] = field(init=False, repr=False)
    _start: NDArray[np.intp] = field(init=False, repr=False)
    _cell_faces: NDArray[np.intp] = field(init=False, repr=False)
    _inverse: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        xy, f = _check_mesh(self.vertices, self.faces)
        area = xy_signed_areas(xy, f)
        if not np.all(area > 0):
            bad = int(np.count_nonzero(area <= 0))
            msg = (
                "faces must be counter-clockwise with positive XY area; "
                f"{bad} of {f.shape[0]} are not."
            )
            raise ValueError(msg)
        xy.setflags(write=False)
        f.setflags(write=False)
        object.__setattr__(self, "vertices", xy)
        object.__setattr__(self, "faces", f)
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        span = np.maximum(hi - lo, 1e-12)
        cell = math.sqrt(float(span[0] * span[1]) * _FACES_PER_CELL / f.shape[0])
        cell = max(cell, float(span.max()) / 4096)
        grid = (int(span[0] // cell) + 1, int(span[1] // cell) + 1)
        tri = xy[f]  # (f, 3, 2)
        i0, i1 = (
            self._cells_of(tri.min(axis=1), lo, cell, grid),
            self._cells_of(tri.max(axis=1), lo, cell, grid),
        )
        ni, nj = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
        count = ni * nj
        face = np.repeat(np.arange(f.shape[0]), count)
        local = np.arange(face.size) - np.repeat(np.cumsum(count) - count, count)
        di, dj = np.divmod(local, nj[face])
        cell_id = (i0[face, 0] + di) * grid[1] + i0[face, 1] + dj
        order = np.lexsort((face, cell_id))
        start = np.zeros(grid[0] * grid[1] + 1, dtype=np.intp)
        np.cumsum(np.bincount(cell_id, minlength=grid[0] * grid[1]), out=start[1:])
        # Affine map to barycentric (l1, l2): [[l1], [l2]] = inv([b - a, c - a]) @ (p - a).
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        inverse = np.stack([e2[:, 1], -e2[:, 0], -e1[:, 1], e1[:, 0]], axis=1) / det[:, None]
        for name, value in (
            ("_origin", lo),
            ("_cell_m", cell),
            ("_grid", grid),
            ("_start", start),
            ("_cell_faces", face[order]),
            ("_inverse", inverse),
        ):
            object.__setattr__(self, name, value)

    @staticmethod
    def _cells_of(
        xy: NDArray[np.float64], lo: NDArray[np.float64], cell: float, grid: tuple[int, int]
    ) -> NDArray[np.intp]:
        ij = np.floor((xy - lo) / cell).astype(np.intp)
        return np.clip(ij, 0, np.array(grid) - 1)

    def locate(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
        """Triangle containing each point and its barycentric coordinates.

        Parameters
        ----------
        x, y : array_like of float, broadcastable
            Query coordinates, metres.

        Returns
        -------
        face : intp array, broadcast shape
            Index of the containing triangle, -1 outside the mesh (or for non-finite input). On a
            shared edge the triangle of lowest index wins.
        barycentric : float64 array, broadcast shape + (3,)
            Weights of the triangle's three vertices (sum 1); NaN where ``face == -1``.
        """
        xx, yy = np.broadcast_arrays(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        )
        p = np.stack([xx.ravel(), yy.ravel()], axis=1)
        n = p.shape[0]
        face = np.full(n, -1, dtype=np.intp)
        bary = np.full((n, 3), np.nan)
        ij = np.floor((p - self._origin) / self._cell_m)
        with np.errstate(invalid="ignore"):
            ok = np.all(np.isfinite(ij) & (ij >= 0) & (ij < np.array(self._grid)), axis=1)
        pending = np.flatnonzero(ok)
        cell = ij[pending, 0].astype(np.intp) * self._grid[1] + ij[pending, 1].astype(np.intp)
        first, stop = self._start[cell], self._start[cell + 1]
        k = 0  # test the k-th triangle of each pending point's bucket
        while pending.size:
            has = first + k < stop
            pending, first, stop = pending[has], first[has], stop[has]
            if not pending.size:
                break
            cand = self._cell_faces[first + k]
            d = p[pending] - self.vertices[self.faces[cand, 0]]
            m = self._inverse[cand]
            l1 = m[:, 0] * d[:, 0] + m[:, 1] * d[:, 1]
            l2 = m[:, 2] * d[:, 0] + m[:, 3] * d[:, 1]
            l0 = 1.0 - l1 - l2
            hit = (l0 >= -_BARY_TOL) & (l1 >= -_BARY_TOL) & (l2 >= -_BARY_TOL)
            face[pending[hit]] = cand[hit]
            bary[pending[hit]] = np.stack([l0[hit], l1[hit], l2[hit]], axis=1)
            miss = ~hit
            pending, first, stop = pending[miss], first[miss], stop[miss]
            k += 1
        return face.reshape(xx.shape), bary.reshape(*xx.shape, 3)

    def candidate_pairs(self) -> NDArray[np.intp]:
        """``(k, 2)`` pairs ``i < j`` of triangles that share a bucket (superset of overlaps)."""
        sizes = np.diff(self._start)
        pairs = []
        for d in range(1, int(sizes.max(initial=0))):
            pos = np.flatnonzero(
                np.arange(self._cell_faces.size) + d < np.repeat(self._start[1:], sizes)
            )
            pairs.append(np.stack([self._cell_faces[pos], self._cell_faces[pos + d]], axis=1))
        if not pairs:
            return np.empty((0, 2), dtype=np.intp)
        both = np.sort(np.concatenate(pairs), axis=1)
        return np.asarray(np.unique(both, axis=0), dtype=np.intp)


@dataclass(frozen=True, slots=True)
class FoldOverReport:
    """Result of :func:`xy_fold_overs`.

    Parameters
    ----------
    n_inverted : int
        Triangles that are clockwise or degenerate in XY.
    overlapping_pairs : (k, 2) intp
        Pairs of (non-inverted) triangles whose XY interiors overlap.
    """

    n_inverted: int
    overlapping_pairs: NDArray[np.intp]

    @property
    def ok(self) -> bool:
        """Whether the XY projection is a valid planar triangulation (no fold-over)."""
        return self.n_inverted == 0 and self.overlapping_pairs.shape[0] == 0


def xy_fold_overs(vertices: ArrayLike, faces: ArrayLike) -> FoldOverReport:
    """Check that the XY projection of a mesh has no fold-over.

    Parameters
    ----------
    vertices : (v, 2) or (v, 3) array_like of float
    faces : (f, 3) array_like of int

    Returns
    -------
    FoldOverReport
        Inverted triangles, and overlapping pairs among the others (separating-axis test with a
        tolerance of 1e-9 of the mesh extent, so triangles that only touch do not count).
    """
    xy, f = _check_mesh(vertices, faces)
    area = xy_signed_areas(xy, f)
    good = np.flatnonzero(area > 0)
    if good.size == 0:
        return FoldOverReport(int(f.shape[0]), np.empty((0, 2), dtype=np.intp))
    locator = TriangleLocator(xy, f[good])
    pairs = locator.candidate_pairs()
    tol = _OVERLAP_TOL * float(np.ptp(xy, axis=0).max())
    tri = xy[f[good]]
    ta, tb = tri[pairs[:, 0]], tri[pairs[:, 1]]  # (k, 3, 2)
    separated = np.zeros(pairs.shape[0], dtype=bool)
    for t in (ta, tb):
        for e in range(3):
            edge = t[:, (e + 1) % 3] - t[:, e]
            axis = np.stack([-edge[:, 1], edge[:, 0]], axis=1)
            axis /= np.linalg.norm(axis, axis=1, keepdims=True)
            pa = np.einsum("kvd,kd->kv", ta, axis)
            pb = np.einsum("kvd,kd->kv", tb, axis)
            overlap = np.minimum(pa.max(axis=1), pb.max(axis=1)) - np.maximum(
                pa.min(axis=1), pb.min(axis=1)
            )
            separated |= overlap <= tol
    return FoldOverReport(int(f.shape[0] - good.size), good[pairs[~separated]])
