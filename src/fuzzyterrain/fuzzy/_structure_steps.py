"""The steps of the structure search and the raw-return shares (see :mod:`.structure`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import rectangle
from fuzzyterrain.fuzzy._structure_fit import AxisLocation, fit_candidate, locate_axis
from fuzzyterrain.fuzzy.partition import UnevenPartition, uneven_peaks

__all__ = [
    "CANDIDATE_INTERVALS",
    "MAX_FAILED_ROUNDS",
    "MIN_GAIN",
    "POINTS_PER_SHARE_CELL",
    "R_SWEEP",
    "Scorer",
    "StructureCandidate",
    "greedy",
    "n_parameters",
    "sample_shares",
    "sweeps",
]

CANDIDATE_INTERVALS = 1
"""Intervals per axis, by residual energy, that get proposed peaks at each step."""
MIN_GAIN = 1e-3
"""Least relative decrease of the score for which an insertion is kept."""
MAX_FAILED_ROUNDS = 3
"""Rounds in a row without a kept insertion after which the refinement stops."""
POINTS_PER_SHARE_CELL = 16
"""Training points per grid cell of :func:`raw_shares` (on average)."""
R_SWEEP = (1.1, 1.2, 1.3, 1.45, 1.6, 2.0)
"""Expansion ratios of the eq. 3 sweep."""
_START = (3, 2)


def n_parameters(nx: int, ny: int) -> int:
    """Parameters of an ``nx × ny`` structure as the paper counts them."""
    return nx * ny + nx + ny


@dataclass(frozen=True, slots=True)
class StructureCandidate:
    """One structure the search scored.

    Attributes
    ----------
    x_peaks_m, y_peaks_m : tuple of float
        Strictly increasing peaks.
    parameters : int
    score_m2 : float
        Leave-one-out mean squared error (weighted by the score weights), m².
    source : str
        ``"start"``, ``"insert x 1.23"`` (greedy step), ``"uniform 9x5"``, ``"eq3 k=7 r=1.3"``
        or ``"reference"``.
    """

    x_peaks_m: tuple[float, ...]
    y_peaks_m: tuple[float, ...]
    parameters: int
    score_m2: float
    source: str

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_x, n_y)`` MFs."""
        return (len(self.x_peaks_m), len(self.y_peaks_m))

    @property
    def rmse_estimate_m(self) -> float:
        """``sqrt(score_m2)``: the predicted RMSE at points the fit did not see, metres."""
        return math.sqrt(self.score_m2)

    def partition(self) -> UnevenPartition:
        """The rule structure."""
        return UnevenPartition.from_peaks(self.x_peaks_m, self.y_peaks_m)


class Scorer:
    """Fits and records candidates on fixed training data (``v``: score weights or None)."""

    def __init__(
        self,
        x: NDArray[np.float64],
        y: NDArray[np.float64],
        z: NDArray[np.float64],
        w: NDArray[np.float64],
        v: NDArray[np.float64] | None,
        ridge: float,
    ) -> None:
        self.x, self.y, self.z, self.w, self.v, self.ridge = x, y, z, w, v, ridge
        self.candidates: list[StructureCandidate] = []

    def score(
        self, xl: AxisLocation, yl: AxisLocation, source: str
    ) -> tuple[StructureCandidate, NDArray[np.float64]]:
        fit = fit_candidate(xl, yl, self.z, self.w, ridge=self.ridge, score_weights=self.v)
        px, py = xl.peaks_m, yl.peaks_m
        cand = StructureCandidate(
            tuple(px.tolist()),
            tuple(py.tolist()),
            n_parameters(px.size, py.size),
            fit.loo_m2,
            source,
        )
        self.candidates.append(cand)
        return cand, fit.residuals_m

    def peaks(self, px: NDArray[np.float64], py: NDArray[np.float64], source: str) -> None:
        self.score(locate_axis(px, self.x), locate_axis(py, self.y), source)


