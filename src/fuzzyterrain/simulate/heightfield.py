"""A bilinear height field on a regular grid: the simulated terrain and its ground truth."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["HeightField", "bilinear"]


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class HeightField:
    """A bilinear height field on a regular grid, in the sensor frame.

    Parameters
    ----------
    x0_m, y0_m : float
        Coordinates of node ``z_m[0, 0]``.
    cell_m : float
        Node spacing in X and Y.
    z_m : (ny, nx) array_like of float
        Heights of the nodes (row = Y index, column = X index), stored as read-only float32.
    """

    x0_m: float
    y0_m: float
    cell_m: float
    z_m: NDArray[np.float32]
    _z64: NDArray[np.float64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(float(self.cell_m)) and float(self.cell_m) > 0):
            msg = f"cell_m must be finite, > 0, got {self.cell_m!r}."
            raise ValueError(msg)
        for name in ("x0_m", "y0_m"):
            if not math.isfinite(float(getattr(self, name))):
                msg = f"{name} must be finite, got {getattr(self, name)!r}."
                raise ValueError(msg)
        z = np.array(self.z_m, dtype=np.float32)
        if z.ndim != 2 or min(z.shape) < 2:
            msg = f"z_m must be a 2-D (ny, nx) array with ny, nx >= 2, got shape {z.shape}."
            raise ValueError(msg)
        if not np.all(np.isfinite(z)):
            msg = f"z_m must be finite, got {int(np.sum(~np.isfinite(z)))} non-finite nodes."
            raise ValueError(msg)
        z.setflags(write=False)
        z64 = z.astype(np.float64)
        z64.setflags(write=False)
        object.__setattr__(self, "x0_m", float(self.x0_m))
        object.__setattr__(self, "y0_m", float(self.y0_m))
        object.__setattr__(self, "cell_m", float(self.cell_m))
        object.__setattr__(self, "z_m", z)
        object.__setattr__(self, "_z64", z64)

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``."""
        return (int(self.z_m.shape[0]), int(self.z_m.shape[1]))

    @property
    def x_m(self) -> NDArray[np.float64]:
        """``(nx,)`` X coordinates of the node columns."""
        return self.x0_m + self.cell_m * np.arange(self.shape[1], dtype=np.float64)

    @property
    def y_m(self) -> NDArray[np.float64]:
        """``(ny,)`` Y coordinates of the node rows."""
        return self.y0_m + self.cell_m * np.arange(self.shape[0], dtype=np.float64)

    @property
    def bounds_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the field."""
        ny, nx = self.shape
        return (
            self.x0_m,
            self.x0_m + self.cell_m * (nx - 1),
            self.y0_m,
            self.y0_m + self.cell_m * (ny - 1),
        )

    @property
    def z64(self) -> NDArray[np.float64]:
        """The node heights as a read-only float64 array (what the ray caster samples)."""
        return self._z64

    def height_m(self, x_m: ArrayLike, y_m: ArrayLike) -> NDArray[np.float64]:
        """Bilinear height at any XY.

        Parameters
        ----------
        x_m, y_m : array_like of float
            Broadcastable coordinates in metres.

        Returns
        -------
        ndarray of float64
            Heights with the broadcast shape; NaN outside the field (and for NaN input).
        """
        x, y = np.broadcast_arrays(
            np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
        )
        ny, nx = self.shape
        gx = (x - self.x0_m) / self.cell_m
        gy = (y - self.y0_m) / self.cell_m
        with np.errstate(invalid="ignore"):
            inside = (gx >= 0) & (gx <= nx - 1) & (gy >= 0) & (gy <= ny - 1)
        gx = np.where(inside, gx, 0.0)
        gy = np.where(inside, gy, 0.0)
        out: NDArray[np.float64] = np.where(inside, bilinear(self._z64, gx, gy), np.nan)
        return out


def bilinear(
    z: NDArray[np.float64], gx: NDArray[np.float64], gy: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Bilinear interpolation of ``z`` (ny, nx) at grid coordinates ``gx``, ``gy`` (clipped inside).

    The form ``a + f (b - a)`` reproduces a constant field exactly.
    """
    ny, nx = z.shape
    i = np.clip(np.floor(gx).astype(np.intp), 0, nx - 2)
    j = np.clip(np.floor(gy).astype(np.intp), 0, ny - 2)
    fx = gx - i
    fy = gy - j
    flat = z.reshape(-1)
    k = j * nx + i
    z00 = flat[k]
    z10 = flat[k + 1]
    z01 = flat[k + nx]
    z11 = flat[k + nx + 1]
    a = z00 + fx * (z10 - z00)
    b = z01 + fx * (z11 - z01)
    out: NDArray[np.float64] = a + fy * (b - a)
    return out
