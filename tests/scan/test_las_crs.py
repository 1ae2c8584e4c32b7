"""The CRS a LAS/LAZ header declares: kept for a map in the file's coordinates, checked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.errors import InputWarning
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers.las import read_las

laspy = pytest.importorskip("laspy")
rasterio = pytest.importorskip("rasterio")

UTM_14N = rasterio.crs.CRS.from_epsg(32614).to_wkt()
_UTM_XYZ = np.array([[500000.0, 4e6, 300.0], [500010.0, 4e6, 301.0], [500000.0, 4e6 + 8, 302.0]])


def write_las_with_crs(
    path: Path, xyz: np.ndarray, *, wkt: str | None = None, geokeys: dict[int, int] | None = None
) -> Path:
    """LAS 1.4 with a WKT coordinate-system VLR and/or a GeoKeyDirectory VLR (keys stored in
    the directory itself, as EPSG codes are)."""
    from laspy.vlrs.known import GeoKeyDirectoryVlr, GeoKeyEntryStruct, WktCoordinateSystemVlr

    header = laspy.LasHeader(point_format=6, version="1.4")
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = xyz.min(axis=0)
    if wkt is not None:
        header.vlrs.append(WktCoordinateSystemVlr(wkt))
    if geokeys is not None:
        vlr = GeoKeyDirectoryVlr()
        vlr.geo_keys = [GeoKeyEntryStruct(k, 0, 1, v) for k, v in geokeys.items()]
        vlr.geo_keys_header.number_of_keys = len(vlr.geo_keys)
        header.vlrs.append(vlr)
    las = laspy.LasData(header)
    las.x, las.y, las.z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    las.write(str(path))
    return path


def test_read_las__the_declared_crs_is_kept(tmp_path: Path) -> None:
    wkt = read_las(write_las_with_crs(tmp_path / "w.las", _UTM_XYZ, wkt=UTM_14N)).crs
    assert wkt == UTM_14N
    keys = {1024: 1, 3072: 32614}  # GTModelType projected, ProjectedCSType
    assert read_las(write_las_with_crs(tmp_path / "k.las", _UTM_XYZ, geokeys=keys)).crs == (
        "EPSG:32614"
    )
    user = {1024: 1, 3072: 32767}  # user-defined: no code to name
    assert read_las(write_las_with_crs(tmp_path / "u.las", _UTM_XYZ, geokeys=user)).crs is None
    assert read_las(write_las_with_crs(tmp_path / "n.las", _UTM_XYZ)).crs is None
    # a user-defined projection on NAD83: the model type says projected, so the base datum's
    # geographic key names no CRS (was, in review: "EPSG:4269" and a false degrees warning)
    custom = {1024: 1, 3072: 32767, 2048: 4269}
    assert read_las(write_las_with_crs(tmp_path / "c.las", _UTM_XYZ, geokeys=custom)).crs is None
    ecef = {1024: 3, 2048: 4326}  # geocentric, as lone-star.laz says: no map CRS
    assert read_las(write_las_with_crs(tmp_path / "e.las", _UTM_XYZ, geokeys=ecef)).crs is None
    # a compound WKT with a projected part is projected
    compound = f'COMPD_CS["utm + height",{rasterio.crs.CRS.from_epsg(32614).to_wkt()},VERT_CS["h"]]'
    path = write_las_with_crs(tmp_path / "cp.las", _UTM_XYZ, wkt=compound + "\r\n\x00")
    assert read_las(path).crs == compound


def test_point_cloud__a_transform_drops_the_crs() -> None:
    """Was (in review): ``read_las(f).transformed(M)`` kept the file's CRS on moved points."""
    cloud = PointCloud(_UTM_XYZ, crs="EPSG:32614")
    shift = np.eye(4)
    shift[:3, 3] = [-5e5, -4e6, -300.0]
    assert cloud.transformed(shift).crs is None
    assert cloud.transformed(np.eye(4)).crs == "EPSG:32614"
    with pytest.raises(ValueError, match=r"crs must be a CRS \(WKT or 'EPSG:<code>'\) or None"):
        PointCloud(_UTM_XYZ, crs="  ")


