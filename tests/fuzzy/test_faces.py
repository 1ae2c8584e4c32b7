"""Steep faces left out of the ground fit (``fuzzy.faces``; issue 9's wall check on tradr2024)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from fuzzyterrain.errors import FitWarning
from fuzzyterrain.fuzzy.faces import fit_off_faces, point_slopes, steepest_in_cells
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import fit_ground
from fuzzyterrain.fuzzy.sugeno import SugenoSurface

PART = UnevenPartition.geometric(k=4, r=1.3, u_max_m=10.0)
FACE_DEG = 50.0


def _neq(pts: NDArray[np.float64]) -> NormalEquations:
    return NormalEquations.from_points(PART, pts[:, 0], pts[:, 1], pts[:, 2])


def _ground_and_face(seed: int = 0) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Noisy ground z = 0 for y < 6 m, then only a 50° face (no return under it) beyond."""
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-10, 10, 20000), rng.uniform(0, 10, 20000)
    face = y > 6.0
    z = np.where(face, np.tan(np.radians(FACE_DEG)) * (y - 6.0), 0.0) + rng.normal(0, 0.01, x.size)
    return np.column_stack([x, y, z]), face


def test_point_slopes__equal_the_analytic_gradient() -> None:
    """Oracle ``SugenoSurface.gradient`` at random points of a random surface. Catches the
    memberships of x and y swapped, the peak spacings swapped, or a slope from one component."""
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(-10, 10, 500), rng.uniform(0, 10, 500), np.zeros(500)])
    a = rng.normal(0.0, 2.0, PART.shape)
    gx, gy = SugenoSurface(PART, a).gradient(pts[:, 0], pts[:, 1])
    got = point_slopes(_neq(pts).design, PART, a)  # type: ignore[arg-type]
    np.testing.assert_allclose(got, np.hypot(gx, gy), rtol=1e-12, atol=1e-12)


def test_steepest_in_cells__is_the_largest_slope_of_each_cell() -> None:
    """Oracle: ``SugenoSurface.gradient`` at the four corners of every cell (just inside it) and
    at random points within it. Catches an edge difference paired with the wrong corner, the
    spacings swapped, or a mean instead of the maximum."""
    rng = np.random.default_rng(4)
    a = rng.normal(0.0, 2.0, PART.shape)
    surf = SugenoSurface(PART, a)
    got = steepest_in_cells(PART, a)
    px, py = PART.x.peaks_m, PART.y.peaks_m
    assert got.shape == (px.size - 1, py.size - 1)
    eps = 1e-9
    for i in range(px.size - 1):
        for j in range(py.size - 1):
            cx = np.array([px[i] + eps, px[i + 1] - eps])
            cy = np.array([py[j] + eps, py[j + 1] - eps])
            X, Y = np.meshgrid(cx, cy)
            gx, gy = surf.gradient(X, Y)
            assert got[i, j] == pytest.approx(np.hypot(gx, gy).max(), rel=1e-6)
            ux, uy = rng.uniform(px[i], px[i + 1], 50), rng.uniform(py[j], py[j + 1], 50)
            gx, gy = surf.gradient(ux, uy)
            assert np.hypot(gx, gy).max() <= got[i, j] * (1 + 1e-12)


def test_fit_off_faces__the_ground_goes_under_a_face_whose_foot_is_hidden() -> None:
    """The robust fit rests on the face (its lowest returns get full weight); without the face's
    points the ground's smoothing prior carries ``H`` on at the ground's level and the face
    becomes obstacles. Catches no refit, a refit that keeps the face's weights, and a limit in
    radians (``tan(40 rad) < 0``: every point steep)."""
    pts, face = _ground_and_face()
    eq = _neq(pts)
    ground = fit_ground(eq, smoothing=1e-3)
    X, Y = np.meshgrid(np.linspace(-9, 9, 19), [8.0, 9.5], indexing="ij")
    assert SugenoSurface(PART, ground.consequents)(X, Y).min() > 1.5  # measured: on the face
    off = fit_off_faces(eq, ground, max_slope_deg=40.0, smoothing=1e-3)
    h = SugenoSurface(PART, off.consequents)
    assert np.abs(h(X, Y)).max() < 0.1  # the ground's level carried on under the face
    assert np.abs(h(X, np.full_like(X, 3.0))).max() < 0.01  # the ground itself unchanged
    assert off.obstacle[face & (pts[:, 1] > 6.5)].all()
    assert np.all(off.weights[face & (pts[:, 1] > 6.5)] == 0.0)
    ground_pts = (~face) & (pts[:, 1] < 5.0)
    assert np.mean(off.weights[ground_pts] == 1.0) > 0.9 and not off.obstacle[ground_pts].any()


