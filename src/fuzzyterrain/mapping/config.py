"""Settings of one map: the rule structure, sub-sampling, fitting and reliability options."""

from __future__ import annotations

from dataclasses import dataclass

from fuzzyterrain._checks import integer, real
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.training import DEFAULT_RIDGE
from fuzzyterrain.mapping.elevation_map import DEFAULT_V_MIN
from fuzzyterrain.mapping.reliability import DEFAULT_CELL_M, check_cell_m

__all__ = ["TRAIN_METHODS", "MapConfig"]

TRAIN_METHODS = ("lse", "hybrid", "robust")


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

    k: int = 7
    r: float = 1.3
    u_max_m: float = 10.0
    p: float | None = 0.5
    cell_m: float = DEFAULT_CELL_M
    v_min: float = DEFAULT_V_MIN
    smoothing: float = 0.0
    ridge: float = DEFAULT_RIDGE
    train: str = "lse"
    epochs: int = 10

    def __post_init__(self) -> None:
        if self.train not in TRAIN_METHODS:
            msg = f"train must be one of {list(TRAIN_METHODS)}, got {self.train!r}."
            raise ValueError(msg)
        integer("epochs", self.epochs, lo=1, hi=10_000)
        part = self.partition()  # validates k, r, u_max_m
        if self.p is not None:
            real("p (0 < p <= 1, or None for all points)", self.p, lo=0.0, lo_open=True, hi=1.0)
        real("smoothing", self.smoothing, lo=0.0)
        real("ridge", self.ridge, lo=0.0)
        real("v_min", self.v_min, lo=0.0, hi=1.0)
        check_cell_m(part, self.cell_m)

    def partition(self) -> UnevenPartition:
        """The rule structure of these settings."""
        return UnevenPartition.geometric(k=self.k, r=self.r, u_max_m=self.u_max_m)
