"""The exports registry: every format is written by one loop, and every writer writes every layer
of the map (a new layer needs no change to any writer)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.export.grid import MapGrid, sample_grid
from fuzzyterrain.export.map_json import load_map
from fuzzyterrain.export.outputs import EXPORTS, FORMATS, MAP_LAYOUT, check_formats, write_outputs
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import MapFrame

_PART = UnevenPartition.geometric(k=1, u_max_m=2.0)  # x peaks -2, 0, 2; y peaks 0, 2


def _map() -> FuzzyElevationMap:
    """A flat map at z = 0.5 m, reliable everywhere, with two extra layers of known values:
    ``obstacle_height_m`` = 0.25 m (a constant surface: exact, bilinear cells) and
    ``ramp_deg`` = x + 2 y (a function layer)."""
    flat = FuzzyElevationMap(
        SugenoSurface(_PART, np.full(_PART.shape, 0.5)),
        SugenoSurface(_PART, np.ones(_PART.shape)),
        frame=MapFrame(frame_id="odom"),
    )
    return flat.with_layer(
        "obstacle_height_m", SugenoSurface(_PART, np.full(_PART.shape, 0.25)), unit="m"
    ).with_layer("ramp_deg", lambda x, y: x + 2 * y, unit="deg", description="x + 2 y")


def test_exports__registry_names_every_format_once() -> None:
    assert (
        list(FORMATS)
        == list(EXPORTS)
        == ["json", "grid", "png", "geotiff", "gridmap", "ply", "obj"]
    )
    assert {e.extra for e in EXPORTS.values()} == {None, "plot", "export"}
    assert "map.tif" in MAP_LAYOUT.files and "map_gridmap/metadata.yaml" in MAP_LAYOUT.files
    with pytest.raises(ValueError, match=r"unknown output format\(s\) \['tif'\]; choose from"):
        check_formats(["tif"])
    assert check_formats([" JSON", "grid", "json", ""]) == ("json", "grid")


@pytest.mark.parametrize(
    ("formats", "error", "match"),
    [
        ("grid", TypeError, r"^formats must be a sequence of format names .* got 'grid' \(str\)"),
        (None, TypeError, r"^formats must be a sequence of format names .* got None \(NoneType\)"),
        ([1], TypeError, r"^formats must hold format names \(str\), got \[1\]"),
        ([], ValueError, r"^formats must name at least one output format of \['json'"),
        ([" "], ValueError, r"^formats must name at least one output format of \['json'"),
    ],
)
def test_check_formats__refuses_what_names_no_format(
    formats: object, error: type[Exception], match: str
) -> None:
    """Was: ``"grid"`` was read letter by letter ("unknown output format(s) ['g', 'r', 'i',
    'd']"), ``[]`` was "unknown output format(s) []" and ``None`` a bare "not iterable"."""
    with pytest.raises(error, match=match):
        check_formats(formats)  # type: ignore[arg-type]


