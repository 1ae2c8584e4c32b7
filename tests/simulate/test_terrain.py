from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.simulate import HeightField, TerrainConfig, make_terrain
from fuzzyterrain.simulate.terrain import DEFAULT_KEEP_CLEAR


def test_terrain__flat_is_exactly_minus_sensor_height() -> None:
    hf = make_terrain(TerrainConfig.flat(half_extent_m=5.0), seed=3, sensor_height_m=1.0)
    assert hf.shape == (201, 201)
    assert np.all(hf.z_m == np.float32(-1.0))
    x = np.linspace(-4.9, 4.9, 77)
    assert np.all(hf.height_m(x[:, None], x[None, :]) == -1.0)


def test_terrain__ground_under_sensor_is_minus_height() -> None:
    hf = make_terrain(TerrainConfig(half_extent_m=12.0), seed=1, sensor_height_m=1.3)
    assert float(hf.height_m(0.0, 0.0)) == pytest.approx(-1.3, abs=1e-6)


def test_terrain__same_seed_same_field_other_seed_differs() -> None:
    cfg = TerrainConfig(half_extent_m=8.0, rock_region_m=(-5.0, 5.0, 1.5, 7.0))
    a, b, c = (make_terrain(cfg, seed=s) for s in (7, 7, 8))
    assert a.z_m.tobytes() == b.z_m.tobytes()
    assert a.z_m.tobytes() != c.z_m.tobytes()


def test_terrain__relief_roughness_and_slope_are_as_configured() -> None:
    cfg = TerrainConfig(half_extent_m=12.0, n_rocks=0)
    hf = make_terrain(cfg, seed=0)
    z = hf.z64
    inside = np.ix_(np.abs(hf.y_m) <= 10, np.abs(hf.x_m) <= 10)
    # tens of centimetres over 20 m, not metres
    assert 0.1 < float(np.ptp(z[inside])) < 1.5
    # the fine roughness: second differences of a smooth relief are negligible at 5 cm
    lap = z[1:-1, 1:-1] * 4 - z[:-2, 1:-1] - z[2:, 1:-1] - z[1:-1, :-2] - z[1:-1, 2:]
    assert 0.002 < float(np.std(lap)) < 0.05
    flat = make_terrain(TerrainConfig.flat(half_extent_m=12.0), seed=0)
    sloped = make_terrain(
        TerrainConfig(half_extent_m=12.0, relief_std_m=0, roughness_std_m=0, n_rocks=0), seed=0
    )
    assert float(sloped.height_m(0.0, 10.0) - flat.height_m(0.0, 10.0)) == pytest.approx(0.2)
    assert float(sloped.height_m(10.0, 0.0) - flat.height_m(10.0, 0.0)) == pytest.approx(0.05)


def test_terrain__rocks_avoid_keep_clear_discs() -> None:
    cfg = TerrainConfig(
        half_extent_m=12.0, relief_std_m=0, roughness_std_m=0, slope_y=0, slope_x=0, n_rocks=8
    )
    hf = make_terrain(cfg, seed=4)
    bumps = hf.z64 > -1.0 + 1e-6
    assert bumps.sum() > 100
    yy, xx = np.meshgrid(hf.y_m, hf.x_m, indexing="ij")
    for x, y, r in DEFAULT_KEEP_CLEAR:
        assert not np.any(bumps & (np.hypot(xx - x, yy - y) < r))


def test_height_field__nan_outside_and_bilinear_inside() -> None:
    hf = HeightField(x0_m=0.0, y0_m=0.0, cell_m=1.0, z_m=[[0.0, 1.0], [2.0, 3.0]])
    assert float(hf.height_m(0.5, 0.5)) == pytest.approx(1.5)
    assert float(hf.height_m(1.0, 0.25)) == pytest.approx(1.5)
    out = hf.height_m([-0.01, 1.01, 0.5, np.nan], [0.5, 0.5, 1.2, 0.5])
    assert np.all(np.isnan(out))
    assert hf.bounds_m == (0.0, 1.0, 0.0, 1.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"cell_m": 0.0}, r"TerrainConfig\.cell_m must be a finite number > 0"),
        ({"half_extent_m": 10.03}, "multiple of cell_m"),
        ({"relief_std_m": -1.0}, "relief_std_m must be a finite number >= 0"),
        ({"relief_waves": 0}, "relief_waves must be an integer >= 1"),
        ({"roughness_length_m": 0.01}, "roughness_length_m must be >= cell_m = 0.05"),
        ({"n_rocks": -1}, "n_rocks must be an integer >= 0"),
        ({"rock_height_m": (0.3, 0.1)}, r"rock_height_m must be a \(min, max\) pair"),
        ({"rock_region_m": (1.0, 0.0, 1.0, 2.0)}, "rock_region_m must be"),
        ({"slope_y": 2.0}, "slope_y must be a finite number >= -1 and <= 1"),
        ({"keep_clear": ((0.0, 0.0, -1.0),)}, "keep_clear entries"),
    ],
)
def test_terrain_config__rejects_bad_values(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        TerrainConfig(**kwargs)  # type: ignore[arg-type]


def test_terrain__impossible_rock_placement_is_an_error() -> None:
    cfg = TerrainConfig(half_extent_m=5.0, n_rocks=3, rock_region_m=(-0.5, 0.5, -0.5, 0.5))
    with pytest.raises(ValueError, match="could not place 3 rocks"):
        make_terrain(cfg, seed=0)


def test_height_field__rejects_bad_grid() -> None:
    with pytest.raises(ValueError, match=r"z_m must be a 2-D \(ny, nx\) array"):
        HeightField(x0_m=0.0, y0_m=0.0, cell_m=1.0, z_m=[1.0, 2.0])
    with pytest.raises(ValueError, match="z_m must be finite"):
        HeightField(x0_m=0.0, y0_m=0.0, cell_m=1.0, z_m=[[0.0, np.nan], [0.0, 0.0]])
    with pytest.raises(ValueError, match="x0_m must be finite"):
        HeightField(x0_m=np.inf, y0_m=0.0, cell_m=1.0, z_m=[[0.0, 0.0], [0.0, 0.0]])
