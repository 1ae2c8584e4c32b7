"""Settings of the reproduction (:func:`~fuzzyterrain.evaluation.experiments.run_experiments`)."""

from __future__ import annotations

from dataclasses import dataclass

from fuzzyterrain._checks import real
from fuzzyterrain.evaluation.paper import PAPER_P_VALUES

__all__ = [
    "QSLIM_HINT",
    "RULE_STRUCTURES",
    "ExperimentConfig",
    "qslim_available",
]

RULE_STRUCTURES: tuple[tuple[int, str], ...] = ((7, "15x8"), (3, "7x4"))
"""``(k, label)`` of the paper's two rule structures."""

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
    r : float, default 1.3
        Expansion ratio of the uneven partitions.
    u_max_m : float, default 10
        Universe ``[-u_max, u_max] × [0, u_max]``, metres.
    cell_m : float, default 0.1
        Reliability cell δ and grid-max cell of [23] and QSlim, metres.
    v_min : float, default 0.1
        Reliability threshold.
    anfis_epochs : int, default 10
        Hybrid-learning epochs of [23].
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

    r: float = 1.3
    u_max_m: float = 10.0
    cell_m: float = 0.1
    v_min: float = 0.1
    anfis_epochs: int = 10
    qslim_faces: tuple[int, ...] = (1000, 100)
    qslim_z_scale: float = 0.1
    qslim: bool | None = None
    truth_step_m: float = 0.1
    truth_margin_m: float = 0.0
    share_p: float = 0.5
    blas_threads: int | None = 1

    def __post_init__(self) -> None:
        for name in ("r", "u_max_m", "cell_m", "truth_step_m", "share_p"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or value <= 0:
                msg = f"{name} must be a number > 0, got {value!r}."
                raise ValueError(msg)
        if self.share_p > 1 or self.share_p not in PAPER_P_VALUES:
            msg = f"share_p must be one of Table 1's p {PAPER_P_VALUES[1:]}, got {self.share_p!r}."
            raise ValueError(msg)
        if not 0 <= self.v_min <= 1:
            msg = f"v_min must be in [0, 1], got {self.v_min!r}."
            raise ValueError(msg)
        if not self.truth_margin_m >= 0:
            msg = f"truth_margin_m must be >= 0, got {self.truth_margin_m!r}."
            raise ValueError(msg)
        if not isinstance(self.anfis_epochs, int) or self.anfis_epochs < 1:
            msg = f"anfis_epochs must be an integer >= 1, got {self.anfis_epochs!r}."
            raise ValueError(msg)
        faces = tuple(self.qslim_faces)
        if not all(isinstance(n, int) and n >= 2 for n in faces):
            msg = f"qslim_faces must hold integers >= 2, got {self.qslim_faces!r}."
            raise ValueError(msg)
        object.__setattr__(self, "qslim_faces", faces)
        scale = real("qslim_z_scale", self.qslim_z_scale, lo=0.0, hi=1.0, lo_open=True)
        object.__setattr__(self, "qslim_z_scale", scale)
        if self.blas_threads is not None and not (
            isinstance(self.blas_threads, int) and self.blas_threads >= 1
        ):
            msg = f"blas_threads must be an integer >= 1 or None, got {self.blas_threads!r}."
            raise ValueError(msg)
