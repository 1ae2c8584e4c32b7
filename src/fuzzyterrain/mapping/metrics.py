"""Accuracy of a fuzzy elevation map against raw scan points (the paper's RMSE)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy.training import validate_points
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap

__all__ = ["Evaluation", "evaluate", "evaluate_inside"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Evaluation:
    """Errors of ``H`` at the raw points inside the universe.

    Attributes
    ----------
    rmse_m : float
        Root mean squared ``z − H(x, y)`` over all raw points in the universe (paper, Table 1).
    raw_points_in_universe : int
    max_abs_error_m : float
    reliable_rmse_m : float
        RMSE over the raw points where the map is trusted (``V >= v_min`` and ``H`` within its
        elevation limits; NaN if there is none).
    reliable_points : int
    """

    rmse_m: float
    raw_points_in_universe: int
    max_abs_error_m: float
    reliable_rmse_m: float
    reliable_points: int


def evaluate(fuzzy_map: FuzzyElevationMap, raw_points_m: ArrayLike) -> Evaluation:
    """RMSE of the map against raw points (all of them that lie in the universe).

    Parameters
    ----------
    fuzzy_map : FuzzyElevationMap
    raw_points_m : (n, 3) array_like of float
        Every raw point of the scan (not the training subset), metres.

    Returns
    -------
    Evaluation
    """
    if not isinstance(fuzzy_map, FuzzyElevationMap):
        msg = f"fuzzy_map must be a FuzzyElevationMap, got {type(fuzzy_map).__name__}."
        raise TypeError(msg)
    pts = validate_points(raw_points_m, name="raw_points_m")
    inside = fuzzy_map.partition.contains(pts[:, 0], pts[:, 1])
    return _scores(fuzzy_map, pts if inside.all() else pts[inside], None)


def evaluate_inside(
    fuzzy_map: FuzzyElevationMap,
    sel: NDArray[np.float64],
    *,
    elevation_m: NDArray[np.float64] | None = None,
) -> Evaluation:
    """:func:`evaluate` for finite ``(n, 3)`` points already known to lie in the universe;
    ``elevation_m``, ``(n,)``: ``H`` at those points when the caller has it already.

    Raises
    ------
    ValueError
        If ``sel`` is not such an array (not finite, or a point outside the universe).
    TrainingError
        If ``sel`` is empty.
    """
    if not isinstance(fuzzy_map, FuzzyElevationMap):
        msg = f"fuzzy_map must be a FuzzyElevationMap, got {type(fuzzy_map).__name__}."
        raise TypeError(msg)
    sel = validate_points(sel, name="sel")
    x0, x1, y0, y1 = fuzzy_map.partition.bounds_m
    if sel.shape[0] and not (
        x0 <= sel[:, 0].min()
        and sel[:, 0].max() <= x1
        and y0 <= sel[:, 1].min()
        and sel[:, 1].max() <= y1
    ):
        msg = (
            f"sel must lie in the universe x in [{x0:g}, {x1:g}] m, y in [{y0:g}, {y1:g}] m; "
            "use evaluate() for points anywhere."
        )
        raise ValueError(msg)
    return _scores(fuzzy_map, sel, elevation_m)


def _scores(
    fuzzy_map: FuzzyElevationMap,
    sel: NDArray[np.float64],
    elevation_m: NDArray[np.float64] | None,
) -> Evaluation:
    """The :class:`Evaluation` of validated points in the universe (``elevation_m`` checked)."""
    if sel.shape[0] == 0:
        msg = "no raw point lies inside the map's universe; cannot compute an RMSE."
        raise TrainingError(msg)
    if elevation_m is None:
        z, v = fuzzy_map.elevation_and_reliability(sel[:, 0], sel[:, 1])
    else:
        z = np.asarray(elevation_m, dtype=np.float64)
        if z.shape != (sel.shape[0],):
            msg = f"elevation_m must have shape ({sel.shape[0]},), got {z.shape}."
            raise ValueError(msg)
        bad = int(np.count_nonzero(~np.isfinite(z)))
        if bad:
            msg = f"elevation_m must be finite (H inside the universe), got {bad} non-finite."
            raise ValueError(msg)
        v = fuzzy_map.reliability(sel[:, 0], sel[:, 1])
    err = sel[:, 2] - z
    sq = err * err
    reliable = fuzzy_map.trusted(z, v)
    n_rel = int(np.count_nonzero(reliable))
    return Evaluation(
        rmse_m=float(np.sqrt(np.mean(sq))),
        raw_points_in_universe=int(sel.shape[0]),
        max_abs_error_m=float(np.max(np.abs(err))),
        reliable_rmse_m=float(np.sqrt(sq[reliable].mean())) if n_rel else float("nan"),
        reliable_points=n_rel,
    )