def proposals(
    loc: AxisLocation, energy_w: NDArray[np.float64], u: NDArray[np.float64], tabu: set[float]
) -> list[tuple[float, float]]:
    """``(interval's lower peak, new peak)`` in the :data:`CANDIDATE_INTERVALS` intervals of
    largest residual energy whose lower peak is not in ``tabu`` (see the module doc)."""
    peaks = loc.peaks_m
    n_int = peaks.size - 1
    energy = np.bincount(loc.index, energy_w, minlength=n_int)
    moment = np.bincount(loc.index, energy_w * u, minlength=n_int)
    min_width = 1e-6 * float(peaks[-1] - peaks[0])
    out: list[tuple[float, float]] = []
    open_ = [i for i in np.argsort(-energy, kind="stable") if float(peaks[i]) not in tabu]
    for i in open_[:CANDIDATE_INTERVALS]:
        lo, hi = float(peaks[i]), float(peaks[i + 1])
        width = hi - lo
        if energy[i] <= 0 or width < 4 * min_width:
            continue
        mid = 0.5 * (lo + hi)
        centroid = min(max(float(moment[i] / energy[i]), lo + width / 4), hi - width / 4)
        out.append((lo, mid))
        if abs(centroid - mid) > width / 8:
            out.append((lo, centroid))
    return out


def greedy(
    s: Scorer, bounds: tuple[float, float, float, float], budget: int, target: float | None
) -> tuple[list[int], str]:
    """Step 1 of :mod:`~fuzzyterrain.fuzzy.structure`: the indices of the kept candidates in
    ``s.candidates`` and why the refinement stopped.

    An interval whose proposals were all rejected is not proposed again (while it exists), so a
    region of pure noise, whose residual energy stays largest, does not stop the refinement
    elsewhere; the refinement stops after :data:`MAX_FAILED_ROUNDS` rejected rounds in a row.
    """
    x0, x1, y0, y1 = bounds
    shape = _START if n_parameters(*_START) <= budget else (2, 2)
    xl = locate_axis(np.linspace(x0, x1, shape[0]), s.x)
    yl = locate_axis(np.linspace(y0, y1, shape[1]), s.y)
    current, resid = s.score(xl, yl, "start")
    path = [len(s.candidates) - 1]
    tabu: dict[str, set[float]] = {"x": set(), "y": set()}
    failed = 0
    while True:
        if target is not None and current.rmse_estimate_m <= target:
            return path, f"target met: sqrt(score) {current.rmse_estimate_m:.4g} m"
        nx, ny = xl.peaks_m.size, yl.peaks_m.size
        energy_w = (s.w if s.v is None else s.v) * resid * resid
        best: tuple[StructureCandidate, NDArray[np.float64], AxisLocation, AxisLocation] | None
        best, tried = None, []
        for axis, loc, u in (("x", xl, s.x), ("y", yl, s.y)):
            if n_parameters(nx + (axis == "x"), ny + (axis == "y")) > budget:
                continue
            for lo, pos in proposals(loc, energy_w, u, tabu[axis]):
                tried.append((axis, lo))
                new = locate_axis(np.sort(np.append(loc.peaks_m, pos)), u)
                pair = (new, yl) if axis == "x" else (xl, new)
                cand, r = s.score(*pair, f"insert {axis} {pos:.6g}")
                if best is None or cand.score_m2 < best[0].score_m2:
                    best = (cand, r, *pair)
        if best is None:
            if n_parameters(nx + 1, ny) > budget and n_parameters(nx, ny + 1) > budget:
                return path, "parameter budget reached"
            return path, "no interval left to refine"
        if best[0].score_m2 < (1 - MIN_GAIN) * current.score_m2:
            current, resid, xl, yl = best
            path.append(s.candidates.index(current))
            failed = 0
            continue
        failed += 1
        if failed >= MAX_FAILED_ROUNDS:
            return path, (
                f"no insertion lowered the score by {MIN_GAIN:g} or more in "
                f"{MAX_FAILED_ROUNDS} rounds"
            )
        for axis, lo in tried:
            tabu[axis].add(lo)