def test_fit_off_faces__without_a_steep_point_the_fit_is_returned_unchanged() -> None:
    """Gentle ground (the face at 30° under the limit) and a limit of 90°: the same object, so
    that the simulated scenes' maps (11.5° at most) are bit for bit those without the rule."""
    pts, _ = _ground_and_face()
    pts[:, 2] *= np.tan(np.radians(30.0)) / np.tan(np.radians(FACE_DEG))
    eq = _neq(pts)
    ground = fit_ground(eq, smoothing=1e-3)
    assert fit_off_faces(eq, ground, max_slope_deg=40.0, smoothing=1e-3) is ground
    steep, _ = _ground_and_face()
    eq = _neq(steep)
    ground = fit_ground(eq, smoothing=1e-3)
    assert fit_off_faces(eq, ground, max_slope_deg=90.0, smoothing=1e-3) is ground


def test_fit_off_faces__a_universe_of_nothing_but_a_face_keeps_its_fit() -> None:
    """Was: every ground point lay on the 50° plane, all were left out and the refit had no
    weight left (TrainingError: "no training point inside the universe", after the CLI had
    counted 27 training points: husky.pcd with --u-max 0.3). Catches the refit run anyway."""
    rng = np.random.default_rng(5)
    x, y = rng.uniform(-10, 10, 3000), rng.uniform(0, 10, 3000)
    z = np.tan(np.radians(FACE_DEG)) * y + rng.normal(0, 0.01, x.size)
    eq = _neq(np.column_stack([x, y, z]))
    ground = fit_ground(eq)
    assert point_slopes(eq.design, PART, ground.consequents).min() > np.tan(np.radians(40))  # type: ignore[arg-type]
    with pytest.warns(FitWarning, match=r"^every ground point lies on H steeper than 40 deg: "):
        assert fit_off_faces(eq, ground, max_slope_deg=40.0) is ground


def test_fit_ground__excluded_points_are_as_if_absent() -> None:
    """Oracle: the fit with points excluded equals the fit of the others alone, from one start.
    Catches excluded points that keep weight, or that count in the scale ``σ`` (here they are
    low outliers, which would widen it)."""
    pts, _ = _ground_and_face()
    pts = pts[pts[:, 1] < 6.0]
    low = np.random.default_rng(1).random(len(pts)) < 0.05
    pts[low, 2] -= 0.5
    start = np.zeros(PART.shape)
    got = fit_ground(_neq(pts), smoothing=1e-3, start_m=start, excluded=low)
    want = fit_ground(_neq(pts[~low]), smoothing=1e-3, start_m=start)
    np.testing.assert_allclose(got.consequents, want.consequents, rtol=0, atol=1e-9)
    assert got.scale_m == pytest.approx(want.scale_m, rel=1e-12)
    assert np.all(got.weights[low] == 0.0)
    np.testing.assert_allclose(got.weights[~low], want.weights, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("options", "exc", "match"),
    [
        ({"max_slope_deg": 0.0}, ValueError, "max_slope_deg must be"),
        ({"max_slope_deg": 91.0}, ValueError, "max_slope_deg must be"),
        ({"max_slope_deg": 40.0, "rounds": 0}, ValueError, "rounds must be"),
        ({"max_slope_deg": 40.0, "ground": "fit"}, TypeError, "ground must be a GroundFit"),
        ({"max_slope_deg": 40.0, "other": True}, ValueError, "ground must be the robust fit of"),
    ],
)
def test_fit_off_faces__rejects_bad_input(
    options: dict[str, object], exc: type[Exception], match: str
) -> None:
    pts, _ = _ground_and_face()
    eq = _neq(pts)
    ground = fit_ground(eq, smoothing=1e-3)
    if options.pop("other", False):
        eq = _neq(pts[:100])
    options.setdefault("ground", ground)
    with pytest.raises(exc, match=match):
        fit_off_faces(eq, **options)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "excluded", [np.zeros(3, dtype=bool), np.zeros(20000, dtype=np.int64), np.ones(20000)]
)
def test_fit_ground__rejects_bad_excluded(excluded: object) -> None:
    pts, _ = _ground_and_face()
    with pytest.raises(ValueError, match=r"excluded must be a bool array of shape \(20000,\)"):
        fit_ground(_neq(pts), excluded=excluded)  # type: ignore[arg-type]
