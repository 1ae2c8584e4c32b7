"""``map.ply`` / ``map.obj``: the (masked) fuzzy surface as a triangle mesh on the grid nodes.

- Vertices: the grid nodes ``(x, y, H(x, y))`` in the map frame (X right, Y forward, Z up; metres;
  the origin is in the ``frame`` comment) that some face uses; nodes used by no face are dropped.
- Frame: header comments (PLY ``comment``, OBJ ``#``) ``frame:`` (in words), ``convention:``,
  ``origin:``, ``frame_id:`` (a JSON string), ``scanner_origin_m:`` and ``map_from_input row
  0..3:`` (numbers to 17 digits), each line short enough for MeshLab's reader (< 510 bytes).
- Faces: two triangles per grid cell whose four corners have a finite masked elevation (reliable,
  ``V >= v_min``; with ``masked=False``: a finite elevation). Cell ``(ix, iy)`` with corners
  ``a = (ix, iy)``, ``b = (ix+1, iy)``, ``c = (ix+1, iy+1)``, ``d = (ix, iy+1)`` gives ``(a, b, c)``
  and ``(a, c, d)``: counter-clockwise seen from +Z, so every face normal points up.
- PLY: ``binary_little_endian 1.0``; vertex properties ``float x, y, z, reliability, quality``
  (``quality`` repeats the reliability under the name MeshLab colours by), then one ``float``
  property per extra layer of the grid, named as the layer (a ``comment layer`` line gives its
  unit); faces ``list uchar int vertex_indices``. OBJ: text ``v x y z`` and 1-based ``f i j k``
  lines (OBJ has no per-vertex scalar, so it carries no reliability).

Both writers are our own (a few lines of numpy); no mesh library is needed.
"""

from __future__ import annotations

import json
import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import boolean
from fuzzyterrain._files import shown_path
from fuzzyterrain.export._common import atomic_file, check_path
from fuzzyterrain.export.grid import MapGrid, check_grid
from fuzzyterrain.mapping.frame import MapFrame

__all__ = ["MESH_SUFFIXES", "GridMesh", "grid_mesh", "write_mesh"]

logger = logging.getLogger(__name__)

MESH_SUFFIXES = (".ply", ".obj")

_PLY_VERTEX_NAMES = ("x", "y", "z", "reliability", "quality")
_PLY_XYZ = ("x", "y", "z")  # double: float32 would round a UTM northing (4.9e6 m) to 0.5 m
_PLY_FACE = np.dtype([("n", "u1"), ("vertex_indices", "<i4", (3,))])


@dataclass(frozen=True, slots=True, eq=False)
class GridMesh:
    """A triangle mesh on grid nodes.

    Attributes
    ----------
    vertices_m : (n_vertices, 3) float64
        ``x, y, z`` in the map frame, metres.
    reliability : (n_vertices,) float64
        ``V`` at each vertex, in ``[0, 1]``.
    faces : (n_faces, 3) int64
        Vertex indices (0-based), counter-clockwise seen from +Z.
    extra : tuple of (name, unit, (n_vertices,) float64)
        The grid's extra layers at each vertex.
    frame : str
        The map frame in words.
    frame_lines : tuple of str
        The frame actually used, one short ``key: value`` line each (``convention``,
        ``origin``, ``frame_id``, ``scanner_origin_m``, the four rows of ``map_from_input``),
        written as header comments.
    """

    vertices_m: NDArray[np.float64]
    reliability: NDArray[np.float64]
    faces: NDArray[np.int64]
    extra: tuple[tuple[str, str, NDArray[np.float64]], ...] = ()
    frame: str = ""
    frame_lines: tuple[str, ...] = ()


def grid_mesh(grid: MapGrid, *, masked: bool = True) -> GridMesh:
    """Triangulate the grid (rules in the module docstring).

    Parameters
    ----------
    grid : MapGrid
        The sampled map; arrays ``(n_x, n_y)``.
    masked : bool
        Keep only cells whose four corners are reliable (masked elevation finite); with ``False``
        every cell whose corners have a finite elevation.

    Returns
    -------
    GridMesh
        ``n_faces = 2 × (kept cells)``; empty arrays when no cell is kept.
    """
    check_grid(grid)
    masked = boolean("masked", masked)
    z = np.asarray(grid.masked_elevation_m if masked else grid.elevation_m, dtype=np.float64)
    n_x, n_y = z.shape
    ok = np.isfinite(z)
    keep = ok[:-1, :-1] & ok[1:, :-1] & ok[1:, 1:] & ok[:-1, 1:]
    node = np.arange(n_x * n_y, dtype=np.int64).reshape(n_x, n_y)  # node id = ix * n_y + iy
    a, b = node[:-1, :-1][keep], node[1:, :-1][keep]
    c, d = node[1:, 1:][keep], node[:-1, 1:][keep]
    faces = np.stack([np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)], axis=1)
    faces = faces.reshape(-1, 3)
    used = np.unique(faces)
    remap = np.full(n_x * n_y, -1, dtype=np.int64)
    remap[used] = np.arange(used.size, dtype=np.int64)
    ix, iy = np.divmod(used, n_y)
    vertices = np.column_stack([grid.x_m[ix], grid.y_m[iy], z.ravel()[used]])

    def at_vertices(values: NDArray[np.float64]) -> NDArray[np.float64]:
        out: NDArray[np.float64] = np.asarray(values, dtype=np.float64).ravel()[used]
        return out

    extra = tuple((g.name, g.unit, at_vertices(g.values)) for g in grid.extra)
    return GridMesh(
        vertices.astype(np.float64),
        at_vertices(grid.reliability),
        remap[faces],
        extra,
        grid.frame.description,
        _frame_lines(grid.frame),
    )


