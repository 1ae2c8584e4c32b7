"""Words in messages: counts (``counted(1, "point")`` is "1 point", ``counted(3, "point")``
"3 points") and long texts cut short (a CRS's WKT)."""

from __future__ import annotations

__all__ = ["counted", "shortened"]


def counted(n: int, noun: str) -> str:
    """``n`` and ``noun``, plural (``noun + "s"``) unless ``n`` is 1, with thousands separators
    from 10,000 on."""
    number = f"{n:,}" if abs(n) >= 10_000 else str(n)
    return f"{number} {noun}" if n == 1 else f"{number} {noun}s"


def shortened(text: str, limit: int = 40) -> str:
    """``text``, or its first ``limit - 3`` characters and ``...`` when it is longer."""
    return text if len(text) <= limit else text[: limit - 3] + "..."
