"""Checks of a map's training set against the raw data, and the fallbacks they lead to.

:func:`~fuzzyterrain.mapping.pipeline.build_map` checks the training set against the raw data:
fewer than :data:`MIN_TRAINING_POINTS` training points raise
:class:`~fuzzyterrain.errors.TrainingError`; fewer training points than rules, training points
below :data:`MIN_KEPT_FRACTION` · p² of the raw points in the universe (sub-sampling that lost
nearly everything, typically through gross outliers), wild consequents and a robust ground fit
stopped at its cap of iterations (:func:`unconverged_message`) are reported as
:class:`~fuzzyterrain.errors.FitWarning`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.errors import ScanFormatError, TrainingError
from fuzzyterrain.fuzzy.extension import follow_neighbours
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import GroundFit
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.stages import ScanSource
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.origin import check_origin, origin_distance_m

__all__ = [
    "MIN_KEPT_FRACTION",
    "MIN_TRAINING_POINTS",
    "elevation_limits",
    "has_scanner",
    "rules_without_data_follow_neighbours",
    "training_problems",
    "unconverged_message",
    "wild_consequents",
    "wild_message",
]

MIN_TRAINING_POINTS = 4
"""Fewest training points in the universe :func:`build_map` fits (one cell's four consequents)."""
MIN_KEPT_FRACTION = 0.01
""":func:`build_map` warns when fewer than ``MIN_KEPT_FRACTION · p²`` of the raw points in the
universe are training points. Spherical sub-sampling keeps about ``p² / a`` of them for a scanner
whose angular steps differ ``a``-fold (measured: 4 %–110 % of p² on the simulated and real scans);
far less means it lost nearly everything, e.g. to returns hundreds of metres away (outliers)."""


def elevation_limits(z_m: NDArray[np.float64]) -> tuple[float, float]:
    """Trusted elevations: the training elevations widened by 10 % of their span (≥ 0.1 m)."""
    lo, hi = float(z_m.min()), float(z_m.max())
    margin = max(0.1 * (hi - lo), 0.1)
    return (lo - margin, hi + margin)


def wild_consequents(consequents: NDArray[np.float64], z_m: NDArray[np.float64]) -> int:
    """Consequents beyond the training elevations by more than their span (ill-posed rules)."""
    lo, hi = float(z_m.min()), float(z_m.max())
    span = max(hi - lo, 0.1)
    return int(np.count_nonzero((consequents < lo - span) | (consequents > hi + span)))


def wild_message(wild: int, n_rules: int, train: NDArray[np.float64], smoothing: float) -> str:
    """The warning about wild consequents, with a remedy not already in use."""
    low, high = elevation_limits(train[:, 2])
    if smoothing > 0:
        remedy = (
            f"the smoothing weight is already {smoothing:.3g}: use fewer rules (k) or a smaller "
            "universe (u_max_m), or remove walls and ceilings above the ground (max_height_m)"
        )
    else:
        remedy = "consider smoothing='auto' or a weight > 0 (e.g. 0.001)"
    return (
        f"{wild} of {n_rules} elevation consequents lie far outside the training elevations "
        f"[{train[:, 2].min():.2f}, {train[:, 2].max():.2f}] m (rules with little data); the "
        f"masked elevation hides H outside [{low:.2f}, {high:.2f}] m; {remedy}."
    )


def unconverged_message(ground: GroundFit) -> str | None:
    """The warning about a robust ground fit that stopped at its cap of iterations, or None."""
    if ground.converged:
        return None
    return (
        f"the robust ground fit stopped after {ground.iterations} reweighted solves without "
        "converging (a consequent still moved by more than 0.5 mm): the ground surface may lie "
        "off its fixed point where it still moved (0.1-0.5 m on real scans stopped at 30 "
        "solves); treat those parts of the map as approximate."
    )


def rules_without_data_follow_neighbours(
    surface: SugenoSurface, train: NDArray[np.float64], ground: GroundFit | None
) -> SugenoSurface:
    """The surface with the rules no training point touches (with a weight > 0 in a robust fit:
    obstacles are no ground data) harmonically extended
    (:func:`~fuzzyterrain.fuzzy.extension.follow_neighbours`); ``H`` is unchanged wherever a
    point with weight lies."""
    part = surface.partition
    if ground is None:
        x, y, z = (np.ascontiguousarray(c) for c in train.T)
        equations = NormalEquations.from_points(part, x, y, z, keep_design=False)
    else:
        equations = ground.equations
    supported = (np.diag(equations.gram) > 0).reshape(part.shape)
    return SugenoSurface(part, follow_neighbours(part, surface.consequents, supported))


def training_problems(
    source: ScanSource,
    partition: UnevenPartition,
    p: float | None,
    n_sampled: int,
    train: NDArray[np.float64],
    raw: NDArray[np.float64],
    n_valid: int,
) -> list[str]:
    """Raise for a training set that cannot determine the map; messages of suspicious ones."""
    name = source.source
    x0, x1, y0, y1 = partition.bounds_m
    where = f"the universe x in [{x0:g}, {x1:g}] m, y in [{y0:g}, {y1:g}] m"
    if raw.shape[0] == 0:
        pts = source.points()
        msg = f"{name}: the scan has no return inside {where}"
        if pts.shape[0]:
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            msg += (
                f"; the data span x in [{lo[0]:.6g}, {hi[0]:.6g}], y in [{lo[1]:.6g}, "
                f"{hi[1]:.6g}] m in the map frame: use universe='auto' (from the data) or a "
                "universe that reaches them (u_max_m)"
            )
        msg += "."
        raise ScanFormatError(msg)
    n, n_raw = train.shape[0], raw.shape[0]
    counts = (
        f"{n} of the {n_sampled} sub-sampled points lie in {where}, which holds {n_raw} of the "
        f"{n_valid} valid returns"
    )
    if n < MIN_TRAINING_POINTS:
        if n_raw >= MIN_TRAINING_POINTS:  # sub-sampling merged them
            fix = "use a larger p or all points (p=None), or check the input for gross outliers"
        elif n_raw < n_valid:  # also with all points (p None): n == n_raw
            fix = (
                "use a universe holding more of the returns (universe='extent', with "
                "u_max_m=None), or check the input for gross outliers"
            )
        else:  # the universe holds every return already
            fix = "the scan holds too few returns to map; check the input"
        msg = f"{name}: {counts}; at least {MIN_TRAINING_POINTS} training points are needed: {fix}."
        raise TrainingError(msg)
    problems = []
    share = 1.0 if p is None else p**2
    if n < MIN_KEPT_FRACTION * share * n_raw:
        problems.append(
            f"{name}: {counts}: only {n / n_raw:.3%} of the raw points there are training "
            f"points, less than {MIN_KEPT_FRACTION:g} x p² = {MIN_KEPT_FRACTION * share:.3%}; "
            "sub-sampling kept almost none of them (gross outliers far from the scanner or a "
            "wrong angular resolution do this): check the input, or use all points (p=None)."
        )
    if n < partition.n_rules:
        more = "" if p is None else " or a larger p"  # p None: all points are trained on already
        problems.append(
            f"{name}: {n} training points cannot determine {partition.n_rules} rules (those "
            f"without data take the mean elevation); use fewer rules (smaller k){more}."
        )
    return problems


def has_scanner(source: ScanSource) -> bool:
    """Whether directions from the source's origin mean anything: False for a point cloud whose
    origin lies farther from its points' bounding box than the box's diagonal (at least 1 m), a
    georeferenced or airborne cloud read without its scanner's position."""
    if not isinstance(source, PointCloud):
        return True
    check_origin(source)  # an absurd origin is an error, not a georeferenced cloud
    distance_m, diagonal_m = origin_distance_m(source)
    return distance_m <= max(diagonal_m, 1.0)
