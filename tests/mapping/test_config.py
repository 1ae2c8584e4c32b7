from __future__ import annotations

from fuzzyterrain.fuzzy.partition import MAX_U_MAX_M, MIN_U_MAX_M
from fuzzyterrain.fuzzy.training import DEFAULT_RIDGE
from fuzzyterrain.mapping import config
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.elevation_map import DEFAULT_V_MIN
from fuzzyterrain.mapping.reliability import DEFAULT_CELL_M


def test_map_config__defaults_and_bounds_are_the_librarys() -> None:
    # config.py keeps copies so that it imports no NumPy (the CLI builds its options from it)
    m = MapConfig()
    assert (m.ridge, m.v_min, m.cell_m) == (DEFAULT_RIDGE, DEFAULT_V_MIN, DEFAULT_CELL_M)
    assert (config._MIN_U_MAX_M, config._MAX_U_MAX_M) == (MIN_U_MAX_M, MAX_U_MAX_M)
