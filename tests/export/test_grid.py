from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.export.grid import MapGrid, check_grid_step, sample_grid, write_grid
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import MapFrame

PART = UnevenPartition.geometric(k=2, u_max_m=4.0)


def _map() -> FuzzyElevationMap:
    h = SugenoSurface(PART, np.arange(PART.n_rules, dtype=np.float64).reshape(PART.shape))
    return FuzzyElevationMap(h, SugenoSurface(PART, np.full(PART.shape, 0.5)))


def test_write_grid__round_trip_of_every_layer(tmp_path: Path) -> None:
    grid = sample_grid(_map(), step_m=1.0)
    with np.load(write_grid(tmp_path / "grid.npz", grid)) as data:
        for key in ("x_m", "y_m", "elevation_m", "reliability", "masked_elevation_m"):
            np.testing.assert_array_equal(data[key], getattr(grid, key))
        assert float(data["step_m"]) == 1.0
        assert json.loads(str(data["frame"])) == MapFrame().as_json()  # the default frame
        np.testing.assert_array_equal(data["map_from_input"], np.eye(4))


def test_write_grid__records_the_frame_actually_used(tmp_path: Path) -> None:
    turn = np.array(
        [[0.0, -1.0, 0.0, 0.3], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.5], [0, 0, 0, 1]]
    )
    frame = MapFrame(
        convention="rep103",
        frame_id="odom",
        origin="transform",
        scanner_origin_m=[0.3, 0.0, 0.5],
        map_from_input=turn,
    )
    grid = sample_grid(_map().with_frame(frame), step_m=1.0)
    with np.load(write_grid(tmp_path / "grid.npz", grid)) as data:
        recorded = json.loads(str(data["frame"]))
        np.testing.assert_array_equal(data["map_from_input"], turn)
    assert recorded == frame.as_json()
    assert (recorded["convention"], recorded["frame_id"], recorded["origin"]) == (
        "rep103",
        "odom",
        "transform",
    )
    assert recorded["scanner_origin_m"] == [0.3, 0.0, 0.5]


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (
            lambda: sample_grid(None),
            TypeError,
            "fuzzy_map must be a FuzzyElevationMap, got NoneType",
        ),
        (lambda: sample_grid(PART), TypeError, "fuzzy_map must be a FuzzyElevationMap, got Uneven"),
        (lambda: sample_grid(_map(), step_m="1"), TypeError, r"step_m .* got '1' \(str\)"),
        (lambda: sample_grid(_map(), step_m=True), TypeError, r"step_m .* got True \(bool\)"),
        (lambda: check_grid_step(None, 1.0), TypeError, "partition must be an UnevenPartition"),
    ],
)
def test_sample_grid__wrong_types_name_the_parameter(
    call: object, error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        call()  # type: ignore[operator]


def test_write_grid__wrong_types_and_shapes_leave_no_file(tmp_path: Path) -> None:
    grid = sample_grid(_map(), step_m=1.0)
    with pytest.raises(TypeError, match="grid must be a MapGrid"):
        write_grid(tmp_path / "grid.npz", None)  # type: ignore[arg-type]
    with pytest.raises(
        TypeError, match=r"path must be a path \(str or os\.PathLike\), got NoneType"
    ):
        write_grid(None, grid)  # type: ignore[arg-type]
    bad = MapGrid(
        grid.x_m, grid.y_m, grid.elevation_m.T, grid.reliability, grid.masked_elevation_m, 1.0
    )
    with pytest.raises(ValueError, match=r"grid\.elevation_m must have shape \(n_x, n_y\)"):
        write_grid(tmp_path / "grid.npz", bad)
    assert list(tmp_path.iterdir()) == []
