"""One BLAS thread around the small dense factorisations of the fuzzy models.

The systems here have ``R ≈ 100–300`` unknowns. OpenBLAS splits their Cholesky factorisations,
eigendecompositions and products over all cores, and on a busy 2-core machine its threads wait
for each other: a 143 × 143 generalised ``eigh`` took 270 ms with 2 threads and 7 ms with one
(``benchmarks/bench_map.py``). :func:`one_blas_thread` limits BLAS (numpy's and scipy's) to one
thread for the duration of a ``with`` block and restores the previous limits afterwards; the
limit is process-wide, as BLAS threads are.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["one_blas_thread"]

_depth = 0  # how many one_blas_thread blocks are open (the limit is process-wide too)


@functools.cache
def _controller() -> Any:
    """The BLAS libraries loaded in this process (found once: ~5 ms)."""
    import scipy.linalg  # noqa: F401 (loads scipy's BLAS before it is looked for)
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Limit BLAS to one thread inside the block (~30 µs; a nested block costs nothing)."""
    global _depth
    if _depth:  # an outer block holds the limit (in any thread: then only speed differs)
        yield
        return
    with _controller().limit(limits=1, user_api="blas"):
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
