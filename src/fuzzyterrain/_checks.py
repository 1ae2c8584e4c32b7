"""Constraints on config fields, and the one-call checks of plain arguments.

A frozen config dataclass declares each field's constraint (:mod:`fuzzyterrain._constraints`)
next to the field::

    r: float = field(default=1.3, metadata=constraint(Real(lo=1, lo_open=True), cli="--r",
                                                      help="expansion ratio"))

and calls :func:`validate_fields` first in ``__post_init__``; rules that relate several fields
follow it as explicit code. A plain argument is checked in one call: :func:`real`,
:func:`integer`, :func:`spacing`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import Field, dataclass, field, fields, is_dataclass
from typing import Any, TypeVar

from fuzzyterrain._constraints import (
    Constraint,
    Integer,
    Real,
)

__all__ = [
    "Option",
    "boolean",
    "checked_field",
    "constraint",
    "crs_text",
    "field_option",
    "integer",
    "real",
    "rectangle",
    "spacing",
    "validate_fields",
]

_KEY = "fuzzyterrain.option"
_T = TypeVar("_T")


@dataclass(frozen=True, slots=True)
class Option:
    """What a config field declares: its constraint and, for a command-line option, its flag,
    help text (the default is added from the field) and metavar."""

    constraint: Constraint
    help: str | None = None
    cli: str | None = None
    metavar: str | None = None


def constraint(
    c: Constraint, *, help: str | None = None, cli: str | None = None, metavar: str | None = None
) -> Mapping[str, Option]:
    """Field metadata declaring ``c`` (``field(default=..., metadata=constraint(...))``)."""
    if cli is not None and help is None:
        msg = f"the command-line option {cli} needs a help text."
        raise TypeError(msg)
    return {_KEY: Option(c, help, cli, metavar)}


def checked_field(default: _T, c: Constraint) -> _T:
    """``field(default=default, metadata=constraint(c))``: a field with a default and a
    constraint (use :func:`constraint` for a command-line option)."""
    return field(default=default, metadata=constraint(c))


def field_option(f: Field[Any]) -> Option | None:
    """The :class:`Option` a dataclass field declares, or ``None``."""
    option = f.metadata.get(_KEY)
    return option if isinstance(option, Option) else None


def validate_fields(obj: object) -> None:
    """Check every field of the dataclass instance ``obj`` with its constraint (named
    ``Class.field`` in messages) and store the normalised values; a field without a constraint is
    a programming error (``TypeError``)."""
    if not is_dataclass(obj) or isinstance(obj, type):
        msg = f"validate_fields needs a dataclass instance, got {type(obj).__name__}."
        raise TypeError(msg)
    owner = type(obj).__name__
    for f in fields(obj):
        option = field_option(f)
        if option is None:
            msg = f"{owner}.{f.name} declares no constraint."
            raise TypeError(msg)
        value = option.constraint.check(f"{owner}.{f.name}", getattr(obj, f.name))
        object.__setattr__(obj, f.name, value)


def real(
    name: str,
    value: object,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """``Real(lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open).check(name, value)``."""
    return Real(lo, hi, lo_open, hi_open).check(name, value)


def rectangle(
    name: str, value: object, *, closed: bool = False
) -> tuple[float, float, float, float]:
    """An axis-aligned rectangle ``(x_min, x_max, y_min, y_max)``: 4 finite numbers (a tuple, a
    list or an array) with ``x_min < x_max`` and ``y_min < y_max`` (``<=`` when ``closed``: a
    degenerate rectangle is allowed). Raises TypeError for anything but 4 real numbers, ValueError
    for NaN, infinities or reversed sides."""
    expected = f"{name} must be a sequence of 4 numbers (x_min, x_max, y_min, y_max)"
    # a sequence or a 1-D array (numpy not imported here: the CLI's start); not a set or a str
    ordered = isinstance(value, Sequence) and not isinstance(value, str | bytes)
    items = list(value) if ordered or getattr(value, "ndim", None) == 1 else None  # type: ignore[call-overload]
    if items is None or len(items) != 4:
        raise TypeError(f"{expected}, got {value!r}.")
    x0, x1, y0, y1 = (real(name, v) for v in items)  # TypeError or ValueError, naming the value
    le = "<=" if closed else "<"
    if not (x0 <= x1 and y0 <= y1) or (not closed and not (x0 < x1 and y0 < y1)):
        msg = f"{name} must have x_min {le} x_max and y_min {le} y_max, got {(x0, x1, y0, y1)}."
        raise ValueError(msg)
    return (x0, x1, y0, y1)


def crs_text(value: object, name: str = "crs") -> str | None:
    """``value`` if it is None or the non-blank text of a CRS (a WKT or ``"EPSG:<code>"``,
    not parsed here), else ``TypeError`` / ``ValueError`` naming ``name``."""
    if value is None:
        return None
    if not isinstance(value, str):
        msg = f"{name} must be a str or None, got {type(value).__name__}."
        raise TypeError(msg)
    if not value.strip():
        msg = f"{name} must be a CRS (WKT or 'EPSG:<code>') or None, got {value!r}."
        raise ValueError(msg)
    return value


def boolean(name: str, value: object) -> bool:
    """``value`` as a bool if it is one (Python's or numpy's), else ``TypeError`` naming ``name``:
    no truthiness (``"no"`` is not False, ``None`` is not False)."""
    kind = type(value)
    if not (kind is bool or (kind.__module__ == "numpy" and kind.__name__ in ("bool", "bool_"))):
        msg = f"{name} must be True or False, got {value!r} ({type(value).__name__})."
        raise TypeError(msg)
    return bool(value)


def integer(name: str, value: object, *, lo: int | None = None, hi: int | None = None) -> int:
    """``Integer(lo=lo, hi=hi).check(name, value)``."""
    return Integer(lo, hi).check(name, value)


def spacing(
    name: str,
    value: object,
    bounds_m: tuple[float, float, float, float],
    *,
    max_count: float,
    what: str,
    nodes: bool,
) -> float:
    """A grid spacing over the rectangle ``bounds_m``: in ``(0, shorter side]`` and giving at most
    ``max_count`` cells (``nodes=False``) or nodes (``nodes=True``, one more per axis)."""
    x0, x1, y0, y1 = bounds_m
    step = real(
        f"{name} (at most the universe's shorter side)",
        value,
        lo=0.0,
        lo_open=True,
        hi=min(x1 - x0, y1 - y0),
    )
    extra = 1.0 if nodes else 0.0
    count = ((x1 - x0) / step + extra) * ((y1 - y0) / step + extra)
    if count > max_count:
        msg = (
            f"{name} = {step:g} m gives {count:.3g} {what}; at most {max_count:.0e} are "
            "supported (use a larger value)."
        )
        raise ValueError(msg)
    return step
