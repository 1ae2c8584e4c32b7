"""Settings of one map: the rule structure, sub-sampling, fitting and reliability options."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from fuzzyterrain._checks import Integer, OneOf, Optional, Real, constraint, validate_fields

if TYPE_CHECKING:
    from fuzzyterrain.fuzzy.partition import UnevenPartition

__all__ = ["TRAIN_METHODS", "MapConfig"]

TRAIN_METHODS = ("lse", "hybrid", "robust")

# This module imports neither NumPy nor the fitting code, so the CLI can build its options from
# the fields below without slowing down ``--help``; tests/mapping/test_config.py checks that these
# values are the library's (fuzzy.partition, fuzzy.training, mapping.reliability, .elevation_map).
_MIN_U_MAX_M, _MAX_U_MAX_M = 1e-3, 1e6
_DEFAULT_CELL_M, _DEFAULT_V_MIN, _DEFAULT_RIDGE = 0.1, 0.1, 1e-6


@dataclass(frozen=True, slots=True, kw_only=True)
class MapConfig:
    """Settings of :func:`build_map` (defaults: the paper's 15 × 8 rules, p = 0.5).

    Parameters
    ----------
    k : int, default 7
        MFs on each side of 0: ``(2k+1) × (k+1)`` rules.
    r : float, default 1.3
        Expansion ratio of the uneven partition, ``1 < r <= 1e9 ** (1 / (k - 1))`` (so the peaks
        stay finite and distinct, see :func:`~fuzzyterrain.fuzzy.partition.uneven_peaks`).
    u_max_m : float, default 10
        Universe ``x ∈ [-u_max, u_max]``, ``y ∈ [0, u_max]``, metres (``1e-3 <= u_max_m <= 1e6``).
    p : float or None, default 0.5
        Spherical sub-sampling factor in ``(0, 1]``; ``None`` trains on all raw points.
    cell_m : float, default 0.1
        Occupancy cell of the reliability mask, metres.
    v_min : float, default 0.1
        Reliability threshold of the masked elevation.
    smoothing : float, default 0
        Laplacian smoothness weight of the elevation fit.
    ridge : float, default 1e-6
        Ridge weight of both fits (MATLAB ``anfis``'s LSE).
    train : {"lse", "hybrid", "robust"}, default "lse"
        ``"lse"``: exact least squares with the fixed peaks of eq. 3 (the paper's setting);
        ``"hybrid"``: ANFIS hybrid learning that also moves the interior peaks (MATLAB step rules),
        keeping the partition an SFP; the reliability mask uses the moved peaks; ``"robust"``:
        the ground by an asymmetric M-estimator that ignores obstacles above it
        (:func:`~fuzzyterrain.fuzzy.robust.fit_ground`).
    epochs : int, default 10
        Epochs of hybrid learning.
    """

    k: int = field(
        default=7,
        metadata=constraint(
            Integer(lo=1, hi=1000), cli="--k", help="MFs per side: (2k+1)x(k+1) rules"
        ),
    )
    r: float = field(
        default=1.3,
        metadata=constraint(Real(lo=1.0, lo_open=True), cli="--r", help="expansion ratio > 1"),
    )
    u_max_m: float = field(
        default=10.0,
        metadata=constraint(
            Real(lo=_MIN_U_MAX_M, hi=_MAX_U_MAX_M),
            cli="--u-max",
            metavar="M",
            help="universe half-width, metres",
        ),
    )
    p: float | None = field(
        default=0.5,
        metadata=constraint(
            Optional(Real(lo=0.0, lo_open=True, hi=1.0)),
            cli="--p",
            help="spherical sub-sampling factor (0, 1], or 'none' for all points",
        ),
    )
    cell_m: float = field(
        default=_DEFAULT_CELL_M,
        metadata=constraint(
            Real(lo=0.0, lo_open=True), cli="--cell", metavar="M", help="mask cell, metres"
        ),
    )
    v_min: float = field(
        default=_DEFAULT_V_MIN,
        metadata=constraint(Real(lo=0.0, hi=1.0), cli="--v-min", help="reliability threshold"),
    )
    smoothing: float = field(
        default=0.0,
        metadata=constraint(Real(lo=0.0), cli="--smoothing", help="Laplacian weight"),
    )
    ridge: float = field(default=_DEFAULT_RIDGE, metadata=constraint(Real(lo=0.0)))
    train: str = field(
        default="lse",
        metadata=constraint(
            OneOf(TRAIN_METHODS),
            cli="--train",
            help="exact least squares with fixed peaks (lse) or ANFIS hybrid learning (hybrid)",
        ),
    )
    epochs: int = field(
        default=10,
        metadata=constraint(
            Integer(lo=1, hi=10_000), cli="--epochs", help="epochs of --train hybrid"
        ),
    )

    def __post_init__(self) -> None:
        from fuzzyterrain.mapping.reliability import check_cell_m

        validate_fields(self)
        check_cell_m(self.partition(), self.cell_m)  # r with k (see uneven_peaks), cells in all

    def partition(self) -> UnevenPartition:
        """The rule structure of these settings."""
        from fuzzyterrain.fuzzy.partition import UnevenPartition

        return UnevenPartition.geometric(k=self.k, r=self.r, u_max_m=self.u_max_m)
