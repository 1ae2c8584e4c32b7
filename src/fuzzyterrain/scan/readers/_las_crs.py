"""The coordinate reference system a LAS/LAZ header declares, as text, without pyproj.

An OGC WKT VLR (LAS 1.4) gives the CRS as its WKT string; otherwise the GeoKeyDirectory VLR gives
an EPSG code as ``"EPSG:<code>"``, chosen by ``GTModelTypeGeoKey`` (1024): projected (1) reads
``ProjectedCSTypeGeoKey`` (3072), geographic (2) ``GeographicTypeGeoKey`` (2048), geocentric (3)
none; without a model type, 3072 or else 2048. 32767 ("user-defined") and 0 name none. The text is
kept as declared, with whether it is projected (a WKT with a ``PROJCS``/``PROJCRS`` component, or
the projected key): the reader drops a CRS that is not projected when the coordinates are no
degrees; the GeoTIFF export checks the rest (:mod:`fuzzyterrain.export.geotiff`).
"""

from __future__ import annotations

from typing import Any

__all__ = ["declared_crs"]

_MODEL_TYPE, _PROJECTED_CS, _GEOGRAPHIC_CS = 1024, 3072, 2048
_MODEL_KEYS = {1: (_PROJECTED_CS,), 2: (_GEOGRAPHIC_CS,), 3: ()}  # projected, geographic, ECEF
_USER_DEFINED = 32767
_PROJECTED_WKT = ("PROJCS[", "PROJCRS[", "PROJECTEDCRS[")


def _geokey_crs(vlr: Any) -> tuple[str, bool] | None:
    codes = {int(k.id): int(k.value_offset) for k in vlr.geo_keys if int(k.tiff_tag_location) == 0}
    keys = _MODEL_KEYS.get(codes.get(_MODEL_TYPE, 0), (_PROJECTED_CS, _GEOGRAPHIC_CS))
    for key in keys:
        code = codes.get(key, 0)
        if code not in (0, _USER_DEFINED):
            return f"EPSG:{code}", key == _PROJECTED_CS
    return None


def declared_crs(header: Any) -> tuple[str, bool] | None:
    """``(crs, projected)`` of a laspy header (a WKT string or ``"EPSG:<code>"``, and whether it
    is a projected CRS), or None if it declares none."""
    for vlr in header.vlrs:
        if type(vlr).__name__ == "WktCoordinateSystemVlr":
            wkt = str(vlr.string).strip("\x00").strip()
            if wkt:
                compact = "".join(wkt.upper().split())
                return wkt, any(token in compact for token in _PROJECTED_WKT)
    for vlr in header.vlrs:
        if type(vlr).__name__ == "GeoKeyDirectoryVlr":
            return _geokey_crs(vlr)
    return None
