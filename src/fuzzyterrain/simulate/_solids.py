"""Simple solids with exact, vectorised ray intersection (the building blocks of obstacles).

Both solids have a vertical axis and a yaw (rotation about Z of their local X axis from the frame's
+X axis, counter-clockwise). Rays start at a common origin ``o`` (3,) and have directions ``d``
(n, 3); intersections return the ray parameter ``t`` of the first surface point with
``t > T_EPS_M`` and ``inf`` where the ray misses (a ray starting inside a solid sees its far wall).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["T_EPS_M", "Ellipsoid", "EllipticCylinder", "Solid"]

T_EPS_M = 1e-9
"""Smallest ray parameter accepted as a hit (metres)."""

_F = NDArray[np.float64]


def _local(cx: float, cy: float, yaw: float, o: _F, d: _F) -> tuple[float, float, _F, _F]:
    """Origin (ou, ov) and direction components (du, dv) in the solid's rotated XY frame."""
    c, s = math.cos(yaw), math.sin(yaw)
    ox, oy = float(o[0]) - cx, float(o[1]) - cy
    ou, ov = ox * c + oy * s, -ox * s + oy * c
    du = d[:, 0] * c + d[:, 1] * s
    dv = -d[:, 0] * s + d[:, 1] * c
    return ou, ov, du, dv


def _first_root(a: _F, b: _F, c: _F) -> tuple[_F, _F]:
    """Roots ``t1 <= t2`` of ``a t^2 + b t + c`` (``a > 0``); NaN where there is none."""
    disc = b * b - 4.0 * a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        t1 = (-b - sq) / (2.0 * a)
        t2 = (-b + sq) / (2.0 * a)
    return t1, t2


