"""QSlim baseline: preprocessing, decimation targets, no XY fold-over, elevation, failures."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.baselines import qslim
from fuzzyterrain.baselines.planar_mesh import xy_fold_overs, xy_signed_areas
from fuzzyterrain.baselines.qslim import QSlimMesh, delaunay_mesh, fit_qslim
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.subsample.gridmax import grid_max_subsample

pytest.importorskip("pymeshlab")


def _terrain(n: int, seed: int, *, obstacle: bool = False) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-10.0, 10.0, n)
    y = rng.uniform(0.0, 10.0, n)
    z = 0.3 * np.sin(0.5 * x + seed) + 0.2 * np.cos(0.7 * y) + rng.normal(0.0, 0.02, n)
    if obstacle:  # a person-sized cylinder close to the sensor
        z = np.where(np.hypot(x - 0.05, y - 2.94) < 0.25, 1.7, z)
    return np.column_stack([x, y, z])


@pytest.fixture(scope="module")
def scene() -> np.ndarray:
    return _terrain(120_000, seed=0, obstacle=True)


@pytest.fixture(scope="module", params=[1000, 100])
def mesh(request: pytest.FixtureRequest, scene: np.ndarray) -> QSlimMesh:
    return fit_qslim(scene, n_faces=request.param)


def test_fit_qslim__reaches_the_target_and_counts_parameters(mesh: QSlimMesh) -> None:
    assert mesh.n_target_faces - 5 <= mesh.n_faces <= mesh.n_target_faces
    assert mesh.n_parameters == 3 * mesh.n_vertices + 3 * mesh.n_faces
    assert mesh.n_grid_points > 15_000
    assert mesh.preprocess_time_s > 0
    assert mesh.decimate_time_s > 0
    assert mesh.fit_time_s == mesh.preprocess_time_s + mesh.decimate_time_s


def test_fit_qslim__has_no_fold_over_in_xy(mesh: QSlimMesh) -> None:
    assert np.all(xy_signed_areas(mesh.vertices_m, mesh.faces) > 0)
    assert xy_fold_overs(mesh.vertices_m, mesh.faces).ok
    # Independent sampled check: no sample point lies strictly inside two projected triangles.
    tri = mesh.vertices_m[mesh.faces][:, :, :2]
    q = np.random.default_rng(0).uniform([-10, 0], [10, 10], (4000, 2))
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    d = q[:, None, :] - tri[None, :, 0]
    l1 = (d[..., 0] * e2[:, 1] - d[..., 1] * e2[:, 0]) / det
    l2 = (e1[:, 0] * d[..., 1] - e1[:, 1] * d[..., 0]) / det
    inside = (l1 > 1e-9) & (l2 > 1e-9) & (1 - l1 - l2 > 1e-9)
    assert inside.sum(axis=1).max() <= 1


def test_fit_qslim__preserves_the_boundary(mesh: QSlimMesh, scene: np.ndarray) -> None:
    grid = grid_max_subsample(scene).points_m
    hull_area = xy_signed_areas(grid, delaunay_mesh(grid)).sum()
    assert mesh.footprint_area_m2 == pytest.approx(hull_area, rel=1e-3)


def _barycentric_elevation(mesh: QSlimMesh, q: np.ndarray) -> np.ndarray:
    """Brute force over every face: z interpolated in the face whose XY holds the point, or NaN."""
    tri = mesh.vertices_m[mesh.faces]
    e1, e2 = tri[:, 1, :2] - tri[:, 0, :2], tri[:, 2, :2] - tri[:, 0, :2]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    d = q[:, None, :] - tri[None, :, 0, :2]
    l1 = (d[..., 0] * e2[:, 1] - d[..., 1] * e2[:, 0]) / det
    l2 = (e1[:, 0] * d[..., 1] - e1[:, 1] * d[..., 0]) / det
    hit = (l1 >= 0) & (l2 >= 0) & (l1 + l2 <= 1)
    z = (1 - l1 - l2) * tri[:, 0, 2] + l1 * tri[:, 1, 2] + l2 * tri[:, 2, 2]
    first = np.argmax(hit, axis=1)
    rows = np.arange(q.shape[0])
    return np.where(hit.any(axis=1), z[rows, first], np.nan)


def test_fit_qslim__elevation_is_the_linear_interpolation_on_its_triangles(
    mesh: QSlimMesh, scene: np.ndarray
) -> None:
    """Against a brute-force barycentric interpolation on every face of the mesh, to 1e-9 m.

    Fails with the barycentric weights permuted, a wrong containing triangle, or the points of
    face 0 flagged outside. The RMSE against the scene (measured 0.035 m for 1000 faces,
    0.075 m for 100; noise 0.02 m) must fall as faces are added.
    """
    centroids = mesh.vertices_m[mesh.faces].mean(axis=1)[:, :2]  # every face is hit
    q = np.vstack(
        [np.random.default_rng(3).uniform([-10.0, 0.0], [10.0, 10.0], (3000, 2)), centroids]
    )
    z, inside = mesh.elevation(q[:, 0], q[:, 1])
    expected = _barycentric_elevation(mesh, q)
    np.testing.assert_array_equal(inside, np.isfinite(expected))
    assert inside.mean() > 0.99
    np.testing.assert_allclose(z[inside], expected[inside], rtol=0, atol=1e-9)
    assert np.isnan(z[~inside]).all()
    zs, ins = mesh.elevation(scene[:, 0], scene[:, 1])
    rmse = np.sqrt(np.mean((zs[ins] - scene[ins, 2]) ** 2))
    assert 0.02 < rmse < (0.05 if mesh.n_target_faces == 1000 else 0.1)
    zo, io = mesh.elevation([50.0, 0.0], [5.0, -1.0])
    assert not io.any()
    assert np.isnan(zo).all()


def test_fit_qslim__a_plane_is_exact() -> None:
    pts = _terrain(40_000, seed=1)
    pts[:, 2] = 0.3 + 0.1 * pts[:, 0] - 0.05 * pts[:, 1]
    mesh = fit_qslim(pts, n_faces=100)
    z, inside = mesh.elevation(pts[:, 0], pts[:, 1])
    np.testing.assert_allclose(z[inside], pts[inside, 2], atol=1e-6)


def test_fit_qslim__retries_with_compressed_z_when_the_result_folds(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    real = qslim._decimate
    scales: list[float] = []

    def folding_at_full_scale(
        v: np.ndarray, f: np.ndarray, n: int, z_scale: float
    ) -> tuple[np.ndarray, np.ndarray]:
        scales.append(z_scale)
        out_v, out_f = real(v, f, n, z_scale)
        if z_scale == 1.0:
            out_f = out_f.copy()
            out_f[0] = out_f[0, ::-1]
        return out_v, out_f

    monkeypatch.setattr(qslim, "_decimate", folding_at_full_scale)
    mesh = fit_qslim(_terrain(30_000, seed=2), n_faces=100)
    assert scales == [1.0, 0.1]
    assert mesh.quadric_z_scale == 0.1 and mesh.retries == 1


def test_fit_qslim__records_the_requested_scale_when_it_needs_no_retry() -> None:
    mesh = fit_qslim(_terrain(30_000, seed=2), n_faces=100, quadric_z_scale=0.1)
    assert mesh.quadric_z_scale == 0.1 and mesh.retries == 0


def test_fit_qslim__repeated_scales_are_exact_decimals(monkeypatch: pytest.MonkeyPatch) -> None:
    real = qslim._decimate
    scales: list[float] = []

    def folding_above_a_hundredth(
        v: np.ndarray, f: np.ndarray, n: int, z_scale: float
    ) -> tuple[np.ndarray, np.ndarray]:
        scales.append(z_scale)
        out_v, out_f = real(v, f, n, z_scale)
        return (out_v, out_f) if z_scale <= 0.01 else (out_v, out_f[:, ::-1].copy())

    monkeypatch.setattr(qslim, "_decimate", folding_above_a_hundredth)
    mesh = fit_qslim(_terrain(30_000, seed=2), n_faces=100, quadric_z_scale=0.1)
    assert scales == [0.1, 0.01]  # not 0.010000000000000002, which would print as such
    assert mesh.quadric_z_scale == 0.01 and mesh.retries == 1


def test_fit_qslim__raises_when_every_scale_folds(monkeypatch: pytest.MonkeyPatch) -> None:
    def always_folded(
        v: np.ndarray, f: np.ndarray, n: int, z_scale: float
    ) -> tuple[np.ndarray, np.ndarray]:
        return v, f[:, ::-1].copy()

    monkeypatch.setattr(qslim, "_decimate", always_folded)
    with pytest.raises(TrainingError, match=r"folds over in XY even with z scaled by 0\.001"):
        fit_qslim(_terrain(5000, seed=3), n_faces=100)


def test_delaunay_mesh__is_counter_clockwise_and_rejects_degenerate_input() -> None:
    pts = _terrain(500, seed=4)
    faces = delaunay_mesh(pts)
    assert np.all(xy_signed_areas(pts, faces) > 0)
    with pytest.raises(TrainingError, match="at least 3 grid-max points, got 2"):
        delaunay_mesh(pts[:2])
    line = np.column_stack([np.arange(5.0), np.zeros(5), np.zeros(5)])
    with pytest.raises(TrainingError, match="cannot triangulate 5 grid-max points"):
        delaunay_mesh(line)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"n_faces": 1}, ValueError, "n_faces must be an integer >= 2, got 1"),
        ({"n_faces": 100.0}, ValueError, "n_faces must be an integer >= 2, got 100.0"),
        ({"quadric_z_scale": 0.0}, ValueError, r"quadric_z_scale must be a number in \(0, 1\]"),
        ({"quadric_z_scale": 2.0}, ValueError, r"in \(0, 1\], got 2.0"),
        ({"cell_m": -0.1}, ValueError, "cell_m must be a finite number > 0, got -0.1"),
    ],
)
def test_fit_qslim__rejects_bad_options(
    kwargs: dict[str, object], error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        fit_qslim(_terrain(100, seed=5), **kwargs)  # type: ignore[arg-type]


def test_fit_qslim__rejects_too_few_points() -> None:
    with pytest.raises(TrainingError, match="at least 3 grid-max points, got 1"):
        fit_qslim([[0.0, 1.0, 0.0], [50.0, 1.0, 0.0]])


def test_qslim_mesh__validates_its_arrays() -> None:
    v = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    common = {
        "n_target_faces": 1,
        "n_grid_points": 3,
        "quadric_z_scale": 1.0,
        "preprocess_time_s": 0.0,
        "decimate_time_s": 0.0,
    }
    with pytest.raises(ValueError, match=r"vertices_m must have shape \(v, 3\), got \(3, 2\)"):
        QSlimMesh(vertices_m=v[:, :2], faces=np.array([[0, 1, 2]]), **common)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="counter-clockwise"):
        QSlimMesh(vertices_m=v, faces=np.array([[0, 2, 1]]), **common)  # type: ignore[arg-type]
    mesh = QSlimMesh(vertices_m=v, faces=np.array([[0, 1, 2]]), **common)  # type: ignore[arg-type]
    assert mesh.n_parameters == 12
    with pytest.raises(ValueError, match="read-only"):
        mesh.vertices_m[0, 0] = 1.0
