"""The universe, its peaks and the occupancy cell chosen from the data.

:func:`choose_universe` looks at the returns in the map frame (X right, Y forward, Z up) as seen
from the scanner origin and picks one of three boxes:

``"extent"`` (georeferenced or airborne clouds, views away from +Y)
    when the origin lies farther from the points' XY bounding box than the box's diagonal (at
    least 1 m), or the median elevation angle of the returns is below −60° (a scanner high above,
    near-vertical beams), or neither of the two rules below applies. The box is the 0.5 %–99.5 %
    quantile range of x and of y (it holds about 98 % of the returns), with uniform peaks:
    ``2k`` intervals along the longer side and ``max(1, round(2k · short / long))`` along the
    shorter one.
``"around"`` (spinning lidars, terrestrial laser scanners)
    when the returns' azimuths about the vertical through the origin cover at least 300° (5° bins
    holding at least 1 % of the mean count per bin). The box is ``x, y ∈ [−u_max, u_max]`` with
    the symmetric peaks of eq. 3 on both axes: ``(2k+1)²`` rules.
``"front"`` (the paper's pitching scanner)
    when they cover less than 300° and at least 70 % of the returns lie ahead (``y`` above the
    origin's). The box is the paper's ``x ∈ [−u_max, u_max]``, ``y ∈ [0, u_max]`` with exactly
    the peaks of :meth:`~fuzzyterrain.fuzzy.partition.UnevenPartition.geometric`. The paper's
    scanner sees ``φ ∈ [−135°, 135°]``: its returns cover 270° with 83 % of them ahead, while
    the spinning lidars of ``shared/data`` cover 360° with 46 %–59 % ahead.

Size: ``u_max`` (front, around) is the 80th percentile of the horizontal range, rounded up to
``1, 2 or 5 × 10ⁿ`` m and clamped to ``[1, 1e4]`` m. For the paper's simulated scans that
percentile is 7.8–7.9 m, hence ``u_max = 10`` m (the 90th, 14.2 m, would give 20 m).

Cell: with ``angular_step_rad`` (the angular step of the training sample) the step times the
80th-percentile range, rounded up to ``1, 2 or 5 × 10ⁿ``; otherwise the longer side of the box
over 200, rounded down to ``1, 2 or 5 × 10ⁿ``; the paper's box (front, ``u_max = 10`` m) always
keeps the paper's δ = 0.1 m. The cell lies within ``[longer side / 2000, longer side / 20]``.

Everything is a fixed number of passes over the points (O(n)) and deterministic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import integer, real
from fuzzyterrain._limits import MAX_U_MAX_M, MIN_U_MAX_M
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.training import validate_points
from fuzzyterrain.mapping._universe_kind import (
    KINDS,
    Kind,
    UniverseStatistics,
    auto_kind,
    statistics,
)
from fuzzyterrain.mapping._universe_size import box_peaks, nice_value, occupancy_cell

__all__ = [
    "KINDS",
    "UniverseChoice",
    "UniverseStatistics",
    "choose_universe",
    "nice_value",
    "universe_coverage_message",
]

COVERAGE_WARN_SHARE = 0.1
"""Below this share of the returns in the universe, :func:`universe_coverage_message` speaks."""


@dataclass(frozen=True, slots=True, eq=False)
class UniverseChoice:
    """A universe (box and peaks), its occupancy cell and why they were chosen.

    Attributes
    ----------
    kind : {"front", "around", "extent"}
    x_peaks_m, y_peaks_m : (n_x,), (n_y,) float64
        Strictly increasing peaks in the map frame; the universe is their span.
    cell_m : float
        Occupancy cell of the reliability mask.
    u_max_m : float or None
        Half-width of a front/around box (None for extent).
    reason : str
        One sentence: the rule that decided the kind, the size and the cell, with the numbers.
    statistics : UniverseStatistics
    u_max_given : bool, default False
        Whether ``u_max_m`` was given rather than derived from the ranges.
    """

    kind: Kind
    x_peaks_m: NDArray[np.float64]
    y_peaks_m: NDArray[np.float64]
    cell_m: float
    u_max_m: float | None
    reason: str
    statistics: UniverseStatistics
    u_max_given: bool = False

    def partition(self) -> UnevenPartition:
        """The rule structure on these peaks."""
        return UnevenPartition.from_peaks(self.x_peaks_m, self.y_peaks_m)

    @property
    def bounds_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the universe."""
        x, y = self.x_peaks_m, self.y_peaks_m
        return (float(x[0]), float(x[-1]), float(y[0]), float(y[-1]))


