"""Named stages of build_map: the source registry and the fitters (lse, hybrid, robust)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.mapping.config import TRAIN_METHODS, MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.mapping.stages import FITTERS, SOURCE_STAGES, SourceStages
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.subsample.result import Subsample


def _ground_with_person(seed: int = 0) -> NDArray[np.float64]:
    """Ground z = -1 + 0.05 x (noise 1 cm) and a 1.8 m column of returns at (2.5, 4.5)."""
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-10, 10, 20000), rng.uniform(0, 10, 20000)
    ground = np.c_[x, y, -1 + 0.05 * x + rng.normal(0, 0.01, x.size)]
    n = 1500
    person = np.c_[
        rng.uniform(2.2, 2.8, n), rng.uniform(4.2, 4.8, n), -1 + 0.125 + rng.uniform(0, 1.8, n)
    ]
    return np.vstack([ground, person])


def test_fitters__are_the_train_methods_of_map_config() -> None:
    assert tuple(FITTERS) == TRAIN_METHODS


def test_build_map__robust_fit_ignores_an_obstacle_and_labels_it() -> None:
    """The least-squares map bulges under the person; the robust one stays on the ground."""
    pts = _ground_with_person()
    cloud = PointCloud(pts)
    lse = build_map(cloud, MapConfig.paper(k=3, p=None))
    robust = build_map(cloud, MapConfig.paper(k=3, p=None, train="robust"))
    x, y = np.meshgrid(np.linspace(1.5, 3.5, 9), np.linspace(3.5, 5.5, 9))
    truth = -1 + 0.05 * x
    assert np.abs(lse.map.elevation(x, y) - truth).max() > 0.1
    assert np.abs(robust.map.elevation(x, y) - truth).max() < 0.01
    assert lse.ground is None and robust.ground is not None
    g = robust.ground
    assert g.obstacle.shape == (pts.shape[0],)  # one label per training point, in their order
    person = np.arange(pts.shape[0]) >= 20000
    assert not g.obstacle[~person].any()
    assert g.obstacle[person].mean() > 0.9
    assert g.scale_m == pytest.approx(0.01, rel=0.1)
    summary = robust.summary()
    assert summary["obstacle_points"] == int(g.obstacle.sum())
    assert summary["ground_scale_m"] == g.scale_m
    assert summary["ground_iterations"] == g.iterations and summary["ground_converged"] is True
    assert summary["steep_ground_points"] == 0  # a person on a gentle plane: nothing steep
    assert summary["universe_m"] == {"x": [-10.0, 10.0], "y": [0.0, 10.0]}
    assert summary["frame"]["origin"] == "scanner" and summary["frame"]["convention"] == "paper"
    assert summary["reliable_area_fraction"] > 0.95  # returns everywhere: measured 0.99
    assert "obstacle_points" not in lse.summary()


def test_reliable_area_fraction__is_the_share_of_the_universe_seen() -> None:
    """Returns on the left half only: half the universe is reliable with the seen V (measured
    0.504; catches the share of nodes with any V > 0, 0.99)."""
    from fuzzyterrain.mapping.result import reliable_area_fraction

    pts = _ground_with_person()
    config = MapConfig.paper(k=3, p=None, train="robust", reliability="seen")
    left = build_map(PointCloud(pts[pts[:, 0] < 0]), config)
    share = reliable_area_fraction(left.map)
    assert 0.48 < share < 0.53
    assert left.summary()["reliable_area_fraction"] == share
    with pytest.raises(TypeError, match="fuzzy_map must be a FuzzyElevationMap"):
        reliable_area_fraction(left)  # type: ignore[arg-type]


def test_build_map__a_ground_fit_stopped_at_its_cap_warns(monkeypatch: pytest.MonkeyPatch) -> None:
    import fuzzyterrain.mapping.stages as stages
    from fuzzyterrain.errors import FitWarning
    from fuzzyterrain.fuzzy.robust import RobustSettings, fit_ground

    def capped(*args: Any, **kwargs: Any) -> Any:
        return fit_ground(*args, **kwargs, settings=RobustSettings(max_iterations=1))

    monkeypatch.setattr(stages, "fit_ground", capped)
    cloud = PointCloud(_ground_with_person())
    match = r"^the robust ground fit stopped after 1 reweighted solves without converging"
    with pytest.warns(FitWarning, match=match):
        result = build_map(cloud, MapConfig.paper(k=3, p=None, train="robust"))
    assert result.summary()["ground_converged"] is False


@dataclass(frozen=True)
class _Points:
    """A source type of one's own: a bare point array."""

    xyz_m: NDArray[np.float64]
    source: str = "<points>"

    def points(self) -> NDArray[np.float64]:
        return self.xyz_m


def _every_other(src: _Points, p: float) -> Subsample:
    idx = np.arange(0, src.xyz_m.shape[0], 2)
    return Subsample(idx, (src.xyz_m.shape[0],), src.xyz_m[idx], "every-other")


def _inside(src: _Points, part: UnevenPartition) -> NDArray[np.float64]:
    return src.xyz_m[part.contains(src.xyz_m[:, 0], src.xyz_m[:, 1])]


def test_build_map__reads_any_registered_source_type(monkeypatch: pytest.MonkeyPatch) -> None:
    pts = _ground_with_person()[:20000]
    src = _Points(pts)
    with pytest.raises(TypeError, match=r"source must be a RangeScan or PointCloud \(see "):
        build_map(src, MapConfig.paper(k=3))
    stages = SourceStages(_every_other, lambda s: s.xyz_m.shape[0], _inside)
    monkeypatch.setitem(SOURCE_STAGES, _Points, stages)
    result = build_map(src, MapConfig.paper(k=3))
    assert result.sample.method == "every-other"
    assert result.map.training_points == 10000
    assert result.evaluation is not None
    assert result.evaluation.raw_points_in_universe == 20000


def test_build_map__auto_smoothing_is_reml_on_the_robust_fits_final_weights() -> None:
    """The weight is REML's on the reweighted equations (the person's weights 0), not on the
    plain ones; the map is the robust fit at that weight."""
    from fuzzyterrain.fuzzy.normal_equations import NormalEquations
    from fuzzyterrain.fuzzy.robust import fit_ground
    from fuzzyterrain.fuzzy.selection import choose_smoothing

    pts = _ground_with_person()[::20]  # sparse: 1075 points for 28 rules
    config = MapConfig.paper(k=3, p=None, train="robust", smoothing="auto")
    result = build_map(PointCloud(pts), config)
    eq = NormalEquations.from_points(
        result.map.partition, *(np.ascontiguousarray(c) for c in pts.T)
    )
    plain = choose_smoothing(eq, criterion="reml").smoothing
    first = fit_ground(eq, smoothing=plain)
    final = choose_smoothing(first.equations, criterion="reml").smoothing
    assert result.smoothing_criterion == "reml"
    assert result.smoothing == final != pytest.approx(plain, rel=0.01)
    np.testing.assert_array_equal(
        result.map.elevation_surface.consequents,
        fit_ground(eq, smoothing=final, start_m=first.consequents).consequents,
    )
    assert result.summary()["smoothing"] == final
    assert result.summary()["smoothing_criterion"] == "reml"


def test_build_map__fixed_smoothing_is_recorded_as_fixed() -> None:
    result = build_map(PointCloud(_ground_with_person()[::20]), MapConfig.paper(k=3, p=None))
    assert (result.smoothing, result.smoothing_criterion) == (0.0, "fixed")
    assert result.map.extra_layers == ()  # the paper's map: H and V only
