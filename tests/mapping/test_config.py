from __future__ import annotations

import pytest

from fuzzyterrain.fuzzy.partition import MAX_U_MAX_M, MIN_U_MAX_M, UnevenPartition
from fuzzyterrain.fuzzy.training import DEFAULT_RIDGE
from fuzzyterrain.mapping import config
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.elevation_map import DEFAULT_V_MIN
from fuzzyterrain.mapping.reliability import DEFAULT_CELL_M
from fuzzyterrain.mapping.universe import KINDS


def test_map_config__defaults_and_bounds_are_the_librarys() -> None:
    # config.py imports no NumPy (the CLI builds its options from it): the shared values live in
    # _limits, which the library modules use too
    m = MapConfig.paper()
    assert (m.ridge, m.v_min, m.cell_m) == (DEFAULT_RIDGE, DEFAULT_V_MIN, DEFAULT_CELL_M)
    assert (config.MIN_U_MAX_M, config.MAX_U_MAX_M) == (MIN_U_MAX_M, MAX_U_MAX_M)
    assert config.UNIVERSE_KINDS == KINDS


def test_map_config__default_is_the_terrain_model_and_paper_the_papers_setting() -> None:
    m = MapConfig()
    assert (m.train, m.smoothing, m.universe, m.u_max_m, m.cell_m) == (
        "robust",
        "auto",
        "auto",
        None,
        None,
    )
    paper = MapConfig.paper()
    assert (paper.train, paper.smoothing, paper.universe, paper.u_max_m, paper.cell_m) == (
        "lse",
        0.0,
        "front",
        10.0,
        0.1,
    )
    assert (paper.k, paper.r, paper.p, paper.v_min) == (7, 1.3, 0.5, 0.1)


def test_map_config__paper_with_a_universe_from_the_data_drops_its_half_width() -> None:
    """Was: ``MapConfig.paper(universe="extent")`` refused for the preset's own ``u_max_m=10``
    (``--preset paper --universe extent`` exited 2 naming a ``--u-max 10`` nobody typed)."""
    for universe in ("extent", "auto"):
        paper = MapConfig.paper(universe=universe)
        assert (paper.universe, paper.u_max_m, paper.cell_m, paper.train) == (
            universe,
            None,
            0.1,
            "lse",
        )
    assert MapConfig.paper(universe="around").u_max_m == 10.0
    assert MapConfig.paper(universe="auto", u_max_m=5.0).u_max_m == 5.0
    with pytest.raises(ValueError, match=r"^MapConfig\.u_max_m is the half-width of a front"):
        MapConfig.paper(universe="extent", u_max_m=5.0)  # given by the user: refused


def test_map_config__preset_overrides_replace_the_presets_fields() -> None:
    assert MapConfig.preset("paper", k=3, smoothing="auto") == MapConfig.paper(
        k=3, smoothing="auto"
    )
    assert MapConfig.preset("paper", k=3).train == "lse"
    assert MapConfig.preset("default", k=3) == MapConfig(k=3)
    with pytest.raises(ValueError, match="preset must be one of"):
        MapConfig.preset("papr")


def test_map_config__partition_needs_a_fixed_front_box() -> None:
    part = MapConfig.paper().partition()
    ref = UnevenPartition.geometric(k=7, r=1.3, u_max_m=10.0)
    assert part.bounds_m == ref.bounds_m == (-10.0, 10.0, 0.0, 10.0)
    with pytest.raises(ValueError, match="depends on the data"):
        MapConfig().partition()
    with pytest.raises(ValueError, match="depends on the data"):
        MapConfig(universe="around", u_max_m=10.0).partition()


def test_map_config__smoothing_takes_auto_or_a_weight_only() -> None:
    assert MapConfig(smoothing=0.25).smoothing == 0.25
    with pytest.raises(TypeError, match=r"MapConfig.smoothing must be 'auto' or"):
        MapConfig(smoothing="reml")
    with pytest.raises(ValueError, match=r"MapConfig.smoothing must be 'auto' or"):
        MapConfig(smoothing=-1.0)
