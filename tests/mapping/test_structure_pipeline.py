"""``MapConfig.structure`` and its wiring in ``build_map`` (issue 10)."""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
import pytest

from fuzzyterrain.errors import FitWarning
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan import RangeScan


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"max_parameters": 143}, ValueError, "max_parameters needs structure='auto'"),
        ({"target_rmse_m": 0.02}, ValueError, "target_rmse_m needs structure='auto'"),
        (
            {"structure": "auto", "max_parameters": 143, "target_rmse_m": 0.02},
            ValueError,
            "exclude each other",
        ),
        ({"structure": "auto", "max_parameters": 7}, ValueError, "max_parameters must be"),
        ({"structure": "auto", "max_parameters": True}, TypeError, "max_parameters must be"),
        ({"structure": "auto", "target_rmse_m": float("nan")}, ValueError, "target_rmse_m"),
        ({"structure": "free"}, ValueError, "structure must be one of"),
    ],
)
def test_map_config__structure_options_are_checked(
    kwargs: dict[str, object], error: type[Exception], match: str
) -> None:
    """Bad or contradictory structure options are refused at construction. Catches: options
    that are accepted and then ignored."""
    with pytest.raises(error, match=match):
        MapConfig(**kwargs)  # type: ignore[arg-type]


def test_build_map__auto_structure_with_each_fitter(
    make_ground_scan: Callable[..., RangeScan],
) -> None:
    """The searched structure is the map's for the paper preset, the robust default and hybrid
    learning (which then moves its interior peaks, keeping the shape). Catches: a fitter that
    ignores the searched partition, or a search that changes the universe."""
    scan = make_ground_scan(dpsi_deg=1.0, noise_m=0.01)
    configs = {
        "paper": MapConfig.paper(structure="auto", max_parameters=60),
        "robust": MapConfig(structure="auto", max_parameters=60),
        "hybrid": MapConfig.paper(structure="auto", max_parameters=60, train="hybrid", epochs=2),
    }
    fixed = build_map(scan, MapConfig.paper())
    for name, cfg in configs.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FitWarning)
            res = build_map(scan, cfg)
        search = res.structure
        assert search is not None, name
        part = res.map.partition
        assert part.shape == search.partition.shape and part.n_parameters <= 60, name
        assert part.bounds_m == search.partition.bounds_m, name
        if name != "hybrid":
            np.testing.assert_array_equal(part.x.peaks_m, search.partition.x.peaks_m)
        summary = res.summary()
        assert summary["structure_search"]["chosen"]["parameters"] == part.n_parameters
        assert summary["structure_time_s"] > 0
    assert fixed.structure is None and "structure_search" not in fixed.summary()
    assert fixed.summary()["structure_time_s"] == 0.0
