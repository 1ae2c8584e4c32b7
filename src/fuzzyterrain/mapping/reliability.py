"""Fuzzy reliability mask ``v = V(x, y)``: where the ground was observed, or the paper's density.

*Seen* (:func:`fit_seen`, the default). ``V`` says "``H`` is confirmed by observations here". With
the robust ground fit (``MapConfig.train="robust"``, the default) a raw return counts as ground
seen only if it lies on the surface: ``|z − H(x, y)| <= (c + t)·σ`` (:func:`ground_returns`; ``σ``
the robust scale :attr:`~fuzzyterrain.fuzzy.robust.GroundFit.scale_m`, ``c + t = 4`` the band and
taper of :class:`~fuzzyterrain.fuzzy.robust.RobustSettings`). Returns higher above ``H`` are the
robust fit's obstacles (a wall, a trunk, a person): they do not make the ground under or behind
them seen. Returns as far below ``H`` contradict ``H`` (the surface passes above an observed
point): they do not confirm it either. Nor do returns in occupancy cells where ``H`` is steeper
on average (:func:`~fuzzyterrain.fuzzy.faces.cell_slopes`) than
``MapConfig.max_ground_slope_deg`` (40°, about the angle of repose of gravel, the steepest loose
ground; measured against the map frame's Z axis): such a surface rests on the face of a
structure (where the foot of a wall is hidden behind bushes, the lowest returns of its face rise
at 40–55° and the robust fit takes them as the ground), or on ground too steep for any ground
robot; ``V`` then says "not confirmed as ground" instead of certifying a climb up a wall. With
``train="lse"`` or ``"hybrid"`` there is no ground model to confirm, and every raw return counts
(the occupancy of all returns).

The occupancy grid of cell ``δ`` of those returns in the universe is fitted by least squares with
a zero-order Sugeno model of its own: uniform triangular MFs ``m δ`` apart
(:func:`seen_partition`, ``m >= SEEN_PEAK_CELLS``). The cell centres form a full tensor grid, so
the least-squares consequents are ``Mx⁺ O (My⁺)ᵀ`` (``Mx``, ``My`` the 1-D memberships of the
centres, ``⁺`` the pseudo-inverse, ``O`` the 0/1 grid), clipped to ``[0, 1]``. With all raw
returns (not a sub-sample) ``V`` depends on the sub-sampling factor ``p`` only through ``H``, and
since each MF's support (6 δ) spans the gap between two scan lines of fully seen ground far from
the scanner, ``V`` stays near 1 there, while gaps of about half a metre and more without a ground
return (the shadow behind an obstacle or a hill, the footprint of a wall, the ground beyond the
last return) fall below ``v_min``.

*Paper* (:func:`fit_reliability`, ``MapConfig(reliability="paper")``, section 2.3). An
occupancy grid of cell size ``δ`` over the universe marks with 1 the cells that hold a training
point and with 0 the others; ``V`` is the zero-order Sugeno model with the elevation map's rule
structure fitted to all cell centres. The consequents are found by least squares bounded to
``[0, 1]``, so ``V`` — at every point a convex combination of consequents — lies in ``[0, 1]``.

The fit is the normal equations of the cell centres with targets 0/1
(:meth:`~fuzzyterrain.fuzzy.normal_equations.NormalEquations.from_grid`: the centres form a full
tensor grid, so the normal matrix is the Kronecker product of two tiny 1-D matrices) solved with
bounds; the ridge pulls toward the occupied fraction, as the elevation's toward the mean elevation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import real, spacing
from fuzzyterrain._coordinates import real_array
from fuzzyterrain._limits import DEFAULT_CELL_M, DEFAULT_MAX_GROUND_SLOPE_DEG
from fuzzyterrain.fuzzy._threads import one_blas_thread
from fuzzyterrain.fuzzy.faces import cell_slopes, steepest_in_cells
from fuzzyterrain.fuzzy.normal_equations import DEFAULT_RIDGE, NormalEquations
from fuzzyterrain.fuzzy.partition import (
    MAX_RULES,
    TriangularPartition,
    UnevenPartition,
    checked_partition,
)
from fuzzyterrain.fuzzy.robust import RobustSettings
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.fuzzy.training import validate_points

__all__ = [
    "DEFAULT_CELL_M",
    "SEEN_BAND",
    "SEEN_PEAK_CELLS",
    "OccupancyGrid",
    "check_cell_m",
    "fit_reliability",
    "fit_seen",
    "ground_returns",
    "occupancy_grid",
    "seen_partition",
]

MAX_CELLS = 5e7
"""Largest occupancy grid accepted (a boolean grid of 50 MB)."""
_ROBUST = RobustSettings()  # the settings of the robust fitter (mapping.stages)
SEEN_BAND = _ROBUST.band + _ROBUST.taper
"""Half-width of the band about the robust ``H``, in units of its scale ``σ``, of the returns
that count as ground seen (``c + t``: the robust fit's obstacles lie above it)."""
SEEN_PEAK_CELLS = 3
"""Fewest occupancy cells between the peaks of the seen ``V`` (so that each MF's support, 6 δ
wide, spans the gap between two scan lines of fully seen ground far from the scanner)."""


@dataclass(frozen=True, slots=True, eq=False)
class OccupancyGrid:
    """Binary occupancy of the universe.

    Parameters
    ----------
    x_centres_m : (n_cx,) float64
    y_centres_m : (n_cy,) float64
        Cell centres; the cells tile the universe exactly (size ``span / n`` ≈ ``cell_m``).
    occupied : (n_cx, n_cy) bool
        Whether the cell holds at least one point.
    """

    x_centres_m: NDArray[np.float64]
    y_centres_m: NDArray[np.float64]
    occupied: NDArray[np.bool_]

    @property
    def fraction_occupied(self) -> float:
        """Share of occupied cells."""
        return float(self.occupied.mean())


def _centres(part: TriangularPartition, cell_m: float) -> tuple[NDArray[np.float64], float]:
    span = part.upper_m - part.lower_m
    n = max(1, round(span / cell_m))
    size = span / n
    return np.asarray(part.lower_m + (np.arange(n) + 0.5) * size, dtype=np.float64), size


def check_cell_m(partition: UnevenPartition, cell_m: float) -> float:
    """Validate an occupancy cell size for the universe of ``partition``; returns it as float."""
    return spacing(
        "cell_m",
        cell_m,
        checked_partition(partition).bounds_m,
        max_count=MAX_CELLS,
        what="occupancy cells over the universe",
        nodes=False,
    )


def occupancy_grid(
    points_m: ArrayLike, partition: UnevenPartition, *, cell_m: float = DEFAULT_CELL_M
) -> OccupancyGrid:
    """Occupancy grid of the points' XY over the universe.

    Parameters
    ----------
    points_m : (n, 2) or (n, 3) array_like of float
        Points (only x and y are used); points outside the universe are ignored.
    partition : UnevenPartition
        Defines the universe.
    cell_m : float, default 0.1
        Cell size δ in metres (> 0, at most the universe's smaller side).

    Returns
    -------
    OccupancyGrid
    """
    cell_m = check_cell_m(partition, cell_m)
    x0, _, y0, _ = partition.bounds_m
    pts = real_array("points_m", points_m, "coordinates in metres", points=True)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        msg = f"points_m must have shape (n, 2) or (n, 3), got {pts.shape}."
        raise ValueError(msg)
    if not np.isfinite(pts[:, :2].sum()):  # one pass; as fit_reliability, never dropped silently
        bad = int(np.count_nonzero(~np.isfinite(pts[:, :2]).all(axis=1)))
        msg = f"points_m must have finite x, y; {bad} of {len(pts)} rows hold NaN or inf."
        raise ValueError(msg)
    xc, sx = _centres(partition.x, float(cell_m))
    yc, sy = _centres(partition.y, float(cell_m))
    x, y = pts[:, 0], pts[:, 1]
    inside = partition.contains(x, y)
    cx = np.minimum(((x[inside] - x0) / sx).astype(np.intp), xc.size - 1)
    cy = np.minimum(((y[inside] - y0) / sy).astype(np.intp), yc.size - 1)
    occupied = np.zeros(xc.size * yc.size, dtype=bool)
    occupied[cx * yc.size + cy] = True
    return OccupancyGrid(xc, yc, occupied.reshape(xc.size, yc.size))


def fit_reliability(
    points_m: ArrayLike,
    partition: UnevenPartition,
    *,
    cell_m: float = DEFAULT_CELL_M,
    ridge: float = DEFAULT_RIDGE,
) -> SugenoSurface:
    """Fit the fuzzy reliability mask to the occupancy grid of the training points.

    Parameters
    ----------
    points_m : (n, 3) array_like of float
        Training (sub-sampled) points, metres.
    partition : UnevenPartition
        Rule structure, the elevation map's.
    cell_m : float, default 0.1
        Occupancy cell size δ, metres.
    ridge : float, default 1e-6
        Ridge weight, as for the elevation (toward the occupied fraction of the cells).

    Returns
    -------
    SugenoSurface
        ``V`` with consequents in ``[0, 1]``.
    """
    pts = validate_points(points_m)
    grid = occupancy_grid(pts, partition, cell_m=cell_m)
    equations = NormalEquations.from_grid(
        partition, grid.x_centres_m, grid.y_centres_m, grid.occupied.astype(np.float64)
    )
    # bounded least squares: min ‖A a − v‖² + ridge ‖a − mean v‖², 0 ≤ a ≤ 1
    return SugenoSurface(partition, equations.solve(ridge=ridge, bounds=(0.0, 1.0)))


def seen_partition(partition: UnevenPartition, cell_m: float) -> UnevenPartition:
    """The partition of the seen ``V``: uniform peaks spanning the universe of ``partition``,
    ``m · cell_m`` apart with the smallest integer ``m >= SEEN_PEAK_CELLS`` that keeps at most
    ``MAX_RULES`` rules (``round(span / (m · cell_m))`` intervals per axis, at least one)."""
    cell_m = check_cell_m(partition, cell_m)
    x0, x1, y0, y1 = partition.bounds_m
    m = SEEN_PEAK_CELLS
    while True:
        nx, ny = (max(1, round(span / (m * cell_m))) for span in (x1 - x0, y1 - y0))
        if (nx + 1) * (ny + 1) <= MAX_RULES:
            return UnevenPartition.from_peaks(
                np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1)
            )
        m += 1


