"""The ray-terrain intersection: known answers, grazing rays and a dense-sampling reference."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.simulate import HeightField, TerrainConfig, make_terrain
from fuzzyterrain.simulate._raycast import build_tracer, trace_terrain

ORIGIN = np.zeros(3)


def _unit(v: np.ndarray) -> np.ndarray:
    v = np.atleast_2d(np.asarray(v, dtype=np.float64))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _bump_field() -> HeightField:
    """Flat ground at z = -1 with one smooth bump whose apex is the node (0, 5) at z = -0.7."""
    axis = np.round(np.arange(-400, 401) * 0.05, 10)
    xx, yy = np.meshgrid(axis, axis)
    z = -1.0 + 0.3 * np.exp(-(xx**2 + (yy - 5.0) ** 2) / (2 * 0.2**2))
    return HeightField(x0_m=-20.0, y0_m=-20.0, cell_m=0.05, z_m=z)


def test_trace__sloped_plane_is_exact() -> None:
    axis = np.arange(-200, 201) * 0.05
    xx, yy = np.meshgrid(axis, axis)
    z = -1.0 + 0.03 * xx + 0.05 * yy  # bilinear reproduces a plane exactly (up to float32)
    tr = build_tracer(HeightField(x0_m=-10.0, y0_m=-10.0, cell_m=0.05, z_m=z))
    rng = np.random.default_rng(0)
    d = _unit(
        np.column_stack(
            [rng.uniform(-1, 1, 2000), rng.uniform(-1, 1, 2000), -rng.uniform(0.08, 1, 2000)]
        )
    )
    t = trace_terrain(tr, ORIGIN, d, np.full(d.shape[0], 30.0))
    denom = d[:, 2] - 0.03 * d[:, 0] - 0.05 * d[:, 1]
    expected = -1.0 / denom
    pts = expected[:, None] * d
    inside = (np.abs(pts[:, 0]) < 10) & (np.abs(pts[:, 1]) < 10) & (denom < 0)
    assert inside.sum() > 1000
    np.testing.assert_allclose(t[inside], expected[inside], atol=2e-4)
    assert np.all(np.isinf(t[~inside]))


@pytest.mark.parametrize("depth_m", [0.001, 0.0003])
def test_trace__ray_grazing_a_bump_is_stopped_by_it(depth_m: float) -> None:
    tr = build_tracer(_bump_field())
    target = np.array([0.0, 5.0, -0.7 - depth_m])  # just below the apex
    d = _unit(target)
    t = trace_terrain(tr, ORIGIN, d, np.array([30.0]))
    apex_t = float(np.linalg.norm(target))
    assert t[0] == pytest.approx(apex_t, abs=0.02)  # on the bump, not on the ground behind it


def test_trace__ray_passing_just_above_a_bump_goes_on() -> None:
    tr = build_tracer(_bump_field())
    d = _unit([0.0, 5.0, -0.7 + 0.0005])
    t = trace_terrain(tr, ORIGIN, d, np.array([30.0]))
    ground_t = 1.0 / -float(d[0, 2])
    assert t[0] == pytest.approx(ground_t, abs=1e-3)


def test_trace__upward_and_short_rays_miss() -> None:
    tr = build_tracer(_bump_field())
    d = _unit([[0.0, 1.0, 0.1], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, -0.05]])
    t = trace_terrain(tr, ORIGIN, d, np.array([30.0, 30.0, 30.0, 10.0]))
    assert np.all(np.isinf(t))  # the last one would hit at 20 m, beyond its t_max


def test_trace__matches_dense_sampling_on_rough_terrain() -> None:
    cfg = TerrainConfig(
        half_extent_m=6.0,
        roughness_std_m=0.05,
        rock_region_m=(-3, 3, 1.5, 4.5),
        n_rocks=3,
        keep_clear=((0.0, 0.0, 1.0),),
    )
    hf = make_terrain(cfg, seed=11)
    tr = build_tracer(hf)
    rng = np.random.default_rng(5)
    n = 400
    phi = rng.uniform(-np.pi / 2, np.pi / 2, n)
    dip = rng.uniform(0.1, 1.2, n)
    d = np.column_stack([np.sin(phi) * np.cos(dip), np.cos(phi) * np.cos(dip), -np.sin(dip)])
    t = trace_terrain(tr, ORIGIN, d, np.full(n, 12.0))
    ts = np.arange(0.0, 12.0, 2e-4)
    for k in range(n):
        p = ts[:, None] * d[k]
        f = p[:, 2] - hf.height_m(p[:, 0], p[:, 1])
        below = np.flatnonzero(f <= 0)
        if below.size == 0:
            assert np.isinf(t[k]) or t[k] > ts[-1] - 1e-3
        else:
            assert abs(t[k] - ts[below[0]]) < 5e-4, k
