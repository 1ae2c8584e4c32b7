"""Declarative constraints: what one value must be, checked at the public boundary.

A constraint (:class:`Real`, :class:`Integer`, :class:`OneOf`, :class:`Optional`, :class:`Auto`,
:class:`InstanceOf`, :class:`TupleOf`, :class:`Seed`) checks one value with
``check(name, value)``, which returns the value normalised (a ``float``, an ``int``, a ``tuple``) or
raises ``TypeError`` (wrong type) / ``ValueError`` (out of bounds) with a message that says what was
expected and what came: ``"MapConfig.r must be a finite number > 1, got 0.5."``. ``describe()`` is
the expected part of that message, ``parse(text)`` reads a command-line value and
``describe(cli=True)`` says what such a value may be, in the command line's spelling (``'none'``
where Python has ``None``). Numbers accept Python and NumPy real scalars (and 0-d NumPy arrays),
not ``bool``.

Config fields declare them and the one-call checks use them: :mod:`fuzzyterrain._checks`.
"""

from __future__ import annotations

import math
import numbers
import sys
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

from fuzzyterrain._limits import SEED_MAX

__all__ = [
    "Auto",
    "Constraint",
    "InstanceOf",
    "Integer",
    "OneOf",
    "Optional",
    "Real",
    "Seed",
    "TupleOf",
]


