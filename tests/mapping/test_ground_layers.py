"""The robust fit's layers: the posterior std of H and the obstacle height per cell."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan.cloud import PointCloud


def _ground_with_box() -> np.ndarray:
    """Ground z = 0.02 y (noise 1 cm) on [-10, 10] x [0, 10] and returns of a 1 m high box top
    and a 0.4 m step on the cells [2, 2.5] x [4, 4.5] and [-3, -2.5] x [6, 6.5]."""
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-10, 10, 20000), rng.uniform(0, 10, 20000)
    ground = np.c_[x, y, 0.02 * y + rng.normal(0, 0.01, x.size)]
    bx, by = rng.uniform(2.0, 2.5, 300), rng.uniform(4.0, 4.5, 300)
    box = np.c_[bx, by, 0.02 * by + rng.uniform(0.3, 1.0, 300)]
    sx, sy = rng.uniform(-3.0, -2.5, 300), rng.uniform(6.0, 6.5, 300)
    step = np.c_[sx, sy, 0.02 * sy + 0.4]
    return np.vstack([ground, box, step])


def test_build_map__robust_map_has_the_std_and_obstacle_layers() -> None:
    pts = _ground_with_box()
    config = MapConfig.paper(k=3, p=None, train="robust", cell_m=0.5, smoothing=0.01)
    result = build_map(PointCloud(pts), config)
    fmap, g = result.map, result.ground
    assert g is not None
    assert [layer.name for layer in fmap.extra_layers] == ["elevation_std_m", "obstacle_height_m"]
    xq, yq = np.array([2.25, -2.75, 0.0, 11.0]), np.array([4.25, 6.25, 1.0, 5.0])
    got = fmap.sample(xq, yq)
    # the largest z - H of an obstacle point in each cell; 0 in an empty cell; NaN outside
    in_box = g.obstacle & (pts[:, 0] >= 2.0) & (pts[:, 0] < 2.5) & (pts[:, 1] >= 4.0)
    in_box &= pts[:, 1] < 4.5
    assert got["obstacle_height_m"][0] == g.residuals_m[in_box].max()
    assert got["obstacle_height_m"][1] == pytest.approx(0.4, abs=0.01)
    assert got["obstacle_height_m"][2] == 0.0
    assert np.isnan(got["obstacle_height_m"][3])
    # the std by the box and the step is the ground noise's: obstacles have weight 0
    # (0.981 σ for Gaussian noise under the robust weights, ±5 %: sampling of about 700 points a
    # rule); with the box counted it would be 9 cm by the box
    assert got["elevation_std_m"][:3] == pytest.approx(0.00981, rel=0.05)
    assert np.isnan(got["elevation_std_m"][3])
    # the method the issue names is the layer (not another computation of it)
    np.testing.assert_array_equal(fmap.elevation_std(xq, yq), got["elevation_std_m"])
    assert fmap.elevation_std(2.25, 4.25).shape == ()


def test_elevation_std__a_map_without_the_layer_says_so() -> None:
    """The paper's map (least squares, no ground model) has no posterior std layer."""
    fmap = build_map(PointCloud(_ground_with_box()), MapConfig.paper(k=3, p=None)).map
    with pytest.raises(LookupError, match=r"^this map has no layer 'elevation_std_m' \(only the "):
        fmap.elevation_std(0.0, 1.0)