def choose_universe(
    points_m: ArrayLike,
    origin_m: ArrayLike,
    *,
    kind: str = "auto",
    k: int = 7,
    r: float = 1.3,
    u_max_m: float | None = None,
    cell_m: float | None = None,
    angular_step_rad: float | None = None,
) -> UniverseChoice:
    """Choose the universe, its peaks and the occupancy cell from the data (module docstring).

    Parameters
    ----------
    points_m : (n, 3) array_like of float
        Returns in the map frame (X right, Y forward, Z up), metres.
    origin_m : (3,) array_like of float
        Scanner origin in the same frame.
    kind : {"auto", "front", "around", "extent"}, default "auto"
        ``"auto"`` applies the rules of the module docstring; the others force the box.
    k : int, default 7
        MFs on each side of 0 (front, around), or ``2k`` intervals along the longer side
        (extent).
    r : float, default 1.3
        Expansion ratio of eq. 3 (front, around).
    u_max_m : float, optional
        Box half-width (front, around) instead of the one derived from the ranges; an error
        with an extent universe (given or chosen).
    cell_m : float, optional
        Occupancy cell instead of the derived one.
    angular_step_rad : float, optional
        Angular step of the training sample (the raw step divided by the sub-sampling factor p).

    Returns
    -------
    UniverseChoice

    Raises
    ------
    ValueError
        If ``kind`` is unknown, a number is out of range, the points are not ``(n, 3)`` finite,
        or ``u_max_m`` is given for an extent universe.
    """
    pts = validate_points(points_m)
    if pts.shape[0] == 0:
        msg = "points_m must hold at least one point, got none."
        raise ValueError(msg)
    origin = np.asarray(origin_m, dtype=np.float64)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        msg = f"origin_m must be a finite (3,) vector, got {np.asarray(origin_m).tolist()!r}."
        raise ValueError(msg)
    if kind not in KINDS:
        msg = f"kind must be one of {list(KINDS)}, got {kind!r}."
        raise ValueError(msg)
    k = integer("k", k, lo=1, hi=1000)
    if u_max_m is not None:
        u_max_m = real("u_max_m", u_max_m, lo=MIN_U_MAX_M, hi=MAX_U_MAX_M)
    if angular_step_rad is not None:
        angular_step_rad = real(
            "angular_step_rad", angular_step_rad, lo=0.0, lo_open=True, hi=math.pi
        )
    s = statistics(pts, origin)
    chosen: Kind
    if kind == "auto":
        chosen, why = auto_kind(s)
    else:
        chosen, why = kind, f"kind {kind!r} was given"  # type: ignore[assignment]
    if chosen == "extent" and u_max_m is not None:
        msg = (
            f"u_max_m={u_max_m:g} is the half-width of a front or around box, but the universe is "
            f"the data's extent ({why}); use universe='around' or universe='front' with it, or "
            "leave it out."
        )
        raise ValueError(msg)
    x, y, u_max, size = box_peaks(pts, origin, s, chosen, k=k, r=r, u_max_m=u_max_m)
    cell, cell_why = occupancy_cell(
        chosen, u_max, x, y, s, cell_m=cell_m, angular_step_rad=angular_step_rad
    )
    reason = f"{chosen}: {why}; {size}; {cell_why}."
    return UniverseChoice(chosen, x, y, cell, u_max, reason, s, u_max_m is not None)


def universe_coverage_message(points_m: ArrayLike, choice: UniverseChoice) -> str | None:
    """Why few returns lie in the universe and which option fixes it, or None if enough do.

    Parameters
    ----------
    points_m : (n, 3) array_like of float
        The returns in the map frame.
    choice : UniverseChoice

    Returns
    -------
    str or None
        A message when fewer than :data:`COVERAGE_WARN_SHARE` of the returns lie in the universe
        (an error for the caller when none do, a warning otherwise): the data's extent in the map
        frame, the universe and the setting (``universe``, ``u_max_m`` of ``MapConfig``) that
        would hold them.
    """
    pts = validate_points(points_m)
    if not isinstance(choice, UniverseChoice):
        msg = f"choice must be a UniverseChoice, got {type(choice).__name__}."
        raise TypeError(msg)
    x0, x1, y0, y1 = choice.bounds_m
    inside = (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
    n_in, n = int(np.count_nonzero(inside)), int(pts.shape[0])
    if n and n_in >= COVERAGE_WARN_SHARE * n:
        return None
    if n == 0:
        return "no returns to map."
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    data = (
        f"x in [{lo[0]:.6g}, {hi[0]:.6g}], y in [{lo[1]:.6g}, {hi[1]:.6g}], "
        f"z in [{lo[2]:.6g}, {hi[2]:.6g}] m"
    )
    extent = "universe='extent' (the data's bounding box)"
    fixes = [f"{extent} with u_max_m=None" if choice.u_max_given else extent]
    s = choice.statistics
    if choice.kind != "extent":
        need = nice_value(max(s.range_q80_m, 1e-9), up=True)
        if (choice.u_max_m or 0.0) < need <= MAX_U_MAX_M:
            fixes.append(f"u_max_m={need:g} (80 % of the returns lie within {s.range_q80_m:.4g} m)")
        if choice.kind == "front":
            fixes.append("universe='around' (a box around the scanner)")
    return (
        f"{n_in} of {n} returns ({n_in / n:.1%}) lie in the {choice.kind} universe x in "
        f"[{x0:.6g}, {x1:.6g}] m, y in [{y0:.6g}, {y1:.6g}] m; the data span {data} in the map "
        f"frame; use {' or '.join(fixes)}."
    )
