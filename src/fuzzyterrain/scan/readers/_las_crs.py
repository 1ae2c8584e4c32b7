"""The coordinate reference system a LAS/LAZ header declares, as text, without pyproj.

An OGC WKT VLR (LAS 1.4) gives the CRS as its WKT string; otherwise the GeoKeyDirectory VLR gives
an EPSG code, ``ProjectedCSTypeGeoKey`` (3072) or, without one, ``GeographicTypeGeoKey`` (2048),
as ``"EPSG:<code>"`` (32767, "user-defined", and 0 name none). The text is kept as declared,
with whether it is geographic (a WKT ``GEOGCS``/``GEOGCRS``, or only a geographic GeoKey): the
reader drops a geographic CRS whose coordinates are no degrees; the GeoTIFF export checks the
rest (:mod:`fuzzyterrain.export.geotiff`).
"""

from __future__ import annotations

from typing import Any

__all__ = ["declared_crs"]

_PROJECTED_CS, _GEOGRAPHIC_CS = 3072, 2048
_USER_DEFINED = 32767


def _geokey_crs(vlr: Any) -> tuple[str, bool] | None:
    codes = {int(k.id): int(k.value_offset) for k in vlr.geo_keys if int(k.tiff_tag_location) == 0}
    for key in (_PROJECTED_CS, _GEOGRAPHIC_CS):
        code = codes.get(key, 0)
        if code not in (0, _USER_DEFINED):
            return f"EPSG:{code}", key == _GEOGRAPHIC_CS
    return None


def declared_crs(header: Any) -> tuple[str, bool] | None:
    """``(crs, geographic)`` of a laspy header (a WKT string or ``"EPSG:<code>"``, and whether
    it is a geographic CRS, in degrees), or None if it declares none."""
    for vlr in header.vlrs:
        if type(vlr).__name__ == "WktCoordinateSystemVlr":
            wkt = str(vlr.string).strip("\x00 \n")
            if wkt:
                return wkt, wkt.upper().startswith(("GEOGCS", "GEOGCRS", "GEOGRAPHICCRS"))
    for vlr in header.vlrs:
        if type(vlr).__name__ == "GeoKeyDirectoryVlr":
            return _geokey_crs(vlr)
    return None