@dataclass(frozen=True, slots=True, kw_only=True)
class EllipticCylinder:
    """Vertical elliptic cylinder with flat caps.

    Parameters
    ----------
    cx_m, cy_m : float
        Axis position.
    a_m, b_m : float
        Semi-axes along the local X and Y axes.
    yaw_rad : float
        Rotation of the local X axis from +X.
    z0_m, z1_m : float
        Bottom and top cap heights (``z0_m < z1_m``).
    """

    cx_m: float
    cy_m: float
    a_m: float
    b_m: float
    yaw_rad: float
    z0_m: float
    z1_m: float

    def __post_init__(self) -> None:
        if not (self.a_m > 0 and self.b_m > 0 and self.z0_m < self.z1_m):
            msg = (
                f"EllipticCylinder needs a_m, b_m > 0 and z0_m < z1_m, got a_m={self.a_m!r}, "
                f"b_m={self.b_m!r}, z0_m={self.z0_m!r}, z1_m={self.z1_m!r}."
            )
            raise ValueError(msg)

    def bounding_sphere(self) -> tuple[NDArray[np.float64], float]:
        """Centre (3,) and radius of a sphere containing the solid."""
        centre = np.array([self.cx_m, self.cy_m, 0.5 * (self.z0_m + self.z1_m)])
        return centre, math.hypot(max(self.a_m, self.b_m), 0.5 * (self.z1_m - self.z0_m))

    def intersect(self, o: _F, d: _F) -> _F:
        """First-hit parameter of rays ``o + t d``, ``d`` (n, 3); returns (n,), inf = miss."""
        ou, ov, du, dv = _local(self.cx_m, self.cy_m, self.yaw_rad, o, d)
        qu, qv, eu, ev = ou / self.a_m, ov / self.b_m, du / self.a_m, dv / self.b_m
        oz, dz = float(o[2]), d[:, 2]
        best = np.full(d.shape[0], np.inf)
        a = eu * eu + ev * ev
        side = a > 0
        with np.errstate(invalid="ignore", divide="ignore"):
            t1, t2 = _first_root(
                np.where(side, a, 1.0),
                2.0 * (qu * eu + qv * ev),
                np.full_like(a, qu * qu + qv * qv - 1.0),
            )
            for t in (t1, t2):
                z = oz + t * dz
                ok = side & (t > T_EPS_M) & (z >= self.z0_m) & (z <= self.z1_m)
                best = np.where(ok & (t < best), t, best)
            for zc in (self.z0_m, self.z1_m):
                t = (zc - oz) / dz
                u, v = qu + t * eu, qv + t * ev
                ok = (t > T_EPS_M) & (u * u + v * v <= 1.0)
                best = np.where(ok & (t < best), t, best)
        return best

    def footprint(self, x: _F, y: _F, margin_m: float = 0.0) -> NDArray[np.bool_]:
        """Whether XY lies inside the ellipse grown by ``margin_m`` along both semi-axes."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        dx, dy = x - self.cx_m, y - self.cy_m
        u = (dx * c + dy * s) / (self.a_m + margin_m)
        v = (-dx * s + dy * c) / (self.b_m + margin_m)
        out: NDArray[np.bool_] = u * u + v * v <= 1.0
        return out


@dataclass(frozen=True, slots=True, kw_only=True)
class Ellipsoid:
    """Ellipsoid with a vertical axis.

    Parameters
    ----------
    cx_m, cy_m, cz_m : float
        Centre.
    a_m, b_m, c_m : float
        Semi-axes along the local X, local Y and Z axes.
    yaw_rad : float
        Rotation of the local X axis from +X.
    """

    cx_m: float
    cy_m: float
    cz_m: float
    a_m: float
    b_m: float
    c_m: float
    yaw_rad: float

    def __post_init__(self) -> None:
        if not (self.a_m > 0 and self.b_m > 0 and self.c_m > 0):
            msg = (
                f"Ellipsoid needs positive semi-axes, got a_m={self.a_m!r}, b_m={self.b_m!r}, "
                f"c_m={self.c_m!r}."
            )
            raise ValueError(msg)

    def bounding_sphere(self) -> tuple[NDArray[np.float64], float]:
        """Centre (3,) and radius of a sphere containing the solid."""
        return np.array([self.cx_m, self.cy_m, self.cz_m]), max(self.a_m, self.b_m, self.c_m)

    def intersect(self, o: _F, d: _F) -> _F:
        """First-hit parameter of rays ``o + t d``, ``d`` (n, 3); returns (n,), inf = miss."""
        ou, ov, du, dv = _local(self.cx_m, self.cy_m, self.yaw_rad, o, d)
        q = np.array([ou / self.a_m, ov / self.b_m, (float(o[2]) - self.cz_m) / self.c_m])
        eu, ev, ew = du / self.a_m, dv / self.b_m, d[:, 2] / self.c_m
        a = eu * eu + ev * ev + ew * ew
        b = 2.0 * (q[0] * eu + q[1] * ev + q[2] * ew)
        t1, t2 = _first_root(a, b, np.full_like(a, float(q @ q) - 1.0))
        with np.errstate(invalid="ignore"):
            t = np.where(t1 > T_EPS_M, t1, np.where(t2 > T_EPS_M, t2, np.inf))
        out: _F = np.where(np.isnan(t), np.inf, t)
        return out

    def footprint(self, x: _F, y: _F, margin_m: float = 0.0) -> NDArray[np.bool_]:
        """Whether XY lies inside the (a, b) ellipse grown by ``margin_m`` along both semi-axes."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        dx, dy = x - self.cx_m, y - self.cy_m
        u = (dx * c + dy * s) / (self.a_m + margin_m)
        v = (-dx * s + dy * c) / (self.b_m + margin_m)
        out: NDArray[np.bool_] = u * u + v * v <= 1.0
        return out


Solid = EllipticCylinder | Ellipsoid


def intersect_solids(solids: tuple[Solid, ...], o: _F, d: _F) -> tuple[_F, NDArray[np.int16]]:
    """First hit among ``solids`` for rays ``o + t d``.

    Parameters
    ----------
    solids : tuple of Solid
    o : (3,) float
        Common ray origin.
    d : (n, 3) float
        Unit directions.

    Returns
    -------
    t : (n,) float
        Ray parameter of the first hit, ``inf`` where every solid is missed.
    which : (n,) int16
        Index into ``solids`` of the solid hit, -1 for a miss.
    """
    n = d.shape[0]
    best = np.full(n, np.inf)
    which = np.full(n, -1, dtype=np.int16)
    for k, solid in enumerate(solids):
        centre, radius = solid.bounding_sphere()
        w = centre - o
        proj = d[:, 0] * w[0] + d[:, 1] * w[1] + d[:, 2] * w[2]  # no BLAS: thread-independent
        dist2 = float(w[0] ** 2 + w[1] ** 2 + w[2] ** 2) - proj * proj
        cand = np.flatnonzero((dist2 <= radius * radius * (1 + 1e-9)) & (proj > -radius))
        if cand.size == 0:
            continue
        t = solid.intersect(o, d[cand])
        closer = t < best[cand]
        idx = cand[closer]
        best[idx] = t[closer]
        which[idx] = k
    return best, which
