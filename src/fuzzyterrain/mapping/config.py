"""Settings of one map: the rule structure, sub-sampling, fitting and reliability options."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from fuzzyterrain._checks import constraint, validate_fields
from fuzzyterrain._constraints import Auto, Integer, OneOf, Optional, Real
from fuzzyterrain._limits import (
    DEFAULT_CELL_M,
    DEFAULT_MAX_GROUND_SLOPE_DEG,
    DEFAULT_RIDGE,
    DEFAULT_V_MIN,
    MAX_STRUCTURE_PARAMETERS,
    MAX_U_MAX_M,
    MIN_STRUCTURE_PARAMETERS,
    MIN_U_MAX_M,
)

if TYPE_CHECKING:
    from fuzzyterrain.fuzzy.partition import UnevenPartition

__all__ = [
    "PRESETS",
    "RELIABILITY_MODELS",
    "STRUCTURES",
    "TRAIN_METHODS",
    "UNIVERSE_KINDS",
    "MapConfig",
]

TRAIN_METHODS = ("lse", "hybrid", "robust")
STRUCTURES = ("fixed", "auto")
"""Values of ``MapConfig.structure``: the paper's ``(2k+1) × (k+1)`` or chosen from the data."""

PRESETS = ("default", "paper")
"""Names of :meth:`MapConfig.preset` (the CLI's ``--preset``)."""
RELIABILITY_MODELS = ("seen", "paper")
"""Values of ``MapConfig.reliability`` (see :mod:`fuzzyterrain.mapping.reliability`)."""
UNIVERSE_KINDS = ("auto", "front", "around", "extent")
"""Values of ``MapConfig.universe`` (the kinds of
:func:`~fuzzyterrain.mapping.universe.choose_universe`)."""

# This module imports neither NumPy nor the fitting code, so the CLI can build its options from
# the fields below without slowing down ``--help``; the defaults and bounds it shares with the
# library come from the numpy-free ``_limits``.