def _bounds(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return " and ".join(parts)


def _type_error(name: str, expected: str, value: object) -> TypeError:
    return TypeError(f"{name} must be {expected}, got {value!r} ({type(value).__name__}).")


def _value_error(name: str, expected: str, value: object) -> ValueError:
    return ValueError(f"{name} must be {expected}, got {value!r}.")


def _ndarray_dims(value: object) -> int | None:
    """``value.ndim`` of a NumPy array, else ``None`` (NumPy is not imported here: a value can only
    be an array if NumPy is loaded already, which keeps ``fuzzyterrain --help`` fast)."""
    np = sys.modules.get("numpy")
    return value.ndim if np is not None and isinstance(value, np.ndarray) else None


def _scalar(value: object) -> object:
    return value.item() if _ndarray_dims(value) == 0 else value  # type: ignore[attr-defined]


class Constraint(ABC):
    """What one value must be."""

    __slots__ = ()

    @abstractmethod
    def describe(self, *, cli: bool = False) -> str:
        """The expectation, as it reads after "must be"; with ``cli``, as a command-line value is
        spelled (the word :meth:`parse` reads, such as ``'none'``, for a Python value)."""

    @abstractmethod
    def check(self, name: str, value: object) -> Any:
        """``value`` normalised, or ``TypeError``/``ValueError`` naming ``name``."""

    def parse(self, text: str) -> Any:
        """A command-line value (``ValueError`` if it cannot be read); not yet checked."""
        return text


@dataclass(frozen=True, slots=True)
class Real(Constraint):
    """A finite real number within the bounds, as ``float``."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

    def describe(self, *, cli: bool = False) -> str:
        bounds = _bounds(self.lo, self.hi, self.lo_open, self.hi_open)
        return f"a finite number{' ' + bounds if bounds else ''}"

    def check(self, name: str, value: object) -> float:
        value = _scalar(value)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise _type_error(name, self.describe(), value)
        try:
            v = float(value)
        except OverflowError:
            v = math.inf
        ok = math.isfinite(v)
        if ok and self.lo is not None:
            ok = v > self.lo if self.lo_open else v >= self.lo
        if ok and self.hi is not None:
            ok = v < self.hi if self.hi_open else v <= self.hi
        if not ok:
            raise _value_error(name, self.describe(), value)
        return v

    def parse(self, text: str) -> float:
        return float(text)


@dataclass(frozen=True, slots=True)
class Integer(Constraint):
    """An integer (Python or NumPy, not ``bool``) within ``[lo, hi]``, as ``int``."""

    lo: int | None = None
    hi: int | None = None

    def describe(self, *, cli: bool = False) -> str:
        bounds = _bounds(self.lo, self.hi, False, False)
        return f"an integer{' ' + bounds if bounds else ''}"

    def check(self, name: str, value: object) -> int:
        value = _scalar(value)
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise _type_error(name, self.describe(), value)
        v = int(value)
        if (self.lo is not None and v < self.lo) or (self.hi is not None and v > self.hi):
            raise _value_error(name, self.describe(), value)
        return v

    def parse(self, text: str) -> int:
        return int(text)


@dataclass(frozen=True, slots=True)
class OneOf(Constraint):
    """One of ``choices`` (all strings, or all numbers), returned as the matching choice."""

    choices: tuple[str, ...] | tuple[float, ...]

    def describe(self, *, cli: bool = False) -> str:
        return f"one of {list(self.choices)}"

    def _numeric(self) -> bool:
        return not all(isinstance(c, str) for c in self.choices)

    def check(self, name: str, value: object) -> Any:
        value = _scalar(value)
        kind = numbers.Real if self._numeric() else str
        if isinstance(value, bool) or not isinstance(value, kind):
            raise _type_error(name, self.describe(), value)
        if value not in self.choices:
            raise _value_error(name, self.describe(), value)
        return self.choices[self.choices.index(value)]

    def parse(self, text: str) -> Any:
        return float(text) if self._numeric() else text


@dataclass(frozen=True, slots=True)
class _Either(Constraint):
    """A special value (the word :attr:`WORD` on the command line) or a value of ``inner``."""

    WORD: ClassVar[str] = ""
    VALUE: ClassVar[object] = None
    inner: Constraint

    def is_special(self, value: object) -> bool:
        """Whether ``value`` is the special value."""
        return value is self.VALUE

    def check(self, name: str, value: object) -> Any:
        if self.is_special(value):
            return value
        try:
            return self.inner.check(name, value)
        except TypeError:
            raise _type_error(name, self.describe(), value) from None
        except ValueError:
            raise _value_error(name, self.describe(), value) from None

    def parse(self, text: str) -> Any:
        return self.VALUE if text.strip().lower() == self.WORD else self.inner.parse(text)


@dataclass(frozen=True, slots=True)
class Optional(_Either):
    """``None`` (``none`` on the command line) or a value of ``inner``."""

    WORD: ClassVar[str] = "none"

    def describe(self, *, cli: bool = False) -> str:
        return f"{self.inner.describe(cli=cli)}, or {repr(self.WORD) if cli else 'None'}"


@dataclass(frozen=True, slots=True)
class Auto(_Either):
    """The string ``"auto"`` (chosen from the data) or a value of ``inner``."""

    WORD: ClassVar[str] = "auto"
    VALUE: ClassVar[object] = "auto"

    def is_special(self, value: object) -> bool:
        return isinstance(value, str) and value == "auto"

    def describe(self, *, cli: bool = False) -> str:
        return f"'auto' or {self.inner.describe(cli=cli)}"


@dataclass(frozen=True, slots=True)
class InstanceOf(Constraint):
    """An instance of ``types`` (``bool`` only if asked for), returned as it is."""

    types: type | tuple[type, ...]

    def describe(self, *, cli: bool = False) -> str:
        names = [
            t.__name__ for t in (self.types if isinstance(self.types, tuple) else (self.types,))
        ]
        return f"a {', '.join(names[:-1])} or {names[-1]}" if len(names) > 1 else f"a {names[0]}"

    def check(self, name: str, value: object) -> Any:
        wants_bool = self.types is bool or (isinstance(self.types, tuple) and bool in self.types)
        if not isinstance(value, self.types) or (isinstance(value, bool) and not wants_bool):
            raise _type_error(name, self.describe(), value)
        return value


@dataclass(frozen=True, slots=True)
class TupleOf(Constraint):
    """A sequence (tuple, list or 1-D array) of ``length`` items (any number if ``None``), each
    checked by ``item`` as ``name[i]``; returned as a tuple."""

    item: Constraint
    length: int | None = None

    def describe(self, *, cli: bool = False) -> str:
        n = "" if self.length is None else f" of {self.length}"
        return f"a tuple{n} (each {self.item.describe(cli=cli)})"

    def check(self, name: str, value: object) -> tuple[Any, ...]:
        if isinstance(value, tuple | list):
            items = list(value)
        elif _ndarray_dims(value) == 1:
            items = value.tolist()  # type: ignore[attr-defined]
        else:
            raise _type_error(name, self.describe(), value)
        if self.length is not None and len(items) != self.length:
            raise _value_error(name, self.describe(), value)
        return tuple(self.item.check(f"{name}[{i}]", v) for i, v in enumerate(items))


@dataclass(frozen=True, slots=True)
class Seed(Constraint):
    """A source of randomness: an integer in ``[0, 2**63 - 1]``, a NumPy ``Generator`` or
    ``None`` (fresh entropy)."""

    def describe(self, *, cli: bool = False) -> str:
        if cli:  # no Generator on the command line
            return "an integer in [0, 2**63 - 1], or 'none'"
        return "an int in [0, 2**63 - 1], a numpy Generator or None"

    def check(self, name: str, value: object) -> Any:
        np = sys.modules.get("numpy")
        if value is None or (np is not None and isinstance(value, np.random.Generator)):
            return value
        value = _scalar(value)
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise _type_error(name, self.describe(), value)
        if not 0 <= int(value) <= SEED_MAX:
            raise _value_error(name, self.describe(), value)
        return int(value)

    def parse(self, text: str) -> Any:
        return None if text.strip().lower() == "none" else int(text)
