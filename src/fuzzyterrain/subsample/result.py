"""The value every sub-sampling method returns."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Subsample"]


@dataclass(frozen=True, slots=True, eq=False)
class Subsample:
    """Selected training points and where they came from.

    Parameters
    ----------
    index : (n,) intp
        Flat (row-major) index of each selected beam / point in its source, whose shape is
        ``source_shape`` (``(n_psi, n_phi)`` for a range image or organized cloud, ``(n_points,)``
        for an unorganized cloud).
    source_shape : tuple of int
        Shape of the source the indices refer to.
    points_m : (n, 3) float64
        Cartesian coordinates of the selected points (X right, Y forward, Z up), metres.
    method : str
        Name of the method that selected them, e.g. ``"spherical"`` or ``"grid-max"``.
    """

    index: NDArray[np.intp]
    source_shape: tuple[int, ...]
    points_m: NDArray[np.float64]
    method: str

    def __post_init__(self) -> None:
        index = np.asarray(self.index, dtype=np.intp)
        points = np.asarray(self.points_m, dtype=np.float64)
        if index.ndim != 1 or points.shape != (index.size, 3):
            msg = f"index must be (n,) and points_m (n, 3); got {index.shape} and {points.shape}."
            raise ValueError(msg)
        index.setflags(write=False)
        points.setflags(write=False)
        object.__setattr__(self, "index", index)
        object.__setattr__(self, "points_m", points)

    @property
    def n_points(self) -> int:
        """Number of selected points."""
        return int(self.index.size)

    @property
    def rows(self) -> NDArray[np.intp]:
        """Row (pitch line) of each selected beam of a 2-D source."""
        return np.asarray(np.unravel_index(self.index, self.source_shape)[0], dtype=np.intp)

    @property
    def cols(self) -> NDArray[np.intp]:
        """Column (in-plane beam) of each selected beam of a 2-D source."""
        if len(self.source_shape) != 2:
            msg = f"cols needs a 2-D source, this one has shape {self.source_shape}."
            raise ValueError(msg)
        return np.asarray(np.unravel_index(self.index, self.source_shape)[1], dtype=np.intp)
