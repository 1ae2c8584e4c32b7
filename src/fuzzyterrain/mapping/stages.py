"""The named stages of :func:`~fuzzyterrain.mapping.pipeline.build_map`: sources and fitters.

*Sources.* :func:`build_map` reads any :class:`ScanSource` whose type (or a base of it) has an
entry in :data:`SOURCE_STAGES`: how to sub-sample it spherically with factor ``p``, how many valid
returns it holds and which of its points lie in the universe. Registered:
:class:`~fuzzyterrain.scan.range_scan.RangeScan` and
:class:`~fuzzyterrain.scan.cloud.PointCloud` (organized or not). The sub-samplers live in
:mod:`fuzzyterrain.subsample`; the scan classes do not know them.

*Fitters.* :data:`FITTERS` maps the names of ``MapConfig.train`` to functions
``(training points, partition, config) -> ElevationFit``:

- ``"lse"``: exact least squares with the fixed peaks of eq. 3 (the paper's setting,
  :func:`~fuzzyterrain.fuzzy.training.fit_elevation`);
- ``"hybrid"``: ANFIS hybrid learning that also moves the interior peaks
  (:func:`~fuzzyterrain.fuzzy.hybrid.fit_elevation_hybrid`);
- ``"robust"``: the asymmetric M-estimator of the ground (:func:`~fuzzyterrain.fuzzy.robust.
  fit_ground`), whose per-point obstacle labels and noise scale the fit keeps.

With ``MapConfig.smoothing="auto"`` each fitter chooses the weight by REML
(:func:`~fuzzyterrain.fuzzy.selection.choose_smoothing`) on the equations of its training points;
the robust fitter fits once with that weight, chooses again on its final weighted equations (the
obstacles' weights are 0 there) and refits with the second choice, starting from the first fit;
then it refits without the ground points where ``H`` is steeper than
``MapConfig.max_ground_slope_deg`` (:func:`~fuzzyterrain.fuzzy.faces.fit_off_faces`: a wall's
face whose foot is hidden).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.fuzzy.faces import fit_off_faces
from fuzzyterrain.fuzzy.normal_equations import NormalEquations
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.robust import GroundFit, fit_ground
from fuzzyterrain.fuzzy.selection import choose_smoothing
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.fuzzy.training import fit_elevation
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.range_scan import RangeScan, points_in_box
from fuzzyterrain.subsample.cloud import spherical_subsample_cloud
from fuzzyterrain.subsample.result import Subsample
from fuzzyterrain.subsample.spherical import spherical_subsample

if TYPE_CHECKING:
    from fuzzyterrain.fuzzy.structure import StructureSearch

__all__ = [
    "FITTERS",
    "SOURCE_STAGES",
    "ElevationFit",
    "Fitter",
    "ScanSource",
    "SourceStages",
    "choose_structure",
    "source_stages",
]


class ScanSource(Protocol):
    """What the pipeline reads from every source: its name and its valid points."""

    @property
    def source(self) -> str:
        """Where the data came from (a file name or ``"<array>"``), for messages."""
        ...

    def points(self) -> NDArray[np.float64]:
        """Every valid return in the map frame (X right, Y forward, Z up), ``(n, 3)`` metres."""
        ...


@dataclass(frozen=True, slots=True)
class SourceStages:
    """How the pipeline handles one type of source.

    Attributes
    ----------
    subsample : callable ``(source, p) -> Subsample``
        Spherical sub-sampling with factor ``p`` in ``(0, 1]``.
    valid_returns : callable ``(source) -> int``
        Number of valid returns of the source.
    universe_points : callable ``(source, partition) -> (n, 3) float64``
        The valid points whose XY lies in the universe of ``partition``.
    """

    subsample: Callable[[Any, float], Subsample]
    valid_returns: Callable[[Any], int]
    universe_points: Callable[[Any, UnevenPartition], NDArray[np.float64]]


def _scan_universe(scan: RangeScan, partition: UnevenPartition) -> NDArray[np.float64]:
    return points_in_box(scan, partition.bounds_m)


def _cloud_universe(cloud: PointCloud, partition: UnevenPartition) -> NDArray[np.float64]:
    pts = np.asarray(cloud.points(), dtype=np.float64)
    return pts[partition.contains(pts[:, 0], pts[:, 1])]


def _scan_returns(scan: RangeScan) -> int:
    return scan.n_returns


def _cloud_returns(cloud: PointCloud) -> int:
    return cloud.n_valid


SOURCE_STAGES: dict[type, SourceStages] = {
    RangeScan: SourceStages(spherical_subsample, _scan_returns, _scan_universe),
    PointCloud: SourceStages(spherical_subsample_cloud, _cloud_returns, _cloud_universe),
}
"""Source types :func:`~fuzzyterrain.mapping.pipeline.build_map` reads (add entries for others)."""


def source_stages(source: object) -> SourceStages:
    """The entry of :data:`SOURCE_STAGES` for the type of ``source`` (or its nearest base)."""
    for cls in type(source).__mro__:
        stages = SOURCE_STAGES.get(cls)
        if stages is not None:
            return stages
    names = " or ".join(t.__name__ for t in SOURCE_STAGES)
    msg = f"source must be a {names} (see SOURCE_STAGES), got {type(source).__name__}."
    raise TypeError(msg)


@dataclass(frozen=True, slots=True, eq=False)
class ElevationFit:
    """Output of a fitter.

    Attributes
    ----------
    surface : SugenoSurface
        The elevation ``H`` (with the fitter's partition: hybrid learning moves the peaks).
    ground : GroundFit or None
        The robust fit's details (per-training-point weights, residuals, obstacle labels, the
        noise scale); ``None`` for the other fitters.
    smoothing : float
        The smoothing weight of the fit.
    criterion : {"fixed", "reml"}
        How it was chosen (``"fixed"``: ``MapConfig.smoothing`` was a number).
    """

    surface: SugenoSurface
    ground: GroundFit | None = None
    smoothing: float = 0.0
    criterion: str = "fixed"


Fitter = Callable[[NDArray[np.float64], UnevenPartition, MapConfig], ElevationFit]
"""``(training points (n, 3) in the universe, partition, config) -> ElevationFit``."""


def _equations(train: NDArray[np.float64], partition: UnevenPartition) -> NormalEquations:
    x, y, z = (np.ascontiguousarray(c) for c in train.T)
    return NormalEquations.from_points(partition, x, y, z)


def _reml(equations: NormalEquations, config: MapConfig) -> float:
    return choose_smoothing(equations, ridge=config.ridge, criterion="reml").smoothing


def _weight(
    train: NDArray[np.float64], partition: UnevenPartition, config: MapConfig
) -> tuple[float, str]:
    """``MapConfig.smoothing`` as a number, and how it was chosen."""
    if config.smoothing == "auto":
        return _reml(_equations(train, partition), config), "reml"
    return float(config.smoothing), "fixed"


def _fit_lse(
    train: NDArray[np.float64], partition: UnevenPartition, config: MapConfig
) -> ElevationFit:
    lam, how = _weight(train, partition, config)
    surface = fit_elevation(train, partition, ridge=config.ridge, smoothing=lam)
    return ElevationFit(surface, None, lam, how)


def _fit_hybrid(
    train: NDArray[np.float64], partition: UnevenPartition, config: MapConfig
) -> ElevationFit:
    from fuzzyterrain.fuzzy.hybrid import fit_elevation_hybrid  # here: only hybrid runs load it

    lam, how = _weight(train, partition, config)
    fit = fit_elevation_hybrid(
        train, partition, epochs=config.epochs, ridge=config.ridge, smoothing=lam
    )
    return ElevationFit(fit.surface, None, lam, how)


def _fit_robust(
    train: NDArray[np.float64], partition: UnevenPartition, config: MapConfig
) -> ElevationFit:
    equations = _equations(train, partition)
    auto = config.smoothing == "auto"
    lam = _reml(equations, config) if auto else float(config.smoothing)
    ground = fit_ground(equations, ridge=config.ridge, smoothing=lam)
    if auto:  # again on the final weights, which leave the obstacles out
        lam = _reml(ground.equations, config)
        start = ground.consequents
        ground = fit_ground(equations, ridge=config.ridge, smoothing=lam, start_m=start)
    ground = fit_off_faces(
        equations,
        ground,
        max_slope_deg=config.max_ground_slope_deg,
        ridge=config.ridge,
        smoothing=lam,
    )
    how = "reml" if auto else "fixed"
    return ElevationFit(SugenoSurface(partition, ground.consequents), ground, lam, how)


FITTERS: dict[str, Fitter] = {"lse": _fit_lse, "hybrid": _fit_hybrid, "robust": _fit_robust}
"""The elevation fitters by name (the values of ``MapConfig.train``)."""


def choose_structure(
    train: NDArray[np.float64],
    raw: NDArray[np.float64],
    partition: UnevenPartition,
    config: MapConfig,
) -> StructureSearch:
    """The rule structure of ``MapConfig.structure="auto"`` on the universe of ``partition``.

    The search (:func:`~fuzzyterrain.fuzzy.structure.search_structure`) scores each candidate by
    its leave-one-out error with the training points weighted by what they stand for
    (:func:`~fuzzyterrain.fuzzy.structure.sample_shares`): the raw returns for ``"lse"`` and
    ``"hybrid"`` (the paper's objective, the RMSE over all raw returns), the area for
    ``"robust"`` (a ground model, judged over the ground). For ``"robust"`` the fits and the
    score also carry the weights of a robust ground fit on ``partition`` (0 on obstacles), so the
    ground, not the obstacles, decides.
    """
    from fuzzyterrain.fuzzy.structure import sample_shares, search_structure  # auto only

    weights = None
    if config.train == "robust":
        weights = fit_ground(_equations(train, partition), ridge=config.ridge).weights
        shares = sample_shares(train, partition.bounds_m) * weights
    else:
        shares = sample_shares(train, partition.bounds_m, raw_m=raw)
    return search_structure(
        train,
        partition,
        max_parameters=config.max_parameters,
        target_rmse_m=config.target_rmse_m,
        weights=weights,
        score_weights=shares,
        ridge=config.ridge,
    )