def _frame_lines(frame: MapFrame) -> tuple[str, ...]:
    """The frame as short ``key: value`` lines for a mesh header: each well under the 510 bytes
    a line of MeshLab's PLY reader holds (a one-line JSON of a real transform took 570-640)."""
    matrix = frame.map_from_input
    return (
        f"convention: {frame.convention}",
        f"origin: {frame.origin}",
        f"frame_id: {json.dumps(frame.frame_id)}",  # quoted, escaped: one ASCII line
        "scanner_origin_m: " + " ".join(f"{v:.17g}" for v in frame.scanner_origin_m),
        *(f"map_from_input row {i}: " + " ".join(f"{v:.17g}" for v in matrix[i]) for i in range(4)),
    )


def _ply_header(mesh: GridMesh, names: tuple[str, ...], n_faces: int, masked: bool) -> bytes:
    kept = "reliable (masked elevation finite)" if masked else "with a finite elevation"
    lines = [
        "ply",
        "format binary_little_endian 1.0",
        "comment fuzzyterrain fuzzy elevation map mesh",
        f"comment frame: {mesh.frame}",
        *(f"comment {line}" for line in mesh.frame_lines),
        f"comment faces: grid cells whose four corners are {kept}",
        "comment reliability: V in [0, 1]; quality: the same values (for MeshLab)",
        *(f"comment layer {name}: unit {unit or '1'}" for name, unit, _ in mesh.extra),
        f"element vertex {mesh.vertices_m.shape[0]}",
        *(f"property {'double' if name in _PLY_XYZ else 'float'} {name}" for name in names),
        f"element face {n_faces}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    return ("\n".join(lines) + "\n").encode("ascii")


def _write_ply(fh: BinaryIO, mesh: GridMesh, masked: bool) -> None:
    names = (*_PLY_VERTEX_NAMES, *(name for name, _, _ in mesh.extra))
    kinds = [(name, "<f8" if name in _PLY_XYZ else "<f4") for name in names]
    vertices = np.empty(mesh.vertices_m.shape[0], dtype=kinds)
    for k, name in enumerate(("x", "y", "z")):
        vertices[name] = mesh.vertices_m[:, k]
    vertices["reliability"] = mesh.reliability
    vertices["quality"] = mesh.reliability
    for name, _, values in mesh.extra:
        vertices[name] = values
    faces = np.empty(mesh.faces.shape[0], dtype=_PLY_FACE)
    faces["n"] = 3
    faces["vertex_indices"] = mesh.faces
    fh.write(_ply_header(mesh, names, faces.size, masked))
    fh.write(vertices.tobytes())
    fh.write(faces.tobytes())


def _write_obj(fh: BinaryIO, mesh: GridMesh, masked: bool) -> None:
    kept = "reliable (masked elevation finite)" if masked else "with a finite elevation"
    head = (
        "# fuzzyterrain fuzzy elevation map mesh\n"
        f"# frame: {mesh.frame}\n"
        + "".join(f"# {line}\n" for line in mesh.frame_lines)
        + f"# faces: grid cells whose four corners are {kept}\n"
        f"# {mesh.vertices_m.shape[0]} vertices, {mesh.faces.shape[0]} faces\n"
    )
    fh.write(head.encode("ascii"))
    np.savetxt(fh, mesh.vertices_m, fmt="v %.6f %.6f %.6f")
    np.savetxt(fh, mesh.faces + 1, fmt="f %d %d %d")


def write_mesh(path: str | os.PathLike[str], grid: MapGrid, *, masked: bool = True) -> Path:
    """Write the grid's surface as a PLY (binary) or OBJ (text) mesh, chosen by the suffix.

    Written to a temporary name in the same folder and renamed into place (no partial file on
    error); an existing file at ``path`` is replaced. A grid without any kept cell gives a valid
    mesh with no vertex and no face (and a logged warning).

    Parameters
    ----------
    path : path-like
        Destination ending in ``.ply`` or ``.obj``; its folder must exist.
    grid : MapGrid
        The sampled map; arrays ``(n_x, n_y)``.
    masked : bool
        Mesh only the reliable region (default) or the whole defined surface.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    TypeError
        If ``grid`` is not a :class:`MapGrid` or ``masked`` not a bool.
    ValueError
        If the suffix is not ``.ply``/``.obj`` or the grid is irregular.
    FileNotFoundError
        If the destination folder does not exist.
    OutputWriteError
        If the disk is full or another I/O error stops the write (nothing is left behind).
    """
    p = check_path(path, MESH_SUFFIXES, "mesh")
    mesh = grid_mesh(grid, masked=masked)
    if mesh.faces.shape[0] == 0:
        kept = "reliable" if masked else "defined"
        logger.warning("%s: no grid cell is %s; writing an empty mesh.", shown_path(p), kept)
    writer = _write_ply if p.suffix.lower() == ".ply" else _write_obj
    with atomic_file(p) as tmp, open(tmp, "wb") as fh:
        writer(fh, mesh, masked)
    return p
