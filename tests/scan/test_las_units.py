"""LAS/LAZ length units: feet declared in the header are converted to metres with a warning."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.errors import InputWarning
from fuzzyterrain.scan.readers._las_units import _wkt_units
from fuzzyterrain.scan.readers.las import read_las


def test_read_las__autzen_feet_are_converted_to_metres(real_data: Path) -> None:
    """Was: the state-plane feet read as metres (a 359 m crop mapped as 1,178 m)."""
    path = real_data / "third-party" / "autzen_trim.laz"
    with pytest.warns(InputWarning, match=r"autzen_trim.laz: the header declares x, y in feet "
                      r"\(0.3048 m\) and z in feet \(0.3048 m\) \(GeoKey"):  # fmt: skip
        metres = read_las(path)
    stored = read_las(path, units="m")  # the numbers as stored, silently
    np.testing.assert_allclose(metres.xyz_m, stored.xyz_m * 0.3048, rtol=1e-15)
    np.testing.assert_allclose(np.ptp(stored.xyz_m[:, 0]), 1177.46, atol=0.01)  # feet
    np.testing.assert_array_equal(read_las(path, units="ft").xyz_m, metres.xyz_m)  # silent
    us = read_las(path, units="us-ft").xyz_m
    np.testing.assert_allclose(us, stored.xyz_m * 1200 / 3937, rtol=1e-15)


def test_read__units_reach_the_las_reader(real_data: Path) -> None:
    """``read(units=...)``, which the CLI's ``--units`` calls: the stored numbers, silently
    (catches the option dropped on its way: the file would be converted, with a warning)."""
    import warnings

    from fuzzyterrain.scan.read import read

    path = real_data / "third-party" / "autzen_trim.laz"
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)  # no feet warning with units given
        warnings.filterwarnings("ignore", ".*coordinates reach", InputWarning)
        warnings.filterwarnings("ignore", ".*the scanner origin", InputWarning)
        stored = read(path, units="m")
    np.testing.assert_allclose(np.ptp(stored.points()[:, 0]), 1177.46, atol=0.01)  # feet


def test_read_las__metre_files_are_not_scaled(real_data: Path) -> None:
    path = real_data / "third-party" / "lone-star.laz"  # GeoKeys without a unit: metres
    np.testing.assert_array_equal(read_las(path).xyz_m, read_las(path, units="m").xyz_m)


def test_read_las__bad_units() -> None:
    with pytest.raises(ValueError, match=r"units must be one of \['auto', 'm', 'ft', 'us-ft'\]"):
        read_las("nowhere.las", units="feet")


@pytest.mark.parametrize(
    ("wkt", "expected"),
    [
        ('PROJCS["x",GEOGCS["g",UNIT["degree",0.0174532925199433]],UNIT["US survey foot",'
         '0.3048006096012192]]', ("us-ft", None)),
        ('COMPD_CS["c",PROJCS["p",UNIT["metre",1]],VERT_CS["v",UNIT["foot",0.3048]]]',
         ("m", "ft")),
        ('GEOGCS["g",UNIT["degree",0.0174532925199433]]', (None, None)),
        ('PROJCS["p",UNIT["chain",20.1168]]', (None, None)),
    ],
)  # fmt: skip
def test_wkt_units__linear_units_of_x_y_and_z(wkt: str, expected: tuple) -> None:
    assert _wkt_units(wkt) == expected
