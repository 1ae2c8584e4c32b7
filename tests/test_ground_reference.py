"""The ground checks' reference, tested where the ground is known: a 360° scan of a bank with a
wall on it (tradr2024's geometry, `docs/real-scans.md`), traced on a height field.

The real-data checks of ``tests/test_real_data.py`` take the ground's range from the cloth
simulation filter (CSF, the fixture ``csf_ground``). Here the true ground is known: CSF leaves
out the upper part of a 20-30° bank (its highest ground return 1.5-1.9 m below the highest ground
return in the universe), so on sloped clouds a map above CSF's range is not by itself a map above
the ground; and a wall on the bank moves the default map by millimetres, while least squares
climbs it. What the map does not meet is the strict range itself: at the bank's kinks the fit's
resolution (rules 1.6 m apart about the foot, 2.75 m about the top) puts reliable elevations up
to 0.27 m below the lowest ground return and 0.19 m above the highest, with or without the wall.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np
import pytest

from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import MapResult, build_map
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.simulate._raycast import build_tracer, trace_terrain
from fuzzyterrain.simulate.heightfield import HeightField

SENSOR_HEIGHT_M = 0.8
BANK_FOOT_X_M = -4.0  # the bank rises toward -x from here ...
BANK_HEIGHT_M = 2.5  # ... to a plateau this high
WALL_M = (-7.0, -6.6, 2.0, 6.0)  # x0, x1, y0, y1: a block 3 m high standing on the bank
WALL_HEIGHT_M = 3.0
_CELL_M = 0.05


def _ground_m(x: np.ndarray, y: np.ndarray, slope_deg: float) -> np.ndarray:
    """True ground, sensor frame: flat, the bank, the plateau, and a gentle swell along y."""
    rise = np.clip((BANK_FOOT_X_M - x) * np.tan(np.radians(slope_deg)), 0.0, BANK_HEIGHT_M)
    return -SENSOR_HEIGHT_M + rise + 0.05 * np.sin(0.7 * y)


def _near_wall(x: np.ndarray, y: np.ndarray, margin_m: float) -> np.ndarray:
    x0, x1, y0, y1 = WALL_M
    return (x >= x0 - margin_m) & (x <= x1 + margin_m) & (y >= y0 - margin_m) & (y <= y1 + margin_m)


@cache
def _scan(slope_deg: float, wall: bool) -> np.ndarray:
    """``(n, 3)`` returns of a 64-ring spinning lidar (-30 ... 15°, 0.35° in azimuth, 1 cm range
    noise) at the origin, traced on a 5 cm height field; the wall is a 3 m step of the field."""
    axis = np.arange(-14.0, 14.0 + _CELL_M / 2, _CELL_M)
    gx, gy = np.meshgrid(axis, axis)
    z = _ground_m(gx, gy, slope_deg) + WALL_HEIGHT_M * (wall & _near_wall(gx, gy, 0.0))
    tracer = build_tracer(HeightField(x0_m=axis[0], y0_m=axis[0], cell_m=_CELL_M, z_m=z))
    el, az = np.meshgrid(np.radians(np.linspace(-30, 15, 64)), np.radians(np.arange(0, 360, 0.35)))
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1).reshape(-1, 3)
    t = trace_terrain(tracer, np.zeros(3), d, np.full(d.shape[0], 30.0))
    hit = np.isfinite(t)
    noise = np.random.default_rng(0).normal(0.0, 0.01, int(hit.sum()))
    return d[hit] * (t[hit] + noise)[:, None]


@cache
def _map(slope_deg: float, wall: bool, train: str = "robust") -> MapResult:
    config = MapConfig() if train == "robust" else MapConfig(train=train)
    return build_map(PointCloud(_scan(slope_deg, wall), source="bank"), config)


def _nodes(result: MapResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x, y, z)`` of a 201 × 201 grid of the universe, ``z`` the masked elevation (NaN where
    unreliable)."""
    x0, x1, y0, y1 = result.map.partition.bounds_m
    gx, gy = np.meshgrid(np.linspace(x0, x1, 201), np.linspace(y0, y1, 201))
    x, y = gx.ravel(), gy.ravel()
    return x, y, result.map.masked_elevation(x, y)


def _true_ground_returns(slope_deg: float, wall: bool) -> np.ndarray:
    """Elevations of the returns on the ground in the map's universe (those off the wall's
    footprint, 10 cm to spare)."""
    pts = _scan(slope_deg, wall)
    inside = _map(slope_deg, wall).map.partition.contains(pts[:, 0], pts[:, 1])
    return pts[inside & ~_near_wall(pts[:, 0], pts[:, 1], 0.1), 2]


