from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.elevation_map import FuzzyElevationMap
from fuzzyterrain.export.grid import sample_grid, write_grid
from fuzzyterrain.export.map_json import MapFormatError, load_map, save_map
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface


def _map() -> FuzzyElevationMap:
    part = UnevenPartition.geometric()
    rng = np.random.default_rng(0)
    h = SugenoSurface(part, rng.normal(-1, 0.1, part.shape))
    v = SugenoSurface(part, rng.uniform(0, 1, part.shape))
    return FuzzyElevationMap(
        h, v, v_min=0.2, training_points=123, cell_m=0.1, elevation_limits_m=(-1.5, -0.5)
    )


def test_save_load__round_trip_is_exact(tmp_path: Path) -> None:
    m = _map()
    back = load_map(save_map(tmp_path / "map.json", m))
    np.testing.assert_array_equal(
        back.elevation_surface.consequents, m.elevation_surface.consequents
    )
    np.testing.assert_array_equal(
        back.reliability_surface.consequents, m.reliability_surface.consequents
    )
    np.testing.assert_array_equal(back.partition.x.peaks_m, m.partition.x.peaks_m)
    assert back.v_min == 0.2 and back.training_points == 123
    assert back.elevation_limits_m == (-1.5, -0.5)


def test_save__schema_is_the_documented_contract(tmp_path: Path) -> None:
    data = json.loads(save_map(tmp_path / "map.json", _map()).read_text())
    assert data["format"] == "fuzzyterrain.map" and data["version"] == 1
    assert data["sugeno_order"] == 0 and data["u_max_m"] == 10.0
    assert len(data["x_peaks_m"]) == 15 and len(data["y_peaks_m"]) == 8
    a = np.array(data["elevation_consequents_m"])
    assert a.shape == (15, 8)  # row i = x-MF i, column j = y-MF j
    assert np.array(data["reliability_consequents"]).shape == (15, 8)
    assert data["rules"] == 120 and data["parameters"] == 143


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("{not json", "not valid JSON"),
        ('{"format": "other"}', "not a fuzzyterrain.map file"),
        ('{"format": "fuzzyterrain.map", "version": 2, "sugeno_order": 0}', "unsupported version"),
        (
            '{"format": "fuzzyterrain.map", "version": 1, "sugeno_order": 0}',
            "missing key 'x_peaks_m'",
        ),
    ],
)
def test_load__rejects_malformed_files(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "bad.json"
    p.write_text(text)
    with pytest.raises(MapFormatError, match=match):
        load_map(p)


def test_load__rejects_inconsistent_arrays(tmp_path: Path) -> None:
    p = save_map(tmp_path / "map.json", _map())
    data = json.loads(p.read_text())
    data["elevation_consequents_m"] = data["elevation_consequents_m"][:-1]
    p.write_text(json.dumps(data))
    with pytest.raises(
        MapFormatError,
        match=r"map\.json: 'elevation_consequents_m' must be a list of 15 rows .*length 14\.",
    ):
        load_map(p)
    with pytest.raises(FileNotFoundError):
        load_map(tmp_path / "nope.json")


def test_sample_grid__values_and_file(tmp_path: Path) -> None:
    m = _map()
    grid = sample_grid(m, step_m=0.5)
    assert grid.x_m.size == 41 and grid.y_m.size == 21
    assert grid.elevation_m.shape == (41, 21)
    np.testing.assert_allclose(grid.elevation_m[7, 3], m.elevation(grid.x_m[7], grid.y_m[3]))
    masked = grid.reliability < m.v_min
    assert np.all(np.isnan(grid.masked_elevation_m[masked]))
    np.testing.assert_array_equal(grid.masked_elevation_m[~masked], grid.elevation_m[~masked])
    with np.load(write_grid(tmp_path / "grid.npz", grid)) as data:
        assert set(data.files) >= {"x_m", "y_m", "elevation_m", "reliability", "masked_elevation_m"}
    with pytest.raises(ValueError, match="step_m"):
        sample_grid(m, step_m=0.0)


def test_fuzzy_elevation_map__metadata_is_validated_and_normalised() -> None:
    m = _map()
    h, v = m.elevation_surface, m.reliability_surface
    ok = FuzzyElevationMap(
        h, v, v_min=np.float32(0.25), training_points=np.int64(7), cell_m=np.float32(0.1)
    )
    assert type(ok.training_points) is int and type(ok.cell_m) is float
    with pytest.raises(TypeError, match="training_points must be an integer"):
        FuzzyElevationMap(h, v, training_points="many")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="cell_m must be a finite number > 0"):
        FuzzyElevationMap(h, v, cell_m=-1.0)


def test_sample_grid__nodes_never_leave_the_universe() -> None:
    part = UnevenPartition.geometric(k=3, u_max_m=12.1)
    m = FuzzyElevationMap(
        SugenoSurface(part, np.zeros(part.shape)), SugenoSurface(part, np.ones(part.shape))
    )
    grid = sample_grid(m, step_m=0.1)
    assert grid.x_m[-1] <= 12.1 and grid.y_m[-1] <= 12.1
    assert np.all(np.isfinite(grid.elevation_m))
    with pytest.raises(ValueError, match="grid nodes; at most"):
        sample_grid(m, step_m=1e-3)


@pytest.mark.parametrize("limits", [["0", "1"], [True, 2], [1.0], "wide"])
def test_load__rejects_malformed_elevation_limits(tmp_path: Path, limits: object) -> None:
    p = save_map(tmp_path / "map.json", _map())
    data = json.loads(p.read_text())
    data["elevation_limits_m"] = limits
    p.write_text(json.dumps(data))
    with pytest.raises(MapFormatError, match="elevation_limits_m"):
        load_map(p)


def test_load__older_files_without_limits_load_without_limits(tmp_path: Path) -> None:
    p = save_map(tmp_path / "map.json", _map())
    data = json.loads(p.read_text())
    del data["elevation_limits_m"]
    p.write_text(json.dumps(data))
    assert load_map(p).elevation_limits_m is None
