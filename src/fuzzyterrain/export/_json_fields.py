"""Strict reading of JSON values: numbers are JSON numbers (no strings, no booleans), finite,
lists have the stated lengths; messages name the value and describe what came in JSON terms.

Every function raises ``TypeError`` (wrong JSON type) or ``ValueError`` (wrong value) with a
message starting with the given ``name``; callers add the file.
"""

from __future__ import annotations

import json
import math
import reprlib
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["describe", "integer", "list_of", "number", "numbers", "read_json"]


def describe(value: object) -> str:
    """A short description of a parsed JSON value, for messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"the boolean {json.dumps(value)}"
    if isinstance(value, str):
        return f"a string {reprlib.repr(value)}"
    if isinstance(value, list):
        return f"a list of length {len(value)}"
    if isinstance(value, dict):
        return "an object"
    return reprlib.repr(value)


def number(name: str, value: object) -> float:
    """A finite JSON number (int or float, not bool) as a float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        msg = f"{name} must be a number, got {describe(value)}."
        raise TypeError(msg)
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range
        v = math.inf
    if not math.isfinite(v):
        msg = f"{name} must be a finite number, got {describe(value)}."
        raise ValueError(msg)
    return v


def integer(name: str, value: object) -> int:
    """A JSON integer (not bool, not ``3.0``) of at most 2**53 in magnitude (RFC 8259's range of
    exchangeable integers; a float64 holds each exactly)."""
    if isinstance(value, bool) or not isinstance(value, int):
        msg = f"{name} must be an integer, got {describe(value)}."
        raise TypeError(msg)
    if abs(value) > 2**53:
        about = f"10**{int(abs(value).bit_length() * 0.30103)}"  # str() of it may be refused
        msg = f"{name} must be an integer of at most 2**53 in magnitude, got about {about}."
        raise ValueError(msg)
    return value


def list_of(name: str, value: object, length: int | None, what: str) -> list[Any]:
    """A JSON list, of ``length`` items unless ``None`` (``what`` names the items in messages)."""
    if not isinstance(value, list):
        msg = f"{name} must be a list of {what}, got {describe(value)}."
        raise TypeError(msg)
    if length is not None and len(value) != length:
        msg = f"{name} must be a list of {length} {what}, got a list of length {len(value)}."
        raise ValueError(msg)
    return value


def numbers(name: str, value: object, length: int | None, what: str) -> NDArray[np.float64]:
    """A JSON list of finite numbers (see :func:`number`) as a ``(length,)`` float64 array."""
    items = list_of(name, value, length, what)
    return np.array([number(f"{name}[{i}]", v) for i, v in enumerate(items)], dtype=np.float64)


def _reject_constant(name: str) -> float:
    msg = f"{name} is not allowed: numbers must be finite"
    raise ValueError(msg)


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            msg = f"duplicate key {key!r}"
            raise ValueError(msg)
        out[key] = value
    return out


def read_json(p: Path) -> object:
    """Parse ``p`` as UTF-8 JSON; NaN/Infinity, duplicate keys, undecodable bytes and nesting
    too deep for the parser raise ``ValueError("not valid JSON (...)")``."""
    try:
        text = p.read_text(encoding="utf-8")
        return json.loads(text, parse_constant=_reject_constant, object_pairs_hook=_unique_keys)
    except (ValueError, RecursionError) as exc:  # UnicodeDecodeError, JSONDecodeError, hooks
        kind = "nested too deeply" if isinstance(exc, RecursionError) else str(exc)
        msg = f"not valid JSON ({kind})."
        raise ValueError(msg) from exc