@pytest.mark.slow
@pytest.mark.parametrize("slope_deg", [20.0, 30.0])
def test_csf_leaves_out_the_upper_bank_that_the_map_follows(
    slope_deg: float, csf_ground: Callable[[np.ndarray], np.ndarray]
) -> None:
    """Why a map above CSF's range is not by itself above the ground on sloped clouds: on a bank
    whose ground is known, CSF's highest ground return lies 1.5-1.9 m below the highest ground
    return in the universe (no other setting tried, `docs/real-scans.md`, keeps all of the 30°
    bank without keeping part of the wall), while the masked map follows the bank to within the
    fit's resolution at its kinks. Catches a map cut at the bank as CSF's ground is (top near
    -0.1 m) and a fit off the true ground. (35° is left out here: its kinks reach -0.288 m.)"""
    pts = _scan(slope_deg, False)
    ground = _true_ground_returns(slope_deg, False)
    assert float(pts[csf_ground(pts), 2].max()) < ground.max() - 1.0  # measured: 1.50, 1.93 m below
    result = _map(slope_deg, False)
    x, y, z = _nodes(result)
    keep = np.isfinite(z)
    err = z[keep] - _ground_m(x[keep], y[keep], slope_deg)
    assert keep.mean() > 0.6  # measured: 75.0 %, 67.0 %
    assert abs(z[keep].max() - ground.max()) < 0.25  # measured: +0.010, +0.166 m (upper kink)
    assert float(np.sqrt(np.mean(err**2))) < 0.03  # measured: 0.012, 0.022 m
    assert err.min() > -0.3 and err.max() < 0.25  # measured: -0.148 ... 0.022, -0.236 ... 0.212 m


@pytest.mark.slow
@pytest.mark.parametrize("slope_deg", [20.0, 30.0, 35.0])
def test_a_wall_on_the_bank_does_not_lift_the_map(slope_deg: float) -> None:
    """The wall's returns lose their pull: the reliable nodes by the wall stay on the true
    ground, the rest of the map moves by millimetres against the same bank without the wall, and
    the wall does not widen the masked range. Catches a fit the wall pulls: least squares on the
    same returns (checked last) lies 0.7-1.3 m above the ground by the wall."""
    with_wall, without = _map(slope_deg, True), _map(slope_deg, False)
    x, y, z = _nodes(with_wall)
    z0 = _nodes(without)[2]
    by_wall = np.isfinite(z) & _near_wall(x, y, 0.3)
    assert by_wall.sum() > 50  # measured: 315, 329, 346
    lift = z[by_wall] - _ground_m(x[by_wall], y[by_wall], slope_deg)
    assert lift.max() < 0.05  # measured: 6.0, 5.3, 5.5 mm
    both = np.isfinite(z) & np.isfinite(z0) & ~_near_wall(x, y, 0.3)
    dz = z[both] - z0[both]
    assert float(np.sqrt(np.mean(dz**2))) < 0.005  # measured: 1.4, 1.3, 1.5 mm
    assert np.abs(dz).max() < 0.08  # measured: 5.3, 4.4, 4.1 cm, 9-10 m from the wall
    keep, keep0 = np.isfinite(z), np.isfinite(z0)
    assert z[keep].max() < z0[keep0].max() + 0.03  # measured: +0.000, -0.115, -0.009 m
    assert z[keep].min() > z0[keep0].min() - 0.03  # measured: -0.005, +0.005, -0.007 m
    pts = with_wall.sample.points_m
    train = pts[with_wall.map.partition.contains(pts[:, 0], pts[:, 1])]
    up = _near_wall(train[:, 0], train[:, 1], 0.0) & (
        train[:, 2] > _ground_m(train[:, 0], train[:, 1], slope_deg) + 0.3
    )
    assert with_wall.ground is not None and up.sum() > 100  # measured: 326, 211, 139
    assert with_wall.ground.obstacle[up].mean() > 0.95  # measured: all of them
    lse = _map(slope_deg, True, "lse").map
    lse_lift = lse.elevation(x[by_wall], y[by_wall]) - _ground_m(x[by_wall], y[by_wall], slope_deg)
    assert float(lse_lift.max()) > 0.5  # measured: 1.28, 0.91, 0.73 m


class _OutsideTrueRangeError(AssertionError):
    """The masked map leaves the true ground's range by more than 5 cm (the xfail's one cause)."""


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    raises=_OutsideTrueRangeError,
    reason=(
        "issue 9's strict range, not met at the bank's kinks (the fit's resolution, with or "
        "without the wall): masked map 0.13-0.27 m below the lowest ground return, up to 0.19 m "
        "above the highest"
    ),
)
@pytest.mark.parametrize("wall", [True, False], ids=["wall", "no-wall"])
@pytest.mark.parametrize("slope_deg", [20.0, 30.0, 35.0])
def test_the_masked_map_within_the_true_grounds_range(slope_deg: float, wall: bool) -> None:
    """Issue 9's check with the true ground for its reference: every reliable elevation within
    the range of the ground returns in the universe, 5 cm to spare. Fails (strict xfail) while
    the miss stays as measured (at most 0.3 m below, 0.25 m above); beyond that a plain
    AssertionError, which the xfail does not expect. Without the wall it misses by as much: the
    kinks, not the wall."""
    z = _nodes(_map(slope_deg, wall))[2]
    z = z[np.isfinite(z)]
    ground = _true_ground_returns(slope_deg, wall)
    below, above = ground.min() - z.min(), z.max() - ground.max()
    # measured below / above, wall: 0.134 / 0.010, 0.215 / 0.054, 0.267 / 0.188 m; without:
    # 0.128 / 0.010, 0.222 / 0.166, 0.260 / 0.194 m (the lowest at x = -3.6 m, by the foot)
    assert below < 0.3 and above < 0.25
    if below > 0.05 or above > 0.05:
        msg = f"masked map {below:.3f} m below the ground's range, {above:.3f} m above"
        raise _OutsideTrueRangeError(msg)
