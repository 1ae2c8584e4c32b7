"""The fuzzy elevation map: elevation ``H``, reliability ``V`` and the masked elevation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import integer, real
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface, locate_cells

__all__ = ["DEFAULT_V_MIN", "FuzzyElevationMap"]

DEFAULT_V_MIN = 0.1
"""Reliability threshold of the paper's Fig. 7."""


@dataclass(frozen=True, slots=True, eq=False)
class FuzzyElevationMap:
    """A fitted fuzzy elevation map ``z = H(x, y)`` with reliability mask ``v = V(x, y)``.

    Parameters
    ----------
    elevation_surface : SugenoSurface
        ``H``; consequents in metres.
    reliability_surface : SugenoSurface
        ``V``; consequents in ``[0, 1]``, same partition as ``H``.
    v_min : float, default 0.1
        ``H`` is reported by :meth:`masked_elevation` where ``V >= v_min``.
    training_points : int
        Number of training points inside the universe (metadata).
    cell_m : float
        Occupancy cell size used for ``V`` (metadata).
    elevation_limits_m : (float, float), optional
        Plausible elevations ``(low, high)``: :meth:`masked_elevation` also hides ``H`` outside
        them. :func:`~fuzzyterrain.mapping.pipeline.build_map` sets them to the training
        elevations widened by 10 % of their span (at least 0.1 m) on both sides, which hides the
        wild extrapolation of rules that only a few points touch (an exact but ill-posed
        least-squares solution).
        ``None``: no limit.
    """

    elevation_surface: SugenoSurface
    reliability_surface: SugenoSurface
    v_min: float = DEFAULT_V_MIN
    training_points: int = 0
    cell_m: float = 0.1
    elevation_limits_m: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        for name in ("elevation_surface", "reliability_surface"):
            if not isinstance(getattr(self, name), SugenoSurface):
                msg = f"{name} must be a SugenoSurface, got {type(getattr(self, name)).__name__}."
                raise TypeError(msg)
        ph, pv = self.elevation_surface.partition, self.reliability_surface.partition
        same = np.array_equal(ph.x.peaks_m, pv.x.peaks_m) and np.array_equal(
            ph.y.peaks_m, pv.y.peaks_m
        )
        if not same:
            msg = "elevation and reliability surfaces must share one partition."
            raise ValueError(msg)
        a = self.reliability_surface.consequents
        if a.min() < 0 or a.max() > 1:
            msg = f"reliability consequents must lie in [0, 1], got [{a.min():g}, {a.max():g}]."
            raise ValueError(msg)
        object.__setattr__(self, "v_min", real("v_min", self.v_min, lo=0.0, hi=1.0))
        object.__setattr__(self, "cell_m", real("cell_m", self.cell_m, lo=0.0, lo_open=True))
        object.__setattr__(
            self, "training_points", integer("training_points", self.training_points, lo=0)
        )
        if self.elevation_limits_m is not None:
            limits = self.elevation_limits_m
            if not isinstance(limits, tuple | list) or len(limits) != 2:
                msg = f"elevation_limits_m must be (low, high), got {limits!r}."
                raise ValueError(msg)
            low = real("elevation_limits_m[0]", limits[0])
            high = real(f"elevation_limits_m[1] (> {low:g})", limits[1], lo=low, lo_open=True)
            object.__setattr__(self, "elevation_limits_m", (low, high))

    def trusted(self, z: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Where ``H = z`` may be used: ``V = v >= v_min`` and ``z`` within the elevation limits."""
        ok = v >= self.v_min
        if self.elevation_limits_m is not None:
            low, high = self.elevation_limits_m
            ok &= (z >= low) & (z <= high)
        return np.asarray(ok)

    @property
    def partition(self) -> UnevenPartition:
        """The shared rule structure."""
        return self.elevation_surface.partition

    @property
    def n_parameters(self) -> int:
        """Parameters of ``H`` as the paper counts them (one per rule and one per MF)."""
        return self.partition.n_parameters

    def elevation(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """``H(x, y)`` in metres (broadcast shape; NaN outside the universe)."""
        return self.elevation_surface(x, y)

    def reliability(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """``V(x, y)`` in ``[0, 1]`` (broadcast shape; NaN outside the universe)."""
        return np.clip(self.reliability_surface(x, y), 0.0, 1.0)

    def elevation_and_reliability(
        self, x: ArrayLike, y: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(H(x, y), V(x, y))`` sharing one membership evaluation (broadcast shape)."""
        xx, yy = np.broadcast_arrays(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        )
        loc = locate_cells(self.partition, xx, yy)
        z = self.elevation_surface.at_cells(loc).reshape(xx.shape)
        v = np.clip(self.reliability_surface.at_cells(loc), 0.0, 1.0)
        return z, v.reshape(xx.shape)

    def masked_elevation(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """``H(x, y)`` where :meth:`trusted`, NaN elsewhere and outside the universe."""
        z, v = self.elevation_and_reliability(x, y)
        z[~self.trusted(z, v)] = np.nan
        return z

    def gradient(
        self, x: ArrayLike, y: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Analytic ``(∂H/∂x, ∂H/∂y)`` (dimensionless slopes; NaN outside the universe)."""
        return self.elevation_surface.gradient(x, y)
