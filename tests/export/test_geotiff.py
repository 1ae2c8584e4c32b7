"""GeoTIFF export: write → read back with rasterio, layout, tags, bad input, atomicity."""

from __future__ import annotations

import errno
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.errors import FuzzyTerrainError, OutputWriteError
from fuzzyterrain.export.geotiff import (
    BAND_NAMES,
    GEOTIFF_FORMAT,
    geotiff_available,
    write_geotiff,
)
from fuzzyterrain.export.grid import MapGrid, sample_grid
from fuzzyterrain.export.map_json import map_to_dict
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap

rasterio = pytest.importorskip("rasterio", reason="GeoTIFF export needs rasterio ([export] extra)")


def crafted_grid(n_x: int = 5, n_y: int = 4, step_m: float = 0.5) -> MapGrid:
    """Grid with elevation 10·ix + iy (exact in float32) and a reliable block ix, iy ∈ [1, 3]."""
    x = np.asarray(-1.0 + step_m * np.arange(n_x), dtype=np.float64)
    y = np.asarray(0.0 + step_m * np.arange(n_y), dtype=np.float64)
    ix, iy = np.meshgrid(np.arange(n_x), np.arange(n_y), indexing="ij")
    z = 10.0 * ix + iy
    v = np.where((ix >= 1) & (ix <= 3) & (iy >= 1), 0.9, 0.05)
    masked = np.where(v >= 0.1, z, np.nan)
    return MapGrid(x, y, z.astype(np.float64), v, masked, step_m)


def fitted_map() -> FuzzyElevationMap:
    part = UnevenPartition.geometric()
    rng = np.random.default_rng(0)
    h = SugenoSurface(part, rng.normal(-1, 0.1, part.shape))
    v = SugenoSurface(part, rng.uniform(0, 1, part.shape))
    return FuzzyElevationMap(h, v, v_min=0.2, training_points=123, cell_m=0.1)


def pixel_of(transform: object, x_m: float, y_m: float) -> tuple[int, int]:
    """(row, col) of the pixel containing (x, y), from the affine coefficients (no Affine ops)."""
    a, _, c, _, e, f = (transform[k] for k in range(6))  # type: ignore[index]
    return math.floor((y_m - f) / e), math.floor((x_m - c) / a)


def test_write_geotiff__round_trip_values_at_known_cells(tmp_path: Path) -> None:
    grid = crafted_grid()
    path = write_geotiff(tmp_path / "map.tif", grid)
    with rasterio.open(path) as ds:
        assert (ds.count, ds.height, ds.width) == (3, 4, 5)  # rows = n_y, columns = n_x
        assert all(dt == "float32" for dt in ds.dtypes)
        bands = ds.read()
        for ix in range(5):
            for iy in range(4):
                row, col = pixel_of(ds.transform, grid.x_m[ix], grid.y_m[iy])
                assert (row, col) == (3 - iy, ix)
                assert bands[0, row, col] == grid.elevation_m[ix, iy]
                assert bands[1, row, col] == np.float32(grid.reliability[ix, iy])
                np.testing.assert_array_equal(bands[2, row, col], grid.masked_elevation_m[ix, iy])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.tif"]  # no temp file, no .aux.xml


def test_write_geotiff__layout_descriptions_nodata_transform_crs(tmp_path: Path) -> None:
    grid = crafted_grid()
    with rasterio.open(write_geotiff(tmp_path / "map.tiff", grid)) as ds:
        assert ds.descriptions == BAND_NAMES
        assert ds.units == ("m", None, "m")  # reliability is dimensionless
        assert all(math.isnan(v) for v in ds.nodatavals)
        t = ds.transform
        # pixel centres on the nodes: west edge half a step left of x_0, north edge above y_last
        assert (t.a, t.b, t.c, t.d, t.e, t.f) == (0.5, 0.0, -1.25, 0.0, -0.5, 1.75)
        assert ds.crs is None  # the local map frame: no Earth CRS
        # bounds cover the node rectangle grown by half a step
        assert tuple(ds.bounds) == (-1.25, -0.25, 1.25, 1.75)
        assert np.isnan(ds.read(3)[3, 0])  # (ix, iy) = (0, 0) is unreliable
        raster = json.loads(ds.tags()["FUZZYTERRAIN_RASTER"])
    assert raster["format"] == GEOTIFF_FORMAT and raster["version"] == 1
    assert raster["bands"] == list(BAND_NAMES) and raster["step_m"] == 0.5
    assert raster["shape_xy"] == [5, 4]


