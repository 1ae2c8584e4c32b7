"""The size of the universe box (its peaks) and the occupancy cell, estimated from the data.

The rules are those of :mod:`fuzzyterrain.mapping.universe` (Size, Cell).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import real
from fuzzyterrain.fuzzy.partition import uneven_peaks
from fuzzyterrain.mapping._universe_kind import Kind, UniverseStatistics
from fuzzyterrain.mapping.reliability import DEFAULT_CELL_M

__all__ = ["box_peaks", "extent_peaks", "nice_value", "occupancy_cell"]

EXTENT_QUANTILES = (0.005, 0.995)
U_MAX_LIMITS_M = (1.0, 1e4)
_PAPER_U_MAX_M = 10.0


def nice_value(value: float, *, up: bool) -> float:
    """``value > 0`` rounded up (or down) to ``1, 2 or 5 × 10ⁿ``."""
    value = real("value", value, lo=0.0, lo_open=True)
    exp = math.floor(math.log10(value))
    steps = [m * 10.0**e for e in (exp - 1, exp, exp + 1) for m in (1, 2, 5)]
    eps = 1e-9 * value  # 0.1 stays 0.1 despite log10 rounding
    if up:
        return min(s for s in steps if s >= value - eps)
    return max(s for s in steps if s <= value + eps)


def extent_peaks(
    pts: NDArray[np.float64], k: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Uniform peaks over the 0.5 %–99.5 % quantile box: ``2k`` intervals along its longer side.

    A cloud of fewer than 200 returns, where 0.5 % is less than one return, spans its extent
    instead (was: a cloud of 5 returns kept 1, its extreme x and y cut by the interpolated
    quantiles).
    """
    if pts.shape[0] * EXTENT_QUANTILES[0] < 1.0:
        q = np.stack([pts[:, :2].min(axis=0), pts[:, :2].max(axis=0)])
    else:
        q = np.quantile(pts[:, :2], EXTENT_QUANTILES, axis=0)  # (2, 2): rows lo, hi
    span = np.maximum(q[1] - q[0], U_MAX_LIMITS_M[0])  # at least 1 m per side
    q[1] = np.maximum(q[1], q[0] + span)  # q0 + (q1 - q0) may round 1 ulp below q1
    long_axis = int(np.argmax(span))
    n = [0, 0]
    n[long_axis] = 2 * k
    n[1 - long_axis] = max(1, round(2 * k * float(span[1 - long_axis] / span[long_axis])))
    x = np.linspace(q[0, 0], q[1, 0], n[0] + 1)
    y = np.linspace(q[0, 1], q[1, 1], n[1] + 1)
    return x, y


def box_peaks(
    pts: NDArray[np.float64],
    origin: NDArray[np.float64],
    s: UniverseStatistics,
    chosen: Kind,
    *,
    k: int,
    r: float,
    u_max_m: float | None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], float | None, str]:
    """Peaks of the ``chosen`` box, its half-width (None for extent) and why (one clause)."""
    u_max: float | None = None
    if chosen == "extent":
        x, y = extent_peaks(pts, k)
        size = f"the 0.5 %–99.5 % quantiles of x and y, {x.size} × {y.size} uniform peaks"
    else:
        if u_max_m is None:
            lo_u, hi_u = U_MAX_LIMITS_M
            u_max = min(max(nice_value(max(s.range_q80_m, 1e-9), up=True), lo_u), hi_u)
            size = (
                f"u_max {u_max:g} m from the 80th-percentile horizontal range {s.range_q80_m:.3g} m"
            )
        else:
            u_max = u_max_m
            size = f"u_max {u_max:g} m as given"
        x = uneven_peaks(k, r, u_max, symmetric=True) + origin[0]
        y = uneven_peaks(k, r, u_max, symmetric=chosen == "around") + origin[1]
    return x, y, u_max, size


def occupancy_cell(
    chosen: Kind,
    u_max: float | None,
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    s: UniverseStatistics,
    *,
    cell_m: float | None,
    angular_step_rad: float | None,
) -> tuple[float, str]:
    """The occupancy cell of the box with peaks ``x``, ``y``, and why (one clause)."""
    longest = max(float(x[-1] - x[0]), float(y[-1] - y[0]))
    if cell_m is not None:
        cell = real("cell_m", cell_m, lo=0.0, lo_open=True)
        cell_why = f"cell {cell:g} m as given"
    elif chosen == "front" and u_max == _PAPER_U_MAX_M:
        cell, cell_why = DEFAULT_CELL_M, f"cell {DEFAULT_CELL_M:g} m: the paper's box and δ"
    elif angular_step_rad is not None and chosen != "extent":
        raw = angular_step_rad * s.range_q80_m
        cell = min(max(nice_value(max(raw, 1e-9), up=True), longest / 2000), longest / 20)
        cell_why = (
            f"cell {cell:g} m from the angular step {angular_step_rad:.3g} rad x "
            f"{s.range_q80_m:.3g} m"
        )
    else:
        cell = nice_value(longest / 200, up=False)
        cell_why = f"cell {cell:g} m: the box's longer side {longest:.4g} m / 200"
    return cell, cell_why
