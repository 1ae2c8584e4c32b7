"""Validation of scalar options at the public boundary, with messages that say what was expected
and what came. Accepts Python and NumPy real scalars (and 0-d NumPy arrays), not ``bool``."""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["integer", "real", "spacing"]


def _bounds(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return " and ".join(parts)


def real(
    name: str,
    value: object,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """``value`` as a finite ``float`` within the bounds, or ``TypeError``/``ValueError``."""
    bounds = _bounds(lo, hi, lo_open, hi_open)
    expected = f"a finite number{' ' + bounds if bounds else ''}"
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        msg = f"{name} must be {expected}, got {value!r} ({type(value).__name__})."
        raise TypeError(msg)
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    ok = math.isfinite(v)
    if ok and lo is not None:
        ok = v > lo if lo_open else v >= lo
    if ok and hi is not None:
        ok = v < hi if hi_open else v <= hi
    if not ok:
        msg = f"{name} must be {expected}, got {value!r}."
        raise ValueError(msg)
    return v


def integer(name: str, value: object, *, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an ``int`` within ``[lo, hi]``, or ``TypeError``/``ValueError``."""
    bounds = _bounds(lo, hi, False, False)
    expected = f"an integer{' ' + bounds if bounds else ''}"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        msg = f"{name} must be {expected}, got {value!r} ({type(value).__name__})."
        raise TypeError(msg)
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        msg = f"{name} must be {expected}, got {value!r}."
        raise ValueError(msg)
    return v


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