@dataclass(frozen=True, slots=True, kw_only=True)
class MapConfig:
    """Settings of :func:`build_map`.

    The defaults make a terrain model: the robust ground fit (obstacles do not pull the surface
    up), the smoothing weight chosen by REML and the universe and cell chosen from the data.
    :meth:`paper` gives the paper's setting (least squares, no smoothing, the 10 m front box, δ =
    0.1 m, the paper's reliability).

    Parameters
    ----------
    k : int, default 7
        MFs on each side of 0: ``(2k+1) × (k+1)`` rules (front box).
    r : float, default 1.3
        Expansion ratio of the uneven partition, ``1 < r <= 1e9 ** (1 / (k - 1))`` (so the peaks
        stay finite and distinct, see :func:`~fuzzyterrain.fuzzy.partition.uneven_peaks`).
    universe : {"auto", "front", "around", "extent"}, default "auto"
        The box of the map (:func:`~fuzzyterrain.mapping.universe.choose_universe`): ``"auto"``
        chooses from the returns; ``"front"`` is the paper's ``x ∈ [-u_max, u_max]``,
        ``y ∈ [0, u_max]``.
    u_max_m : float or None, default None
        Half-width of a front/around box, metres (``1e-3 <= u_max_m <= 1e6``); ``None``: from the
        ranges of the returns.
    p : float or None, default 0.5
        Spherical sub-sampling factor in ``(0, 1]``; ``None`` trains on all raw points.
    cell_m : float or None, default None
        Cell δ of the reliability mask's grid, metres; ``None``: from the universe.
    reliability : {"seen", "paper"}, default "seen"
        ``"seen"``: the fit of the occupancy grid of the raw returns on the ground ``H`` (within
        ``4 σ`` of the robust fit where it is no steeper than ``max_ground_slope_deg``; every raw
        return with ``"lse"``, ``"hybrid"``) on fine peaks of
        its own (≥ 3 δ apart), near 1 wherever the ground was observed
        (:func:`~fuzzyterrain.mapping.reliability.fit_seen`); ``"paper"``: the bounded fit of
        the training points' occupancy grid on ``H``'s partition (section 2.3,
        :func:`~fuzzyterrain.mapping.reliability.fit_reliability`), which measures density.
    v_min : float, default 0.1
        Reliability threshold of the masked elevation.
    max_ground_slope_deg : float, default 40
        Steepest ground, degrees in ``(0, 90]`` (90: no limit). With ``train="robust"`` the fit
        leaves out the ground points where ``H`` is steeper (the face of a wall whose foot is
        hidden: :func:`~fuzzyterrain.fuzzy.faces.fit_off_faces`), and with
        ``reliability="seen"`` too returns confirm ``H`` only in the occupancy cells where it is
        no steeper (:func:`~fuzzyterrain.mapping.reliability.fit_seen`). The slope is measured
        against the map frame's Z axis: give a transform to a gravity-aligned frame.
    smoothing : float or "auto", default "auto"
        Laplacian smoothness weight of the elevation fit; ``"auto"`` chooses it by REML
        (:func:`~fuzzyterrain.fuzzy.selection.choose_smoothing`), for the robust fit on its
        final weighted equations.
    ridge : float, default 1e-6
        Ridge weight of both fits (MATLAB ``anfis``'s LSE).
    train : {"lse", "hybrid", "robust"}, default "robust"
        ``"lse"``: exact least squares with the fixed peaks of eq. 3 (the paper's setting);
        ``"hybrid"``: ANFIS hybrid learning that also moves the interior peaks (MATLAB step rules),
        keeping the partition an SFP; the reliability mask uses the moved peaks; ``"robust"``:
        the ground by an asymmetric M-estimator that ignores obstacles above it
        (:func:`~fuzzyterrain.fuzzy.robust.fit_ground`).
    epochs : int, default 10
        Epochs of hybrid learning.
    structure : {"fixed", "auto"}, default "fixed"
        ``"fixed"``: the ``(2k+1) × (k+1)`` MFs of the universe (eq. 3 on a front box);
        ``"auto"``: MFs per axis and peak positions chosen from the training points
        (:func:`~fuzzyterrain.fuzzy.structure.search_structure`, scored by the exact leave-one-out
        error), on the same universe; ``train`` then fits the chosen structure (``"hybrid"`` tunes
        its peaks further).
    max_parameters : int or None, default None
        ``structure="auto"`` only: the budget, ``8 <= max_parameters <= 2000``, counted as the
        paper does (rules plus MFs: 143 for 15 × 8); ``None``: the fixed structure's count, or up
        to 2000 with ``target_rmse_m``.
    target_rmse_m : float or None, default None
        ``structure="auto"`` only, not with ``max_parameters``: the smallest structure whose
        predicted RMSE (``sqrt`` of the leave-one-out score) is at most this, metres (finite, > 0).

    Raises
    ------
    ValueError, TypeError
        For a value outside its field's constraint, or fields that contradict each other
        (:func:`~fuzzyterrain.mapping._config_rules.check_combinations`: a cell too small for a
        fixed front box, options that need or exclude another).
    """

    PRESETS: ClassVar[tuple[str, ...]] = PRESETS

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
    universe: str = field(
        default="auto",
        metadata=constraint(
            OneOf(UNIVERSE_KINDS),
            cli="--universe",
            help="box of the map: chosen from the data (auto), the paper's box ahead (front), "
            "a square about the scanner (around) or the returns' extent (extent)",
        ),
    )
    u_max_m: float | None = field(
        default=None,
        metadata=constraint(
            Optional(Real(lo=MIN_U_MAX_M, hi=MAX_U_MAX_M)),
            cli="--u-max",
            metavar="M",
            help="universe half-width, metres, or 'none' for one from the data",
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
    cell_m: float | None = field(
        default=None,
        metadata=constraint(
            Optional(Real(lo=0.0, lo_open=True)),
            cli="--cell",
            metavar="M",
            help="mask cell, metres, or 'none' for one from the universe",
        ),
    )
    reliability: str = field(
        default="seen",
        metadata=constraint(
            OneOf(RELIABILITY_MODELS),
            cli="--reliability",
            help="mask V: the occupancy of the returns on the ground H on fine peaks, near 1 "
            "wherever the ground was observed (seen), or the paper's fit of the training "
            "points' occupancy (paper)",
        ),
    )
    v_min: float = field(
        default=DEFAULT_V_MIN,
        metadata=constraint(
            Real(lo=0.0, hi=1.0), cli="--v-min", help="reliability threshold in [0, 1]"
        ),
    )
    max_ground_slope_deg: float = field(
        default=DEFAULT_MAX_GROUND_SLOPE_DEG,
        metadata=constraint(
            Real(lo=0.0, lo_open=True, hi=90.0),
            cli="--max-ground-slope",
            metavar="DEG",
            help="steepest ground, degrees in (0, 90] (90: no limit): the robust fit leaves out "
            "the ground points on a steeper H (a wall's face) and the seen mask does not count "
            "them",
        ),
    )
    smoothing: float | str = field(
        default="auto",
        metadata=constraint(
            Auto(Real(lo=0.0)),
            cli="--smoothing",
            help="Laplacian weight, or 'auto' to choose it by REML",
        ),
    )
    ridge: float = field(default=DEFAULT_RIDGE, metadata=constraint(Real(lo=0.0)))
    train: str = field(
        default="robust",
        metadata=constraint(
            OneOf(TRAIN_METHODS),
            cli="--train",
            help="exact least squares with fixed peaks (lse), ANFIS hybrid learning (hybrid) or "
            "the ground by a robust fit that ignores obstacles (robust)",
        ),
    )
    epochs: int = field(
        default=10,
        metadata=constraint(
            Integer(lo=1, hi=10_000), cli="--epochs", help="epochs of --train hybrid"
        ),
    )

    structure: str = field(
        default="fixed",
        metadata=constraint(
            OneOf(STRUCTURES),
            cli="--structure",
            help="rule structure: the paper's (2k+1)x(k+1) (fixed) or MFs and peaks chosen from "
            "the data by leave-one-out error (auto)",
        ),
    )
    max_parameters: int | None = field(
        default=None,
        metadata=constraint(
            Optional(Integer(lo=MIN_STRUCTURE_PARAMETERS, hi=MAX_STRUCTURE_PARAMETERS)),
            cli="--max-parameters",
            metavar="N",
            help="with --structure auto: parameter budget (rules + MFs; 15x8 has 143), or 'none' "
            "for the fixed structure's count",
        ),
    )
    target_rmse_m: float | None = field(
        default=None,
        metadata=constraint(
            Optional(Real(lo=0.0, lo_open=True)),
            cli="--target-rmse",
            metavar="M",
            help="with --structure auto, instead of --max-parameters: the smallest structure "
            "whose leave-one-out RMSE is at most M metres",
        ),
    )

    def __post_init__(self) -> None:
        from fuzzyterrain.mapping._config_rules import check_combinations

        validate_fields(self)
        check_combinations(self)

    @classmethod
    def paper(cls, **overrides: Any) -> MapConfig:
        """The paper's setting: ``train="lse"``, ``smoothing=0``, the front box with
        ``u_max_m=10``, ``cell_m=0.1`` and ``reliability="paper"``; ``overrides`` replace any
        field. A ``universe`` of ``"auto"`` or ``"extent"`` takes its size from the data: the
        preset's ``u_max_m`` is then dropped (an extent has no half-width), unless given too."""
        paper: dict[str, Any] = {
            "train": "lse",
            "reliability": "paper",
            "smoothing": 0.0,
            "universe": "front",
            "u_max_m": 10.0,
            "cell_m": DEFAULT_CELL_M,
        }
        if overrides.get("universe", "front") in ("auto", "extent"):
            paper["u_max_m"] = None  # was: kept, and refused with universe="extent"
        return cls(**{**paper, **overrides})

    @classmethod
    def preset(cls, name: str, **overrides: Any) -> MapConfig:
        """The settings of preset ``name`` (``"default"``: ``MapConfig()``, ``"paper"``:
        :meth:`paper`) with ``overrides`` replacing fields."""
        if name not in PRESETS:
            msg = f"preset must be one of {list(PRESETS)}, got {name!r}."
            raise ValueError(msg)
        return cls.paper(**overrides) if name == "paper" else cls(**overrides)

    def partition(self) -> UnevenPartition:
        """The rule structure of a fixed front box (``universe="front"`` with ``u_max_m``).

        Raises
        ------
        ValueError
            For a universe chosen from the data (see :func:`build_map`).
        """
        from fuzzyterrain.fuzzy.partition import UnevenPartition

        if self.universe != "front" or self.u_max_m is None:
            msg = (
                "the rule structure depends on the data unless universe='front' and u_max_m is "
                f"given, got universe={self.universe!r}, u_max_m={self.u_max_m!r}."
            )
            raise ValueError(msg)
        return UnevenPartition.geometric(k=self.k, r=self.r, u_max_m=self.u_max_m)