def test_read_las__a_geographic_crs_of_metres_is_not_kept(tmp_path: Path) -> None:
    """A geographic CRS (degrees) declared for UTM metres: a GeoTIFF in it would sit at latitude
    4.9e6. Degrees keep it (the GeoTIFF export refuses it later)."""
    path = write_las_with_crs(tmp_path / "g.las", _UTM_XYZ, geokeys={1024: 2, 2048: 4326})
    with pytest.warns(InputWarning, match=r"g.las: the header declares the geographic CRS "
                      r"'EPSG:4326' \(degrees\), but x reaches 500010 and y 4\.00001e\+06: not degrees"):  # fmt: skip
        assert read_las(path).crs is None
    wkt2 = rasterio.crs.CRS.from_epsg(4326).to_wkt(version="WKT2_2015")  # GEOGCRS or GEODCRS[...]
    path = write_las_with_crs(tmp_path / "g2.las", _UTM_XYZ, wkt=wkt2)
    with pytest.warns(InputWarning, match=r"g2.las: the header declares the geographic CRS"):
        assert read_las(path).crs is None
    degrees = np.array([[-97.5, 30.1, 200.0], [-97.4, 30.2, 201.0], [-97.45, 30.0, 199.0]])
    path = write_las_with_crs(tmp_path / "d.las", degrees, geokeys={1024: 2, 2048: 4326})
    assert read_las(path).crs == "EPSG:4326"


def test_read_las__lone_star_declares_no_usable_crs(real_data: Path) -> None:
    """Its GeoKeys: model type 3 (geocentric) with EPSG:4326, for UTM-sized metres; no CRS, no
    warning (pytest turns warnings into errors)."""
    assert read_las(real_data / "third-party" / "lone-star.laz").crs is None


def test_read_las__feet_converted_drop_the_crs(real_data: Path) -> None:
    """autzen_trim.laz declares a state-plane CRS in feet; its points are read in metres, where
    that CRS does not hold."""
    with pytest.warns(InputWarning, match="declares x, y in feet"):
        assert read_las(real_data / "third-party" / "autzen_trim.laz").crs is None
    assert read_las(real_data / "third-party" / "autzen_trim.laz", units="ft").crs is None


def test_map__a_georeferenced_las_gives_a_georeferenced_geotiff(tmp_path: Path) -> None:
    """With no options the map is in the file's UTM coordinates: map.json records the CRS and
    the GeoTIFF carries it, on the same bounds. With a transform the map is the robot's frame:
    no CRS anywhere (was: the GeoTIFF never had one; 'the map frame is local')."""
    import json

    from fuzzyterrain import load_map
    from fuzzyterrain.cli.main import main

    rng = np.random.default_rng(2)
    xy = rng.uniform(0.0, 30.0, (3000, 2))
    xyz = np.c_[xy[:, 0] + 500000.0, xy[:, 1] + 4e6, 300.0 + 0.02 * xy[:, 0]]
    las = write_las_with_crs(tmp_path / "utm.las", xyz, wkt=UTM_14N)
    shift = tmp_path / "tf.txt"
    shift.write_text("1 0 0 -500000\n0 1 0 -4000000\n0 0 1 -300\n0 0 0 1\n")
    for options, crs in [
        ([], rasterio.crs.CRS.from_epsg(32614)),
        (["--transform", str(shift)], None),
    ]:
        out = tmp_path / ("plain" if crs else "moved")
        args = ["map", str(las), "--format", "json,geotiff", "--out", str(out), "--quiet", *options]
        assert main(args) == 0
        frame = json.loads((out / "map.json").read_text())["frame"]
        assert frame.get("crs") == (UTM_14N if crs else None)
        assert load_map(out / "map.json").frame.crs == (UTM_14N if crs else None)
        with rasterio.open(out / "map.tif") as ds:
            assert ds.crs == crs
            if crs is not None:  # the raster lies on the points, in the file's coordinates
                assert 500000.0 - 1 < ds.bounds.left < 500001.0 and ds.bounds.top > 4e6 + 29
