"""Settings of the reproduction (:func:`~fuzzyterrain.evaluation.experiments.run_experiments`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from fuzzyterrain._checks import constraint, validate_fields
from fuzzyterrain._constraints import InstanceOf, Integer, OneOf, Optional, Real, TupleOf
from fuzzyterrain.evaluation.paper import PAPER_P_VALUES
from fuzzyterrain.mapping.config import MapConfig

__all__ = [
    "MATCHED_P",
    "MATCHED_STRUCTURE",
    "QSLIM_HINT",
    "RULE_STRUCTURES",
    "ExperimentConfig",
    "qslim_available",
]

RULE_STRUCTURES: tuple[tuple[int, str], ...] = ((7, "15x8"), (3, "7x4"))
"""``(k, label)`` of the paper's two rule structures."""

MATCHED_STRUCTURE: tuple[int, str] = (13, "27x14")
"""``(k, label)`` of the zero-order model matched to [23]'s parameter count.

27 × 14 rules have 378 + 27 + 14 = 419 parameters (one per rule and per MF), the closest of the
``(2k + 1) × (k + 1)`` structures to the 406 of [23] (25 × 13: 363), so that finding (c) can tell
model order from parameter count."""
MATCHED_P = 0.5
"""Sub-sampling factor of the matched zero-order model (that of the proposed 15 × 8 of Table 2)."""

_SHARE_P_VALUES = tuple(p for p in PAPER_P_VALUES if p is not None)

QSLIM_HINT = "pymeshlab missing: pip install 'fuzzyterrain[mesh]'"


def qslim_available() -> bool:
    """Whether pymeshlab (the ``mesh`` extra) can be imported."""
    try:
        import pymeshlab  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass(frozen=True, slots=True, kw_only=True)
class ExperimentConfig:
    """Settings of :func:`run_experiments` (defaults: the paper's).

    Parameters
    ----------
    map : MapConfig, default MapConfig.paper()
        Settings of every fuzzy map of Table 1 (a fixed front box: ``universe="front"`` with
        ``u_max_m`` and ``cell_m``), whose ``k`` and ``p`` are replaced by Table 1's
        rule structures and sub-sampling factors; its ``r`` and ``u_max_m`` also give the
        partition of [23], its ``cell_m`` the reliability cell δ and the grid-max cell of [23] and
        QSlim, its ``v_min`` the reliability threshold.
    anfis_epochs : int, default 600
        Most hybrid-learning epochs of [23] (the cap of training to convergence).
    anfis_initial_step : float, default 0.1
        Initial step size of [23]'s premise updates (MATLAB's default is 0.01; in the sweep of
        docs/reproduce.md 0.1 gets lower sooner and 1 diverges).
    anfis_tol : float, default 5e-3
        Convergence rule of [23] (:func:`~fuzzyterrain.fuzzy.step_rule.has_converged`):
        stop when the lowest validation RMSE improved by less than this (relative) over the last
        ``anfis_window`` epochs, in ``(0, 1)``.
    anfis_holdout : int, default 10
        Every ``anfis_holdout``-th grid-max point (in the grid's order) is held out from [23]'s
        training; the RMSE on them picks the epoch kept and drives the convergence rule (>= 2).
    anfis_window : int, default 100
        Epochs of the convergence rule (long enough to get past the stalls of the sweep, up to
        60 epochs while the step rule shrinks the step).
    qslim_faces : tuple of int, default (1000, 100)
        Face counts of the QSlim meshes.
    qslim_z_scale : float, default 0.1
        Scale of ``z`` in the quadric decimation of every QSlim mesh, in ``(0, 1]`` (see
        :func:`~fuzzyterrain.baselines.qslim.fit_qslim`). One scale for every scene, so that
        all meshes come from the same algorithm: MeshLab's plain 3D quadric (scale 1) folds the
        simulated close-front meshes over in XY, 0.1 gives valid meshes on all four scenes and
        makes the quadric the squared vertical error, the error the RMSE measures. A mesh that
        still folds is decimated again with ``z`` scaled ×0.1 further; the scale used is
        recorded in its row.
    qslim : bool or None, default None
        ``True``: build the meshes (:class:`MissingDependencyError` without pymeshlab);
        ``False``: skip them; ``None``: build them if pymeshlab is installed, else mark the
        rows unavailable.
    truth_step_m : float, default 0.1
        Grid step of the true-ground comparison, metres.
    truth_margin_m : float, default 0
        Grow the obstacle footprints by this much before excluding them, metres.
    share_p : float, default 0.5
        ``p`` of the spherical sample whose obstacle share is counted.
    blas_threads : int or None, default 1
        Limit BLAS to this many threads while running (needs threadpoolctl; ``None``: no
        limit). One thread is much faster for the small solves here on a 2-core machine.
    """

    map: MapConfig = field(
        default_factory=MapConfig.paper, metadata=constraint(InstanceOf(MapConfig))
    )
    anfis_epochs: int = field(default=600, metadata=constraint(Integer(lo=1)))
    anfis_initial_step: float = field(default=0.1, metadata=constraint(Real(lo=0.0, lo_open=True)))
    anfis_tol: float = field(
        default=5e-3, metadata=constraint(Real(lo=0.0, lo_open=True, hi=1.0, hi_open=True))
    )
    anfis_holdout: int = field(default=10, metadata=constraint(Integer(lo=2)))
    anfis_window: int = field(default=100, metadata=constraint(Integer(lo=1)))
    qslim_faces: tuple[int, ...] = field(
        default=(1000, 100), metadata=constraint(TupleOf(Integer(lo=2)))
    )
    qslim_z_scale: float = field(
        default=0.1, metadata=constraint(Real(lo=0.0, lo_open=True, hi=1.0))
    )
    qslim: bool | None = field(default=None, metadata=constraint(Optional(InstanceOf(bool))))
    truth_step_m: float = field(default=0.1, metadata=constraint(Real(lo=0.0, lo_open=True)))
    truth_margin_m: float = field(default=0.0, metadata=constraint(Real(lo=0.0)))
    share_p: float = field(default=0.5, metadata=constraint(OneOf(_SHARE_P_VALUES)))
    blas_threads: int | None = field(default=1, metadata=constraint(Optional(Integer(lo=1))))

    def __post_init__(self) -> None:
        validate_fields(self)
        m = self.map
        if m.universe != "front" or m.u_max_m is None or m.cell_m is None:
            msg = (
                "ExperimentConfig.map must fix the paper's box (universe='front' with u_max_m "
                f"and cell_m, e.g. MapConfig.paper()), got universe={m.universe!r}, "
                f"u_max_m={m.u_max_m!r}, cell_m={m.cell_m!r}."
            )
            raise ValueError(msg)

    @property
    def u_max_m(self) -> float:
        """Half-width of the front box of every map, metres (``map.u_max_m``)."""
        return float(self.map.u_max_m or 0.0)  # set: checked in __post_init__

    @property
    def cell_m(self) -> float:
        """Reliability cell δ and grid-max cell, metres (``map.cell_m``)."""
        return float(self.map.cell_m or 0.0)  # set: checked in __post_init__
