from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import pytest

from fuzzyterrain._checks import constraint, integer, real, validate_fields
from fuzzyterrain._constraints import (
    Auto,
    Constraint,
    Integer,
    OneOf,
    Optional,
    Real,
    Seed,
    TupleOf,
)


def test_real__accepts_python_and_numpy_scalars() -> None:
    assert real("x", 1) == 1.0
    assert real("x", np.float32(0.5)) == 0.5
    assert real("x", np.array(2.0)) == 2.0  # 0-d array
    assert real("x", Fraction(1, 4)) == 0.25


@pytest.mark.parametrize(
    ("value", "exc", "match"),
    [
        (True, TypeError, r"got True \(bool\)"),
        (np.bool_(True), TypeError, "bool"),
        ("1", TypeError, r"got '1' \(str\)"),
        (np.array([1.0, 2.0]), TypeError, "ndarray"),
        (10**400, ValueError, "must be a finite number"),
        (float("nan"), ValueError, "must be a finite number"),
        (-1.0, ValueError, r"must be a finite number >= 0 and <= 1, got -1.0"),
    ],
)
def test_real__rejects_with_a_clear_message(
    value: object, exc: type[Exception], match: str
) -> None:
    with pytest.raises(exc, match=match):
        real("x", value, lo=0.0, hi=1.0)


def test_integer__bounds_and_types() -> None:
    assert integer("k", np.int64(3), lo=1) == 3
    with pytest.raises(TypeError, match=r"got 2.5 \(float\)"):
        integer("k", 2.5)
    with pytest.raises(ValueError, match="k must be an integer >= 1, got 0"):
        integer("k", 0, lo=1)


def test_one_of__returns_the_choice_and_refuses_bool_and_other_types() -> None:
    assert OneOf((1.0, 0.5)).check("p", np.float32(0.5)) == 0.5
    with pytest.raises(TypeError, match=r"p must be one of \[1.0, 0.5\], got True \(bool\)"):
        OneOf((1.0, 0.5)).check("p", True)  # True == 1.0
    with pytest.raises(ValueError, match=r"train must be one of \['lse'\], got 'x'"):
        OneOf(("lse",)).check("train", "x")


def test_optional_tuple_and_seed__messages_name_the_whole_expectation() -> None:
    with pytest.raises(ValueError, match=r"p must be a finite number > 0, or None, got 0"):
        Optional(Real(lo=0, lo_open=True)).check("p", 0)
    assert TupleOf(Integer(lo=2)).check("faces", np.array([3, 4])) == (3, 4)
    with pytest.raises(ValueError, match=r"faces\[1\] must be an integer >= 2, got 1"):
        TupleOf(Integer(lo=2)).check("faces", [3, 1])
    assert Seed().check("seed", np.int64(3)) == 3
    with pytest.raises(ValueError, match=r"seed must be an int in \[0, 2\*\*63 - 1\]"):
        Seed().check("seed", 2**63)


@pytest.mark.parametrize(
    ("c", "python", "cli"),
    [
        (
            Optional(Real(lo=0, lo_open=True)),
            "a finite number > 0, or None",
            "a finite number > 0, or 'none'",
        ),
        (Auto(Real(lo=0)), "'auto' or a finite number >= 0", "'auto' or a finite number >= 0"),
        (
            TupleOf(Optional(Integer(lo=1)), 2),
            "a tuple of 2 (each an integer >= 1, or None)",
            "a tuple of 2 (each an integer >= 1, or 'none')",
        ),
        (
            Seed(),
            "an int in [0, 2**63 - 1], a numpy Generator or None",
            "an integer in [0, 2**63 - 1], or 'none'",
        ),
        (Real(lo=0, hi=1), "a finite number >= 0 and <= 1", "a finite number >= 0 and <= 1"),
    ],
)
def test_describe__cli_spells_the_words_parse_reads(c: Constraint, python: str, cli: str) -> None:
    """Catches Python's ``None`` in a command-line message; the library keeps it."""
    assert c.describe() == python
    assert c.describe(cli=True) == cli


def test_cli_messages__show_the_value_as_typed() -> None:
    import argparse

    from fuzzyterrain.cli.options import argument_type, checked_option, typed

    assert [typed(t) for t in ("0", "1e400", "nan", "-1.5", "abc_d")] == [
        "0",
        "1e400",
        "nan",
        "-1.5",
        "abc_d",
    ]
    assert [typed(t) for t in (" 0", "a b", "", "x" * 33, "'")] == [
        "' 0'",
        "'a b'",
        "''",
        repr("x" * 33),
        '"\'"',
    ]
    assert typed(0.0) == "0.0"  # a value already read: its repr
    c = Optional(Real(lo=0, lo_open=True))
    with pytest.raises(
        ValueError, match=r"^--cell must be a finite number > 0, or 'none', got 0\.$"
    ):
        checked_option(c, "--cell", "0")
    with pytest.raises(ValueError, match=r"^--cell must be .*, or 'none', got 0\.0\.$"):
        checked_option(c, "--cell", 0.0)
    assert checked_option(c, "--cell", "None") is None
    assert checked_option(c, "--cell", "2") == 2.0
    with pytest.raises(
        argparse.ArgumentTypeError, match=r"expected a finite number > 0, or 'none', got '0'"
    ):
        argument_type(c)("0")


@dataclass(frozen=True)
class _Undeclared:
    a: int = field(default=1, metadata=constraint(Integer(lo=0)))
    b: int = 2

    def __post_init__(self) -> None:
        validate_fields(self)


def test_validate_fields__a_field_without_constraint_is_a_programming_error() -> None:
    with pytest.raises(TypeError, match=r"_Undeclared\.b declares no constraint"):
        _Undeclared()


def test_checks__import_no_numpy() -> None:
    code = "import sys, fuzzyterrain._checks, fuzzyterrain.mapping.config; print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
