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
from contextlib import AbstractContextManager
from typing import Any

__all__ = ["one_blas_thread"]


@functools.cache
def _controller() -> Any:
    """The BLAS libraries loaded in this process (found once: ~5 ms)."""
    import scipy.linalg  # noqa: F401 (loads scipy's BLAS before it is looked for)
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def one_blas_thread() -> AbstractContextManager[Any]:
    """A context manager limiting BLAS to one thread (nests; ~30 µs to enter and leave)."""
    limit: AbstractContextManager[Any] = _controller().limit(limits=1, user_api="blas")
    return limit
