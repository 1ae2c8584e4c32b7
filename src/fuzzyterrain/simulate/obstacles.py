"""Obstacles standing on the terrain: a person, rocks and tree trunks, made of simple solids.

Every obstacle is a frozen value placed by its XY (sensor frame, metres). ``base_z_m`` is the
ground height it stands on; ``None`` means "on the terrain under its XY", filled in by
:func:`place_obstacle` (the simulator does this, and the ground truth records the placed values).
Solids that reach the ground are extended ``BURY_M`` below ``base_z_m`` so that no gap opens on a
slope.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import checked_field, constraint, validate_fields
from fuzzyterrain._constraints import Optional, Real
from fuzzyterrain.simulate._solids import Ellipsoid, EllipticCylinder, Solid

__all__ = [
    "BURY_M",
    "Obstacle",
    "Person",
    "Rock",
    "TreeTrunk",
    "footprint_mask",
    "obstacle_from_dict",
    "obstacle_to_dict",
    "place_obstacle",
]

BURY_M = 0.3
"""How far legs and trunks extend below ``base_z_m`` (metres)."""


def _coordinate() -> Any:
    return field(metadata=constraint(Real()))  # required


def _positive(default: float, *, lo: float = 0.0, hi: float) -> Any:
    return checked_field(default, Real(lo=lo, lo_open=True, hi=hi))


_OPTIONAL_REAL = Optional(Real())


def _need_base(owner: str, base_z_m: float | None) -> float:
    if base_z_m is None:
        msg = f"{owner} has no base_z_m yet; place it on the terrain first (place_obstacle)."
        raise ValueError(msg)
    return base_z_m


@dataclass(frozen=True, slots=True, kw_only=True)
class Person:
    """A standing person: two legs and a torso (vertical elliptic cylinders) and a head (ellipsoid).

    Parameters
    ----------
    x_m, y_m : float
        Position of the feet (sensor frame).
    height_m : float
        Standing height (default 1.75 m; vertical proportions scale with it).
    width_m : float
        Shoulder width including the arms (default 0.45 m).
    yaw_rad : float or None
        Direction of the shoulder line from +X; ``None`` = facing the sensor.
    base_z_m : float or None
        Ground height under the feet; ``None`` = on the terrain.
    """

    kind: ClassVar[str] = "person"
    x_m: float = _coordinate()
    y_m: float = _coordinate()
    height_m: float = _positive(1.75, lo=0.5, hi=2.5)
    width_m: float = _positive(0.45, lo=0.2, hi=1.0)
    yaw_rad: float | None = checked_field(None, _OPTIONAL_REAL)
    base_z_m: float | None = checked_field(None, _OPTIONAL_REAL)

    def __post_init__(self) -> None:
        validate_fields(self)

    def solids(self) -> tuple[Solid, ...]:
        """Legs, torso and head as solids (requires ``base_z_m``)."""
        base = _need_base("Person", self.base_z_m)
        yaw = self.yaw_rad if self.yaw_rad is not None else _facing_origin(self.x_m, self.y_m)
        s, w = self.height_m / 1.75, self.width_m / 0.45
        c, sn = math.cos(yaw), math.sin(yaw)
        legs = tuple(
            EllipticCylinder(
                cx_m=self.x_m + side * 0.10 * w * c,
                cy_m=self.y_m + side * 0.10 * w * sn,
                a_m=0.07 * w,
                b_m=0.07 * w,
                yaw_rad=yaw,
                z0_m=base - BURY_M,
                z1_m=base + 0.86 * s,
            )
            for side in (-1.0, 1.0)
        )
        torso = EllipticCylinder(
            cx_m=self.x_m,
            cy_m=self.y_m,
            a_m=self.width_m / 2,
            b_m=0.12 * w,
            yaw_rad=yaw,
            z0_m=base + 0.84 * s,
            z1_m=base + 1.50 * s,
        )
        head = Ellipsoid(
            cx_m=self.x_m,
            cy_m=self.y_m,
            cz_m=base + 1.625 * s,
            a_m=0.08 * w,
            b_m=0.095 * w,
            c_m=0.125 * s,
            yaw_rad=yaw,
        )
        return (*legs, torso, head)


@dataclass(frozen=True, slots=True, kw_only=True)
class Rock:
    """A rock: an ellipsoid centred on the ground, so ``height_m`` of it shows above.

    Parameters
    ----------
    x_m, y_m : float
        Centre.
    radius_m : float
        Semi-axis along the rock's local X axis.
    height_m : float
        Height above the ground (vertical semi-axis).
    radius_y_m : float or None
        Semi-axis along the local Y axis (``None`` = ``radius_m``).
    yaw_rad : float
        Rotation of the local X axis from +X.
    base_z_m : float or None
        Ground height at the centre; ``None`` = on the terrain.
    """

    kind: ClassVar[str] = "rock"
    x_m: float = _coordinate()
    y_m: float = _coordinate()
    radius_m: float = _positive(0.3, hi=10.0)
    height_m: float = _positive(0.25, hi=10.0)
    radius_y_m: float | None = checked_field(None, Optional(Real(lo=0.0, lo_open=True, hi=10.0)))
    yaw_rad: float = checked_field(0.0, Real())
    base_z_m: float | None = checked_field(None, _OPTIONAL_REAL)

    def __post_init__(self) -> None:
        validate_fields(self)

    def solids(self) -> tuple[Solid, ...]:
        """The ellipsoid (requires ``base_z_m``)."""
        base = _need_base("Rock", self.base_z_m)
        b = self.radius_y_m if self.radius_y_m is not None else self.radius_m
        return (
            Ellipsoid(
                cx_m=self.x_m,
                cy_m=self.y_m,
                cz_m=base,
                a_m=self.radius_m,
                b_m=b,
                c_m=self.height_m,
                yaw_rad=self.yaw_rad,
            ),
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class TreeTrunk:
    """A tree trunk: a vertical circular cylinder.

    Parameters
    ----------
    x_m, y_m : float
        Axis position.
    radius_m : float
        Trunk radius (default 0.15 m).
    height_m : float
        Height above the ground (default 4 m).
    base_z_m : float or None
        Ground height at the axis; ``None`` = on the terrain.
    """

    kind: ClassVar[str] = "tree-trunk"
    x_m: float = _coordinate()
    y_m: float = _coordinate()
    radius_m: float = _positive(0.15, hi=5.0)
    height_m: float = _positive(4.0, hi=100.0)
    base_z_m: float | None = checked_field(None, _OPTIONAL_REAL)

    def __post_init__(self) -> None:
        validate_fields(self)

    def solids(self) -> tuple[Solid, ...]:
        """The cylinder (requires ``base_z_m``)."""
        base = _need_base("TreeTrunk", self.base_z_m)
        return (
            EllipticCylinder(
                cx_m=self.x_m,
                cy_m=self.y_m,
                a_m=self.radius_m,
                b_m=self.radius_m,
                yaw_rad=0.0,
                z0_m=base - BURY_M,
                z1_m=base + self.height_m,
            ),
        )


Obstacle = Person | Rock | TreeTrunk
"""Any obstacle value."""

_KINDS: dict[str, type[Person] | type[Rock] | type[TreeTrunk]] = {
    cls.kind: cls for cls in (Person, Rock, TreeTrunk)
}


def _facing_origin(x_m: float, y_m: float) -> float:
    """Shoulder-line direction of a person at XY facing the sensor (normal to the sight line)."""
    return math.atan2(y_m, x_m) + math.pi / 2 if (x_m, y_m) != (0.0, 0.0) else 0.0


def place_obstacle(
    obstacle: Obstacle, ground_z_m: Callable[[ArrayLike, ArrayLike], NDArray[np.float64]]
) -> Obstacle:
    """Fill in ``base_z_m`` from the terrain (and a person's ``yaw_rad`` facing the sensor).

    Parameters
    ----------
    obstacle : Obstacle
    ground_z_m : callable
        ``ground_z_m(x, y)`` terrain height (NaN outside the terrain).

    Returns
    -------
    Obstacle
        A copy with every placement field set.
    """
    _check_obstacle(obstacle)
    if not callable(ground_z_m):
        msg = f"ground_z_m must be a function (x, y) -> z, got {type(ground_z_m).__name__}."
        raise TypeError(msg)
    out = obstacle
    if out.base_z_m is None:
        ground = np.asarray(ground_z_m(out.x_m, out.y_m))
        if ground.size != 1 or ground.dtype.kind not in "fiu":
            msg = f"ground_z_m(x, y) must return one height, got {ground.dtype} {ground.shape}."
            raise ValueError(msg)
        z = float(ground.reshape(()))
        if not math.isfinite(z):
            msg = f"{out.kind} at XY ({out.x_m:g}, {out.y_m:g}) m lies outside the terrain."
            raise ValueError(msg)
        out = replace(out, base_z_m=z)
    if isinstance(out, Person) and out.yaw_rad is None:
        out = replace(out, yaw_rad=_facing_origin(out.x_m, out.y_m))
    return out


def obstacle_to_dict(obstacle: Obstacle) -> dict[str, Any]:
    """A JSON-ready dict: ``{"kind": ..., <field>: <value>, ...}``."""
    _check_obstacle(obstacle)
    out: dict[str, Any] = {"kind": obstacle.kind}
    out.update({f.name: getattr(obstacle, f.name) for f in fields(obstacle)})
    return out


def obstacle_from_dict(data: Mapping[str, Any]) -> Obstacle:
    """Inverse of :func:`obstacle_to_dict`.

    Raises
    ------
    ValueError
        For an unknown ``kind``, unknown or missing fields, or invalid values.
    """
    if not isinstance(data, Mapping) or "kind" not in data:
        msg = f"an obstacle must be a mapping with a 'kind' key, got {data!r}."
        raise ValueError(msg)
    kind = data["kind"]
    cls = _KINDS.get(kind) if isinstance(kind, str) else None
    if cls is None:
        msg = f"unknown obstacle kind {kind!r}. Must be one of: {sorted(_KINDS)}."
        raise ValueError(msg)
    names = {f.name for f in fields(cls)}
    extra = sorted(set(data) - names - {"kind"})
    if extra:
        msg = f"unknown field(s) {extra} for obstacle kind {kind!r}; allowed: {sorted(names)}."
        raise ValueError(msg)
    try:
        return cls(**{k: v for k, v in data.items() if k != "kind"})
    except TypeError as exc:
        msg = f"bad fields for obstacle kind {kind!r}: {str(exc).rstrip('.')}."
        raise ValueError(msg) from exc


def footprint_mask(
    obstacles: tuple[Obstacle, ...], x_m: ArrayLike, y_m: ArrayLike, margin_m: float = 0.0
) -> NDArray[np.bool_]:
    """Whether XY lies inside the footprint (XY projection of any solid) of a placed obstacle."""
    x, y = np.broadcast_arrays(np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64))
    out = np.zeros(x.shape, dtype=bool)
    for obstacle in obstacles:
        for solid in obstacle.solids():
            out |= solid.footprint(x, y, margin_m)
    return out


def _check_obstacle(obstacle: object) -> None:
    if not isinstance(obstacle, Person | Rock | TreeTrunk):
        msg = f"obstacle must be a Person, Rock or TreeTrunk, got {type(obstacle).__name__}."
        raise TypeError(msg)
