"""Progress bars for long CLI steps: tqdm on a terminal, silent otherwise or with ``--quiet``."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["ProgressCallback", "progress_bar"]

ProgressCallback = Callable[[int, int, str], None]
"""``callback(done, total, label)``."""


@contextmanager
def progress_bar(enabled: bool, *, unit: str = "step") -> Iterator[ProgressCallback | None]:
    """A tqdm progress callback on a terminal; ``None`` if disabled, not a TTY or tqdm missing."""
    if not enabled or not sys.stderr.isatty():
        yield None
        return
    try:
        from tqdm import tqdm
        from tqdm.contrib.logging import logging_redirect_tqdm
    except ImportError:
        yield None
        return
    bar: Any = None

    def update(done: int, total: int, label: str) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=total, unit=unit, file=sys.stderr, dynamic_ncols=True)
        if total != bar.total:
            bar.total = total
        bar.set_description_str(label[:40])
        bar.update(done - bar.n)

    try:
        with logging_redirect_tqdm():  # log lines above the bar, not through it
            yield update
    finally:
        if bar is not None:
            bar.close()