def test_write_geotiff__model_parameters_in_tags(tmp_path: Path) -> None:
    m = fitted_map()
    grid = sample_grid(m, step_m=0.5)
    with rasterio.open(write_geotiff(tmp_path / "map.tif", grid, m)) as ds:
        model = json.loads(ds.tags()["FUZZYTERRAIN_MAP"])
        z = ds.read(1)
    assert model == map_to_dict(m)  # exact: JSON floats round-trip
    assert model["v_min"] == 0.2 and len(model["x_peaks_m"]) == 15
    # the raster agrees with the model at a node: (x, y) = (2.5, 4.0)
    ix, iy = int(np.argmin(abs(grid.x_m - 2.5))), int(np.argmin(abs(grid.y_m - 4.0)))
    expected = m.elevation(grid.x_m[ix], grid.y_m[iy])
    assert z[grid.y_m.size - 1 - iy, ix] == pytest.approx(float(expected), abs=1e-6)


def test_write_geotiff__without_map_has_no_model_tag(tmp_path: Path) -> None:
    with rasterio.open(write_geotiff(tmp_path / "map.tif", crafted_grid())) as ds:
        assert "FUZZYTERRAIN_MAP" not in ds.tags()


def test_write_geotiff__replaces_an_existing_file(tmp_path: Path) -> None:
    path = tmp_path / "map.tif"
    path.write_bytes(b"old")
    write_geotiff(path, crafted_grid())
    with rasterio.open(path) as ds:
        assert ds.count == 3


def _shifted(grid: MapGrid, dx_m: float) -> MapGrid:
    return MapGrid(
        grid.x_m + dx_m,
        grid.y_m,
        grid.elevation_m,
        grid.reliability,
        grid.masked_elevation_m,
        grid.step_m,
    )


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"path": "map.png"}, ValueError, r"must end in one of \['.tif', '.tiff'\]"),
        ({"path": "missing/map.tif"}, FileNotFoundError, "does not exist"),
        ({"path": 3}, TypeError, r"path must be a path \(str or os.PathLike\), got int"),
        ({"grid": np.zeros((5, 4))}, TypeError, "grid must be a MapGrid"),
        ({"fuzzy_map": "map.json"}, TypeError, "fuzzy_map must be a FuzzyElevationMap"),
        (
            {"grid": _shifted(crafted_grid(), 20.0), "fuzzy_map": fitted_map()},
            ValueError,
            "not inside",
        ),
    ],
)
def test_write_geotiff__rejects_bad_arguments(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    kwargs: dict[str, object],
    error: type,
    match: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    args: dict[str, object] = {"path": "map.tif", "grid": crafted_grid(), "fuzzy_map": None}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        write_geotiff(args["path"], args["grid"], args["fuzzy_map"])  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"x_m": np.array([0.0, 0.5, 1.5, 2.0, 2.5])}, "equally spaced"),
        ({"elevation_m": np.zeros((4, 5))}, r"shape \(n_x, n_y\) = \(5, 4\), got \(4, 5\)"),
        ({"step_m": float("nan")}, "finite number > 0"),
        ({"y_m": np.array([0.0])}, "n >= 2"),
    ],
)
def test_write_geotiff__rejects_malformed_grids(
    tmp_path: Path, change: dict[str, object], match: str
) -> None:
    g = crafted_grid()
    fields = {
        "x_m": g.x_m,
        "y_m": g.y_m,
        "elevation_m": g.elevation_m,
        "reliability": g.reliability,
        "masked_elevation_m": g.masked_elevation_m,
        "step_m": g.step_m,
    }
    fields.update(change)
    with pytest.raises(ValueError, match=match):
        write_geotiff(tmp_path / "map.tif", MapGrid(**fields))  # type: ignore[arg-type]