def fit_seen(
    points_m: ArrayLike,
    partition: UnevenPartition,
    *,
    cell_m: float = DEFAULT_CELL_M,
    ground: SugenoSurface | None = None,
    max_slope_deg: float = DEFAULT_MAX_GROUND_SLOPE_DEG,
) -> SugenoSurface:
    """The reliability ``V`` of where the ground was observed (module docstring).

    Parameters
    ----------
    points_m : (n, 2) or (n, 3) array_like of float
        The raw returns that count as ground seen, metres (only x and y are used; all of them,
        not a sub-sample: :func:`ground_returns` of the raw returns with the robust fit, every
        raw return otherwise); points outside the universe are ignored.
    partition : UnevenPartition
        Defines the universe (the elevation map's).
    cell_m : float, default 0.1
        Occupancy cell δ, metres (> 0, at most the universe's smaller side).
    ground : SugenoSurface, optional
        The ground surface ``H`` (over the same universe): a cell where its mean slope (from
        ``H`` at the cell's corners) exceeds ``max_slope_deg`` counts as not seen. None: no
        slope limit.
    max_slope_deg : float, default 40
        Steepest ground that returns confirm, degrees (in (0, 90]; 90: no limit;
        ``MapConfig.max_ground_slope_deg``).

    Returns
    -------
    SugenoSurface
        ``V`` on :func:`seen_partition`, consequents in ``[0, 1]``.
    """
    steepest = real("max_slope_deg", max_slope_deg, lo=0.0, lo_open=True, hi=90.0)
    grid = occupancy_grid(points_m, partition, cell_m=cell_m)
    occupied = grid.occupied
    if ground is not None:
        if not isinstance(ground, SugenoSurface):
            msg = f"ground must be a SugenoSurface or None, got {type(ground).__name__}."
            raise TypeError(msg)
        if not np.array_equal(ground.partition.bounds_m, partition.bounds_m):
            msg = (
                f"ground must cover the universe {list(partition.bounds_m)}, got one on "
                f"{list(ground.partition.bounds_m)}."
            )
            raise ValueError(msg)
        tan = np.tan(np.radians(steepest))
        if steepest < 90.0 and steepest_in_cells(ground.partition, ground.consequents).max() > tan:
            slopes = cell_slopes(ground, grid.x_centres_m.size, grid.y_centres_m.size)
            occupied = occupied & (slopes <= tan)
    part = seen_partition(partition, cell_m)
    mx, my = part.x.memberships(grid.x_centres_m), part.y.memberships(grid.y_centres_m)
    # the least-squares (minimum-norm) a of (Mx ⊗ My) vec(a) = vec(O) is Mx⁺ O (My⁺)ᵀ
    with one_blas_thread():  # small SVDs: 2 threads on a busy 2-core machine cost 100x
        a = np.linalg.lstsq(mx, occupied.astype(np.float64), rcond=None)[0]
        a = np.linalg.lstsq(my, a.T, rcond=None)[0].T
    return SugenoSurface(part, np.clip(a, 0.0, 1.0))


