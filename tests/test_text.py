"""Counts in messages (``fuzzyterrain._text``)."""

from __future__ import annotations

import pytest

from fuzzyterrain._text import counted


@pytest.mark.parametrize(
    ("n", "text"),
    [(0, "0 points"), (1, "1 point"), (2, "2 points"), (9999, "9999 points"),
     (10_000, "10,000 points"), (5032, "5032 points")],
)  # fmt: skip
def test_counted__singular_only_for_one(n: int, text: str) -> None:
    """Was: "1 points at exactly (0, 0, 0)", "1 training points left out"."""
    assert counted(n, "point") == text