def test_write_geotiff__failure_leaves_no_partial_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "map.tif"
    path.write_bytes(b"previous content")
    real_write_bytes = Path.write_bytes

    def full_disk(self: Path, data: bytes) -> int:
        real_write_bytes(
            self, data[:100]
        )  # the temporary file is half written, then the disk fails
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_bytes", full_disk)
    with pytest.raises(OutputWriteError, match=r"could not write '.*map\.tif': No space left"):
        write_geotiff(path, crafted_grid())
    assert [p.name for p in tmp_path.iterdir()] == ["map.tif"]
    assert path.read_bytes() == b"previous content"


def test_write_geotiff__missing_rasterio_gives_install_hint(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name in [m for m in sys.modules if m == "rasterio" or m.startswith("rasterio.")]:
        monkeypatch.setitem(sys.modules, name, None)
    assert not geotiff_available()
    with pytest.raises(FuzzyTerrainError, match=r"pip install 'fuzzyterrain\[export\]'"):
        write_geotiff(tmp_path / "map.tif", crafted_grid())
    assert list(tmp_path.iterdir()) == []


def test_write_geotiff__rio_info_reads_it(tmp_path: Path) -> None:
    click_testing = pytest.importorskip("click.testing", reason="rio is a click command")
    from rasterio.rio.main import main_group

    path = write_geotiff(tmp_path / "map.tif", crafted_grid())
    result = click_testing.CliRunner().invoke(main_group, ["info", str(path)])
    assert result.exit_code == 0, result.output
    info = json.loads(result.output)
    assert info["count"] == 3 and info["res"] == [0.5, 0.5] and info["crs"] is None
    assert info["descriptions"] == list(BAND_NAMES)


def test_write_geotiff__a_projected_crs_in_metres_of_the_frame_is_written(tmp_path: Path) -> None:
    """A map in a georeferenced file's coordinates carries the file's CRS (its frame's ``crs``);
    one that would misplace it (geographic, feet, unreadable) is refused with a warning.
    Catches a CRS written unchecked (lone-star.laz's GeoKeys say EPSG:4326 for UTM metres)."""
    import dataclasses

    from fuzzyterrain.errors import InputWarning
    from fuzzyterrain.mapping.frame import MapFrame

    utm = rasterio.crs.CRS.from_epsg(32614)
    for name, declared in (("wkt", utm.to_wkt()), ("epsg", "EPSG:32614")):
        grid = dataclasses.replace(crafted_grid(), frame=MapFrame(crs=declared))
        with rasterio.open(write_geotiff(tmp_path / f"{name}.tif", grid)) as ds:
            assert ds.crs == utm
            assert tuple(ds.bounds) == (-1.25, -0.25, 1.25, 1.75)  # the same transform
            assert json.loads(ds.tags()["FUZZYTERRAIN_RASTER"])["crs"] == "EPSG:32614"
    # a metre written as 1.0000000000000002 m is a metre (was, in review: "not the metre")
    near = utm.to_wkt().replace('UNIT["metre",1,', 'UNIT["metre",1.0000000000000002,')
    assert rasterio.crs.CRS.from_wkt(near).linear_units_factor[1] != 1.0
    grid = dataclasses.replace(crafted_grid(), frame=MapFrame(crs=near))
    with rasterio.open(write_geotiff(tmp_path / "near.tif", grid)) as ds:
        assert ds.crs == utm  # GDAL writes it as the metre it is
    for declared, why in [
        ("EPSG:4326", r"but it is geographic, while the map's coordinates are metres"),
        ("EPSG:2992", r"but its unit is not the metre, while"),  # Oregon Lambert, in feet
        ("not a crs", r"but it cannot be read \("),
        ("EPSG:4978", r"but it is not a projected CRS, while"),  # geocentric (ECEF)
    ]:
        grid = dataclasses.replace(crafted_grid(), frame=MapFrame(crs=declared))
        with pytest.warns(InputWarning, match=rf"the input declares the CRS '{declared}', {why}"):
            path = write_geotiff(tmp_path / "refused.tif", grid)
        with rasterio.open(path) as ds:
            assert ds.crs is None
