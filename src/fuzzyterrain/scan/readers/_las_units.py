"""Length units a LAS/LAZ header declares (GeoTIFF keys or OGC WKT), without pyproj.

The GeoKeyDirectory VLR (LAS 1.0-1.4) gives ``ProjLinearUnitsGeoKey`` (3076) for x, y and
``VerticalUnitsGeoKey`` (4099) for z, as EPSG unit codes (9001 metre, 9002 foot, 9003 US survey
foot); a WKT VLR (LAS 1.4) gives ``UNIT["name", metres per unit]`` entries, the first linear one
for x, y and the last for z. Without a vertical unit, z is taken in the horizontal one.
"""

from __future__ import annotations

import re
from typing import Any

__all__ = ["LAS_UNITS", "UNIT_FACTORS_M", "declared_units"]

UNIT_FACTORS_M = {"m": 1.0, "ft": 0.3048, "us-ft": 1200.0 / 3937.0}
"""Metres per unit: metre, international foot, US survey foot."""
LAS_UNITS = ("auto", *UNIT_FACTORS_M)
"""Values of ``read_las(units=...)``."""
_EPSG_UNITS = {9001: "m", 9002: "ft", 9003: "us-ft"}
_PROJ_LINEAR_UNITS, _VERTICAL_UNITS = 3076, 4099
_WKT_UNIT = re.compile(r'UNIT\[\s*"([^"]*)"\s*,\s*([0-9.eE+-]+)')
_ANGULAR = re.compile(r"degree|radian|grad|arc", re.IGNORECASE)


def _unit_of_factor(factor: float) -> str | None:
    for name, metres in UNIT_FACTORS_M.items():
        if abs(factor - metres) <= 1e-9 * metres:
            return name
    return None


def _geokey_units(vlr: Any) -> tuple[str | None, str | None]:
    codes = {int(k.id): int(k.value_offset) for k in vlr.geo_keys if int(k.tiff_tag_location) == 0}
    horizontal = _EPSG_UNITS.get(codes.get(_PROJ_LINEAR_UNITS, 0))
    return horizontal, _EPSG_UNITS.get(codes.get(_VERTICAL_UNITS, 0))


def _wkt_units(wkt: str) -> tuple[str | None, str | None]:
    linear = []
    for name, factor in _WKT_UNIT.findall(wkt):
        if _ANGULAR.search(name):
            continue
        try:
            linear.append(_unit_of_factor(float(factor)))
        except ValueError:
            linear.append(None)
    if not linear:
        return None, None
    return linear[0], linear[-1] if len(linear) > 1 else None


def declared_units(header: Any) -> tuple[str, str, str] | None:
    """``(horizontal, vertical, where)`` units of a laspy header, or None when it declares none.

    Units are keys of :data:`UNIT_FACTORS_M`; ``where`` names the record that declared them (for
    messages).
    """
    for vlr in header.vlrs:
        kind = type(vlr).__name__
        if kind == "GeoKeyDirectoryVlr":
            h, v = _geokey_units(vlr)
            where = "GeoKey ProjLinearUnits/VerticalUnits of the GeoKeyDirectory VLR"
        elif kind == "WktCoordinateSystemVlr":
            h, v = _wkt_units(str(vlr.string))
            where = "UNIT of the WKT coordinate-system VLR"
        else:
            continue
        if h is not None or v is not None:
            h = h or "m"
            return h, v or h, where
    return None