def sweeps(s: Scorer, reference: UnevenPartition, budget: int) -> None:
    """Step 2 of :mod:`~fuzzyterrain.fuzzy.structure`: score the uniform grids, the eq. 3
    family and the reference."""
    x0, x1, y0, y1 = reference.bounds_m
    aspect = (x1 - x0) / (y1 - y0)
    for nx in range(2, budget):
        ny = (budget - nx) // (nx + 1)
        if ny < 2:
            break
        if 1 / 3 <= ((ny - 1) * aspect) / (nx - 1) <= 3:
            s.peaks(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny), f"uniform {nx}x{ny}")
    front = math.isclose(x0, -x1) and y0 == 0 and math.isclose(x1, y1)
    around = math.isclose(x0, -x1) and math.isclose(y0, -y1) and math.isclose(x1, y1)
    if front or around:
        ky = 2 if around else 1
        k = max(
            (k for k in range(1, 1001) if n_parameters(2 * k + 1, ky * k + 1) <= budget), default=0
        )
        for r in R_SWEEP if k else ():
            if r ** max(k - 1, 1) > 1e9:
                continue
            px = uneven_peaks(k, r, x1, symmetric=True)
            s.peaks(
                px, px if around else uneven_peaks(k, r, x1, symmetric=False), f"eq3 k={k} r={r:g}"
            )
    if reference.n_parameters <= budget:
        s.peaks(reference.x.peaks_m, reference.y.peaks_m, "reference")


def sample_shares(
    train_m: ArrayLike,
    bounds_m: tuple[float, float, float, float],
    *,
    raw_m: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """What each training point stands for: raw returns, or area, from densities on a grid.

    The paper's objective is the RMSE over all raw returns; a spherical sample under-represents
    where they are dense. A ground model is judged over the area instead (e.g. at the nodes of a
    grid). As ``score_weights`` of :func:`~fuzzyterrain.fuzzy.structure.search_structure` these
    shares make the score estimate the one or the other. The universe is cut into cells holding
    about :data:`POINTS_PER_SHARE_CELL` training points on average; each training point gets
    (raw returns in its cell) / (training points in its cell), or 1 / (training points in its
    cell) without ``raw_m``. Only positions are used, never elevations.

    Parameters
    ----------
    train_m : (n, 2) or (n, 3) array_like of float
        Training points (those outside ``bounds_m`` count in the nearest cell).
    bounds_m : (float, float, float, float)
        ``(x_min, x_max, y_min, y_max)`` of the universe, ``min < max``.
    raw_m : (m, 2) or (m, 3) array_like of float, optional
        Raw returns (those outside ``bounds_m`` are ignored); default: shares of the area.

    Returns
    -------
    (n,) float64
        Shares ``>= 0``.

    Raises
    ------
    TypeError
        If ``bounds_m`` is not a sequence of 4 numbers.
    ValueError
        If the points are not ``(n, 2)`` or ``(n, 3)``, or ``bounds_m`` is not finite with
        ``min < max``.
    """
    t = _xy("train_m", train_m)
    x0, x1, y0, y1 = rectangle("bounds_m", bounds_m)
    side = math.sqrt((x1 - x0) * (y1 - y0) * POINTS_PER_SHARE_CELL / max(t.shape[0], 1))
    nx, ny = max(math.ceil((x1 - x0) / side), 1), max(math.ceil((y1 - y0) / side), 1)

    def cell(a: NDArray[np.float64]) -> NDArray[np.intp]:
        i = np.clip(((a[:, 0] - x0) / (x1 - x0) * nx).astype(np.intp), 0, nx - 1)
        j = np.clip(((a[:, 1] - y0) / (y1 - y0) * ny).astype(np.intp), 0, ny - 1)
        return np.asarray(i * ny + j, dtype=np.intp)

    ct = cell(t)
    n_train = np.bincount(ct, minlength=nx * ny)
    if raw_m is None:
        return np.asarray(1.0 / n_train[ct], dtype=np.float64)
    r = _xy("raw_m", raw_m)
    r = r[(r[:, 0] >= x0) & (r[:, 0] <= x1) & (r[:, 1] >= y0) & (r[:, 1] <= y1)]
    n_raw = np.bincount(cell(r), minlength=nx * ny)
    return np.asarray(n_raw[ct] / n_train[ct], dtype=np.float64)


def _xy(name: str, value: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(value, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] not in (2, 3) or not np.isfinite(a[:, :2]).all():
        msg = f"{name} must be finite with shape (n, 2) or (n, 3), got shape {a.shape}."
        raise ValueError(msg)
    return a
