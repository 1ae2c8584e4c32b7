"""Point location on 2.5D meshes and the exact XY fold-over check."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

from fuzzyterrain.baselines.planar_mesh import TriangleLocator, xy_fold_overs, xy_signed_areas

SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [1.0, 1.0, 2.0], [0.0, 1.0, 1.0]])
SQUARE_FACES = np.array([[0, 1, 2], [0, 2, 3]])


def _ccw_delaunay(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    xy = np.random.default_rng(seed).uniform(-5.0, 5.0, (n, 2))
    tri = Delaunay(xy)
    faces = tri.simplices.copy()
    cw = xy_signed_areas(xy, faces) < 0
    faces[cw] = faces[cw][:, [0, 2, 1]]
    return xy, faces


def test_xy_signed_areas__counter_clockwise_is_positive() -> None:
    np.testing.assert_allclose(xy_signed_areas(SQUARE, SQUARE_FACES), [0.5, 0.5])
    np.testing.assert_allclose(xy_signed_areas(SQUARE, SQUARE_FACES[:, ::-1]), [-0.5, -0.5])


def test_triangle_locator__known_points_and_linear_interpolation() -> None:
    loc = TriangleLocator(SQUARE, SQUARE_FACES)
    x = np.array([0.9, 0.1, 0.5, 1.0, 0.0, 1.5, np.nan])
    y = np.array([0.1, 0.9, 0.5, 1.0, 0.0, 0.5, 0.5])
    face, bary = loc.locate(x, y)
    assert face.tolist() == [0, 1, 0, 0, 0, -1, -1]  # the diagonal goes to the lower index
    z = np.einsum("kv,kv->k", SQUARE[:, 2][SQUARE_FACES[face[:5]]], bary[:5])
    np.testing.assert_allclose(z, x[:5] + y[:5])  # z = x + y on both triangles
    np.testing.assert_allclose(bary[:5].sum(axis=1), 1.0)
    assert np.isnan(bary[5:]).all()


def test_triangle_locator__agrees_with_delaunay_find_simplex() -> None:
    xy, faces = _ccw_delaunay(400, seed=0)
    loc = TriangleLocator(xy, faces)
    q = np.random.default_rng(1).uniform(-6.0, 6.0, (20000, 2))
    face, _ = loc.locate(q[:, 0], q[:, 1])
    expected = Delaunay(xy).find_simplex(q)
    np.testing.assert_array_equal(face, expected)


def test_triangle_locator__keeps_the_shape_of_broadcast_input() -> None:
    loc = TriangleLocator(SQUARE, SQUARE_FACES)
    face, bary = loc.locate(np.full((2, 3), 0.5), 0.25)
    assert face.shape == (2, 3)
    assert bary.shape == (2, 3, 3)


def test_xy_fold_overs__a_valid_triangulation_passes() -> None:
    xy, faces = _ccw_delaunay(300, seed=2)
    report = xy_fold_overs(xy, faces)
    assert report.ok
    assert report.n_inverted == 0
    assert report.overlapping_pairs.shape == (0, 2)


def test_xy_fold_overs__finds_an_inverted_and_an_overlapping_triangle() -> None:
    xy, faces = _ccw_delaunay(100, seed=3)
    flipped = faces.copy()
    flipped[5] = flipped[5, ::-1]
    assert xy_fold_overs(xy, flipped).n_inverted == 1
    assert not xy_fold_overs(xy, flipped).ok
    extra_v = np.vstack([xy, [[-0.1, -0.1], [0.3, -0.1], [0.1, 0.3]]])
    extra_f = np.vstack([faces, [[100, 101, 102]]])  # a CCW triangle laid over others
    report = xy_fold_overs(extra_v, extra_f)
    assert report.n_inverted == 0
    assert report.overlapping_pairs.shape[0] >= 1
    assert np.all(report.overlapping_pairs.max(axis=1) == faces.shape[0])


def test_xy_fold_overs__touching_triangles_do_not_overlap() -> None:
    v = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 0.0], [1.0, 1.0]])
    f = np.array([[0, 1, 2], [1, 3, 4]])  # share only vertex 1
    assert xy_fold_overs(v, f).ok


@pytest.mark.parametrize(
    ("vertices", "faces", "match"),
    [
        (np.zeros((2, 3)), [[0, 1, 1]], r"shape \(v, 2\) or \(v, 3\) with v >= 3, got \(2, 3\)"),
        (np.full((3, 2), np.nan), [[0, 1, 2]], "vertices must be finite"),
        (SQUARE, [[0.0, 1.0, 2.0]], "faces must be an integer array of shape"),
        (SQUARE, np.zeros((0, 3), dtype=int), "with f >= 1"),
        (SQUARE, [[0, 1, 4]], r"faces must index vertices 0..3, got 0..4"),
    ],
)
def test_planar_mesh__rejects_bad_meshes(vertices: np.ndarray, faces: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        xy_signed_areas(vertices, faces)  # type: ignore[arg-type]


def test_triangle_locator__rejects_clockwise_faces() -> None:
    with pytest.raises(ValueError, match="counter-clockwise with positive XY area; 2 of 2 are not"):
        TriangleLocator(SQUARE, SQUARE_FACES[:, ::-1])
