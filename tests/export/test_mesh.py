"""Mesh export: PLY (read back with plyfile) and OBJ (own parser): counts on a crafted reliable
region, orientation, dropped vertices, bad input, atomicity."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from fuzzyterrain.export.grid import MapGrid, sample_grid
from fuzzyterrain.export.mesh import grid_mesh, write_mesh
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import MapFrame


def crafted_grid(n_x: int = 6, n_y: int = 5, step_m: float = 0.5) -> MapGrid:
    """Reliable block ix ∈ [1, 3], iy ∈ [1, 3] (3 × 3 nodes = 2 × 2 cells) plus an isolated
    reliable node (5, 0) that belongs to no reliable cell; elevation 0.1·x − 0.2·y − 1."""
    x = np.asarray(-1.0 + step_m * np.arange(n_x), dtype=np.float64)
    y = np.asarray(0.5 + step_m * np.arange(n_y), dtype=np.float64)
    X, Y = np.meshgrid(x, y, indexing="ij")
    ix, iy = np.meshgrid(np.arange(n_x), np.arange(n_y), indexing="ij")
    z = 0.1 * X - 0.2 * Y - 1.0
    reliable = ((ix >= 1) & (ix <= 3) & (iy >= 1) & (iy <= 3)) | ((ix == 5) & (iy == 0))
    v = np.where(reliable, 0.8, 0.02) + 0.001 * ix
    return MapGrid(x, y, z, v, np.where(reliable, z, np.nan), step_m)


def face_normals(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> NDArray[np.float64]:
    tri = vertices[faces]
    return np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])


def read_obj(path: Path) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    vertices, faces = [], []
    for line in path.read_text(encoding="ascii").splitlines():
        if line.startswith("v "):
            vertices.append([float(t) for t in line.split()[1:]])
        elif line.startswith("f "):
            faces.append([int(t) - 1 for t in line.split()[1:]])
        else:
            assert line.startswith("#"), line
    return np.array(vertices, dtype=np.float64).reshape(-1, 3), np.array(faces).reshape(-1, 3)


def test_grid_mesh__crafted_region_counts_and_orientation() -> None:
    grid = crafted_grid()
    mesh = grid_mesh(grid)
    assert mesh.faces.shape == (8, 3)  # 2 × 2 reliable cells, two triangles each
    assert mesh.vertices_m.shape == (9, 3)  # the isolated node (5, 0) is dropped
    assert np.all(np.isfinite(mesh.vertices_m))
    assert np.all(face_normals(mesh.vertices_m, mesh.faces)[:, 2] > 0)
    assert set(np.unique(mesh.faces)) == set(range(9))
    expected_xy = {(x, y) for x in grid.x_m[1:4] for y in grid.y_m[1:4]}
    assert {(float(x), float(y)) for x, y, _ in mesh.vertices_m} == expected_xy
    x, y, z = mesh.vertices_m.T
    np.testing.assert_allclose(z, 0.1 * x - 0.2 * y - 1.0, atol=1e-12)
    np.testing.assert_allclose(mesh.reliability, 0.8 + 0.001 * ((x + 1.0) / 0.5), atol=1e-12)


def test_write_mesh__ply_keeps_utm_coordinates_exact(tmp_path: Path) -> None:
    """Was: float32 vertices rounded a northing of 4.9e6 m to 0.5 m steps (a 0.1 m grid's rows
    collapsed)."""
    plyfile = pytest.importorskip("plyfile", reason="the PLY round trip reads with plyfile")
    g = crafted_grid(step_m=0.1)
    grid = MapGrid(
        g.x_m + 515_386.0,
        g.y_m + 4_918_362.0,
        g.elevation_m,
        g.reliability,
        g.masked_elevation_m,
        0.1,
    )
    write_mesh(tmp_path / "map.ply", grid)
    vertex = plyfile.PlyData.read(str(tmp_path / "map.ply"))["vertex"].data
    got = np.column_stack([vertex["x"], vertex["y"], vertex["z"]])
    np.testing.assert_array_equal(got, grid_mesh(grid).vertices_m)


def test_grid_mesh__unmasked_covers_every_cell() -> None:
    mesh = grid_mesh(crafted_grid(), masked=False)
    assert mesh.faces.shape == (2 * 5 * 4, 3) and mesh.vertices_m.shape == (30, 3)
    assert np.all(face_normals(mesh.vertices_m, mesh.faces)[:, 2] > 0)


def test_write_mesh__ply_round_trip_with_plyfile(tmp_path: Path) -> None:
    plyfile = pytest.importorskip("plyfile", reason="the PLY round trip reads with plyfile")
    grid = crafted_grid()
    path = write_mesh(tmp_path / "map.ply", grid)
    ply = plyfile.PlyData.read(str(path))
    assert not ply.text and ply.byte_order == "<"
    vertex = ply["vertex"].data
    assert len(vertex) == 9 and len(ply["face"].data) == 8
    assert {"x", "y", "z", "reliability", "quality"} <= set(vertex.dtype.names)
    vertices = np.column_stack([vertex["x"], vertex["y"], vertex["z"]]).astype(np.float64)
    faces = np.vstack(ply["face"].data["vertex_indices"]).astype(np.int64)
    assert np.all(np.isfinite(vertices))
    assert np.all(face_normals(vertices, faces)[:, 2] > 0)
    mesh = grid_mesh(grid)
    np.testing.assert_array_equal(vertices, mesh.vertices_m)  # double x, y, z
    np.testing.assert_array_equal(faces, mesh.faces)
    np.testing.assert_allclose(vertex["reliability"], mesh.reliability, atol=1e-7)
    np.testing.assert_array_equal(vertex["quality"], vertex["reliability"])
    assert [p.name for p in tmp_path.iterdir()] == ["map.ply"]


def test_write_mesh__obj_round_trip(tmp_path: Path) -> None:
    grid = crafted_grid()
    vertices, faces = read_obj(write_mesh(tmp_path / "map.OBJ", grid))
    mesh = grid_mesh(grid)
    assert vertices.shape == (9, 3) and faces.shape == (8, 3)
    assert faces.min() == 0 and faces.max() == 8
    np.testing.assert_allclose(vertices, mesh.vertices_m, atol=1e-6)
    np.testing.assert_array_equal(faces, mesh.faces)
    assert np.all(face_normals(vertices, faces)[:, 2] > 0)


def test_write_mesh__fitted_map_vertices_lie_on_the_masked_surface(tmp_path: Path) -> None:
    part = UnevenPartition.geometric()
    rng = np.random.default_rng(1)
    h = SugenoSurface(part, rng.normal(-1, 0.1, part.shape))
    v = SugenoSurface(part, rng.uniform(0, 1, part.shape))
    fuzzy_map = FuzzyElevationMap(h, v, v_min=0.3)
    grid = sample_grid(fuzzy_map, step_m=0.25)
    vertices, faces = read_obj(write_mesh(tmp_path / "map.obj", grid))
    assert 0 < faces.shape[0] < 2 * (grid.x_m.size - 1) * (grid.y_m.size - 1)
    z = fuzzy_map.masked_elevation(vertices[:, 0], vertices[:, 1])
    assert np.all(np.isfinite(z))  # every vertex is reliable
    np.testing.assert_allclose(vertices[:, 2], z, atol=1e-6)
    assert np.all(face_normals(vertices, faces)[:, 2] > 0)


def test_write_mesh__no_reliable_cell_gives_an_empty_valid_mesh(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    g = crafted_grid()
    none = MapGrid(
        g.x_m, g.y_m, g.elevation_m, g.reliability, np.full_like(g.elevation_m, np.nan), g.step_m
    )
    with caplog.at_level(logging.WARNING, logger="fuzzyterrain.export.mesh"):
        vertices, faces = read_obj(write_mesh(tmp_path / "map.obj", none))
    assert vertices.shape == (0, 3) and faces.shape == (0, 3)
    assert "no grid cell is reliable" in caplog.text
    plyfile = pytest.importorskip("plyfile", reason="the PLY check reads with plyfile")
    ply = plyfile.PlyData.read(str(write_mesh(tmp_path / "map.ply", none)))
    assert len(ply["vertex"].data) == 0 and len(ply["face"].data) == 0


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"path": "map.stl"}, ValueError, r"must end in one of \['.ply', '.obj'\]"),
        ({"path": "missing/map.ply"}, FileNotFoundError, "does not exist"),
        ({"path": ""}, ValueError, "path must not be empty"),
        ({"grid": None}, TypeError, "grid must be a MapGrid"),
        ({"masked": "yes"}, TypeError, "masked must be True or False"),
    ],
)
def test_write_mesh__rejects_bad_arguments(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    kwargs: dict[str, object],
    error: type,
    match: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    args: dict[str, object] = {"path": "map.ply", "grid": crafted_grid(), "masked": True}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        write_mesh(args["path"], args["grid"], masked=args["masked"])  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["map.ply", "map.obj"])
def test_write_mesh__failure_leaves_no_partial_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str
) -> None:
    import fuzzyterrain.export.mesh as mesh_module

    path = tmp_path / name
    path.write_bytes(b"previous content")

    def failing_savetxt(fh: object, *args: object, **kwargs: object) -> None:
        fh.write(b"v 0 0 0\n")  # type: ignore[attr-defined]  # half a file, then the disk fails
        raise OSError("simulated disk full")

    def failing_tobytes_writer(fh: object, *args: object) -> None:
        fh.write(b"ply\nformat binary_little_endian 1.0\n")  # type: ignore[attr-defined]
        raise OSError("simulated disk full")

    monkeypatch.setattr(np, "savetxt", failing_savetxt)
    monkeypatch.setattr(mesh_module, "_write_ply", failing_tobytes_writer)
    with pytest.raises(OSError, match="simulated disk full"):
        write_mesh(path, crafted_grid())
    assert [p.name for p in tmp_path.iterdir()] == [name]
    assert path.read_bytes() == b"previous content"


def _rep103_frame() -> MapFrame:
    """A REP-103 frame with a general rotation and a UTM-size translation: the longest numbers."""
    c, s_ = np.cos(0.7), np.sin(0.7)
    turn = np.array(
        [
            [-s_, -c, 0.0, 512345.678901],
            [c, -s_, 0.0, 4918345.123457],
            [0, 0, 1, 301.25],
            [0, 0, 0, 1],
        ]
    )
    return MapFrame(
        convention="rep103",
        frame_id="odom",
        origin="transform",
        scanner_origin_m=[0.123456789, -7.654321, 1.2],
        map_from_input=turn,
    )


def _frame_from_comments(lines: list[str]) -> dict[str, str]:
    keys = ("convention", "origin", "frame_id", "scanner_origin_m", "map_from_input row")
    return {k: v for k, _, v in (line.partition(": ") for line in lines) if k.startswith(keys)}


def test_write_mesh__ply_and_obj_record_the_frame(tmp_path: Path) -> None:
    """The frame actually used (convention, transform, origin) is in both meshes' headers, in
    lines short enough for MeshLab (its PLY reader holds 510 bytes a line: a one-line JSON of
    this frame took 570-640 and MeshLab refused the file)."""
    plyfile = pytest.importorskip("plyfile", reason="the PLY header is read with plyfile")
    frame = _rep103_frame()
    g = crafted_grid()
    grid = MapGrid(
        g.x_m, g.y_m, g.elevation_m, g.reliability, g.masked_elevation_m, 0.5, frame=frame
    )
    ply_path = write_mesh(tmp_path / "map.ply", grid)
    obj_path = write_mesh(tmp_path / "map.obj", grid)
    header = ply_path.read_bytes().split(b"end_header")[0].splitlines()
    assert max(len(line) for line in header) < 200
    comments = plyfile.PlyData.read(str(ply_path)).comments
    head = [
        h.removeprefix("# ")
        for h in obj_path.read_text(encoding="ascii").splitlines()
        if h[0] == "#"
    ]
    for lines in (comments, head):
        recorded = _frame_from_comments(lines)
        assert f"frame: {frame.description}" in lines
        assert (recorded["convention"], recorded["origin"], json.loads(recorded["frame_id"])) == (
            "rep103",
            "transform",
            "odom",
        )
        got = np.array([recorded[f"map_from_input row {i}"].split() for i in range(4)], float)
        np.testing.assert_array_equal(got, frame.map_from_input)  # 17 digits: exact
        origin = np.array(recorded["scanner_origin_m"].split(), float)
        np.testing.assert_array_equal(origin, frame.scanner_origin_m)
    pymeshlab = pytest.importorskip("pymeshlab", reason="MeshLab's own reader (the mesh extra)")
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(ply_path))
    assert ms.current_mesh().vertex_number() == 9