def test_write_outputs__every_writer_writes_the_extra_layers(tmp_path: Path) -> None:
    pytest.importorskip("rasterio")
    pytest.importorskip("rosbags")
    import rasterio
    from tests.export.test_gridmap import read_single_message

    m = _map()
    grid = sample_grid(m, step_m=1.0)  # x -2..2, y 0..2
    X, Y = np.meshgrid(grid.x_m, grid.y_m, indexing="ij")
    ramp = X + 2 * Y
    formats = ["json", "grid", "geotiff", "gridmap", "ply"]
    written = write_outputs(tmp_path, m, grid, formats)
    assert written == ["map.json", "grid.npz", "map.tif", "map_gridmap", "map.ply"]

    with np.load(tmp_path / "grid.npz") as data:
        assert list(data.files) == [
            "x_m", "y_m", "elevation_m", "reliability", "masked_elevation_m",
            "obstacle_height_m", "ramp_deg", "step_m", "frame", "map_from_input",
        ]  # fmt: skip
        assert json.loads(str(data["frame"])) == m.frame.as_json()
        np.testing.assert_array_equal(data["obstacle_height_m"], np.full((5, 3), 0.25))
        np.testing.assert_array_equal(data["ramp_deg"], ramp)

    with rasterio.open(tmp_path / "map.tif") as ds:
        assert ds.descriptions == (
            "elevation", "reliability", "masked_elevation", "obstacle_height_m", "ramp_deg",
        )  # fmt: skip
        assert ds.units == ("m", None, "m", "m", "deg")
        assert np.all(ds.read(4) == np.float32(0.25))
        np.testing.assert_array_equal(ds.read(5), ramp.T[::-1, :].astype(np.float32))
        raster = json.loads(ds.tags()["FUZZYTERRAIN_RASTER"])
        model = json.loads(ds.tags()["FUZZYTERRAIN_MAP"])
    assert raster["bands"][3:] == ["obstacle_height_m", "ramp_deg"]
    assert raster["map_frame"] == m.frame.as_json()
    assert list(model["layers"]) == ["obstacle_height_m"]  # a function layer is not a model

    _, msg, _ = read_single_message(tmp_path / "map_gridmap")
    assert msg.header.frame_id == "odom"  # from the map's frame
    assert list(msg.layers) == [
        "elevation", "reliability", "masked_elevation", "obstacle_height_m", "ramp_deg",
    ]  # fmt: skip
    np.testing.assert_array_equal(msg.data[3].data, np.full(15, 0.25, dtype=np.float32))
    np.testing.assert_array_equal(msg.data[4].data, ramp[:, ::-1].astype(np.float32).ravel())

    ply = (tmp_path / "map.ply").read_bytes()
    head, body = ply.split(b"end_header\n")
    props = [line.split()[1:] for line in head.decode().splitlines() if line.startswith("property")]
    names = [name for _, name in props[:-1]]  # the last is the faces' list
    assert names == ["x", "y", "z", "reliability", "quality", "obstacle_height_m", "ramp_deg"]
    assert [kind for kind, _ in props[:-1]] == ["double"] * 3 + ["float"] * 4
    assert "comment layer ramp_deg: unit deg" in head.decode()
    kinds = [(n, "<f8" if n in ("x", "y", "z") else "<f4") for n in names]
    vertices = np.frombuffer(body[: 15 * (3 * 8 + 4 * 4)], dtype=kinds)
    np.testing.assert_array_equal(vertices["obstacle_height_m"], np.float32(0.25))
    np.testing.assert_array_equal(vertices["ramp_deg"], vertices["x"] + 2 * vertices["y"])

    back = load_map(tmp_path / "map.json")
    assert list(back.layers) == ["elevation_m", "reliability", "obstacle_height_m"]
    assert back.frame.frame_id == "odom"


def test_with_layer__names_are_checked() -> None:
    m = _map()
    with pytest.raises(ValueError, match="layer names must be distinct, got 'ramp_deg' twice"):
        m.with_layer("ramp_deg", lambda x, y: x, unit="deg")
    with pytest.raises(ValueError, match="layer name 'elevation_m' is reserved"):
        m.with_layer("elevation_m", lambda x, y: x, unit="m")
    for name in ("elevation", "masked_elevation"):  # was: a second GeoTIFF band / GridMap layer
        with pytest.raises(ValueError, match=f"layer name '{name}' is reserved"):
            m.with_layer(name, lambda x, y: x, unit="m")
    other = UnevenPartition.geometric(k=2, u_max_m=2.0)
    with pytest.raises(ValueError, match="layer 'bad' must be on the partition of the map"):
        m.with_layer("bad", SugenoSurface(other, np.zeros(other.shape)), unit="")
    with pytest.raises(ValueError, match=r"layer 'short' must return shape \(5, 3\), got \(3,\)"):
        sample_grid(m.with_layer("short", lambda x, y: x[0], unit=""), step_m=1.0)


def test_write_outputs__samples_the_grid_only_for_formats_that_write_it(tmp_path: Path) -> None:
    m = _map()
    sampled: list[float] = []

    def grid() -> MapGrid:
        sampled.append(1.0)
        return sample_grid(m, step_m=1.0)

    assert write_outputs(tmp_path / "a", m, grid, ["json"]) == ["map.json"]
    assert sampled == []
    assert write_outputs(tmp_path / "b", m, grid, ["json", "grid", "ply"]) == [
        "map.json",
        "grid.npz",
        "map.ply",
    ]
    assert sampled == [1.0]  # once for both
    with pytest.raises(TypeError, match="grid must be a MapGrid or a function returning one, got"):
        write_outputs(tmp_path / "c", m, None, ["json"])  # type: ignore[arg-type]
