from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from fuzzyterrain._checks import integer, real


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