def ground_returns(
    points_m: ArrayLike, elevation_m: ArrayLike, *, tolerance_m: float
) -> NDArray[np.bool_]:
    """Which points lie on the surface: ``|z − H(x, y)| <= tolerance_m`` (module docstring).

    Parameters
    ----------
    points_m : (n, 3) array_like of float
        Raw returns, metres.
    elevation_m : (n,) array_like of float
        The ground surface ``H`` at each point's ``(x, y)``, metres (e.g.
        ``SugenoSurface.__call__``; NaN outside its universe). The caller evaluates it, so that
        the pipeline evaluates ``H`` at the raw returns once for this and for the RMSE.
    tolerance_m : float
        Largest distance above or below ``H``, metres (> 0; the pipeline uses ``(c + t)·σ``).

    Returns
    -------
    (n,) bool
        ``True`` for the returns on the ground; ``False`` above it, below it, or where ``H`` is
        NaN (outside the universe).
    """
    pts = validate_points(points_m)
    h = real_array("elevation_m", elevation_m, "elevations in metres")
    if h.shape != (pts.shape[0],):
        msg = f"elevation_m must have shape ({pts.shape[0]},) (one per point), got {h.shape}."
        raise ValueError(msg)
    tol = real("tolerance_m", tolerance_m, lo=0.0, lo_open=True)
    with np.errstate(invalid="ignore"):  # NaN outside the universe compares False
        return np.asarray(np.abs(pts[:, 2] - h) <= tol)
