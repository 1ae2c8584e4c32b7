"""follow_neighbours: known answers, the maximum principle, and the checks of its inputs."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.fuzzy.extension import follow_neighbours
from fuzzyterrain.fuzzy.partition import UnevenPartition


def _uniform(nx: int, ny: int) -> UnevenPartition:
    return UnevenPartition.from_peaks(np.arange(nx, dtype=float), np.arange(ny, dtype=float))


def test_follow_neighbours__free_rules_between_two_ends_are_linear() -> None:
    part = _uniform(5, 2)
    a = np.full((5, 2), 100.0)  # the free values are replaced whatever they were
    a[0], a[4] = 0.0, 4.0
    supported = np.zeros((5, 2), dtype=bool)
    supported[[0, 4]] = True
    out = follow_neighbours(part, a, supported)
    np.testing.assert_allclose(out[:, 0], [0.0, 1.0, 2.0, 3.0, 4.0], rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(out[:, 1], out[:, 0], rtol=0.0, atol=1e-12)
    assert a[2, 0] == 100.0  # the input is not changed


def test_follow_neighbours__uneven_peaks_weigh_the_nearer_neighbour_more() -> None:
    part = UnevenPartition.from_peaks(np.array([0.0, 1.0, 3.0]), np.array([0.0, 1.0]))
    a = np.array([[0.0, 0.0], [9.0, 9.0], [3.0, 3.0]])
    out = follow_neighbours(part, a, np.array([[True, True], [False, False], [True, True]]))
    # weights 1/1 and 1/4: (1 * 0 + 0.25 * 3) / 1.25
    np.testing.assert_allclose(out[1], 0.6, rtol=1e-12)


def test_follow_neighbours__free_rules_stay_within_the_supported_range() -> None:
    rng = np.random.default_rng(5)
    part = _uniform(15, 8)
    a = rng.normal(0.0, 1.0, part.shape)
    supported = rng.random(part.shape) < 0.3
    out = follow_neighbours(part, 40.0 * a, supported)
    np.testing.assert_array_equal(out[supported], 40.0 * a[supported])
    lo, hi = (40.0 * a[supported]).min(), (40.0 * a[supported]).max()
    assert np.all((out >= lo - 1e-9) & (out <= hi + 1e-9))
    inner = ~supported  # each free rule is the weighted mean of its neighbours
    pad = np.pad(out, 1, mode="edge")
    pad_n = np.pad(np.ones(part.shape), 1)
    nb = pad[:-2, 1:-1] * pad_n[:-2, 1:-1] + pad[2:, 1:-1] * pad_n[2:, 1:-1]
    nb = nb + pad[1:-1, :-2] * pad_n[1:-1, :-2] + pad[1:-1, 2:] * pad_n[1:-1, 2:]
    count = pad_n[:-2, 1:-1] + pad_n[2:, 1:-1] + pad_n[1:-1, :-2] + pad_n[1:-1, 2:]
    np.testing.assert_allclose(out[inner], (nb / count)[inner], rtol=0.0, atol=1e-9)


def test_follow_neighbours__all_or_none_supported_is_unchanged() -> None:
    part = _uniform(3, 3)
    a = np.arange(9.0).reshape(3, 3)
    for mask in (np.ones((3, 3), bool), np.zeros((3, 3), bool)):
        np.testing.assert_array_equal(follow_neighbours(part, a, mask), a)


def test_follow_neighbours__bad_inputs() -> None:
    part = _uniform(3, 2)
    ok = np.ones((3, 2), dtype=bool)
    with pytest.raises(TypeError, match="partition must be an UnevenPartition, got str"):
        follow_neighbours("p", np.zeros((3, 2)), ok)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"consequents_m must have shape \(3, 2\), got \(2, 3\)"):
        follow_neighbours(part, np.zeros((2, 3)), ok)
    with pytest.raises(ValueError, match=r"supported must have shape \(3, 2\), got \(3,\)"):
        follow_neighbours(part, np.zeros((3, 2)), ok[:, 0])
    with pytest.raises(ValueError, match="supported must be a boolean array, got dtype int64"):
        follow_neighbours(part, np.zeros((3, 2)), ok.astype(np.int64))
    with pytest.raises(ValueError, match="consequents_m must be finite"):
        follow_neighbours(part, np.full((3, 2), np.nan), ok)


@pytest.mark.parametrize("shape", [(9, 4), (4, 9), (2, 25)])
def test_follow_neighbours__equals_a_dense_solve_of_the_harmonic_equations(
    shape: tuple[int, int],
) -> None:
    """Oracle: each free rule equal to the 1/h²-weighted mean of its grid neighbours, solved
    densely. Catches the free rules numbered in one order and written back in another (the
    banded solve numbers them along the longer axis), and a wrong band."""
    rng = np.random.default_rng(sum(shape))
    part = UnevenPartition.from_peaks(
        np.cumsum(rng.uniform(0.5, 2.0, shape[0])), np.cumsum(rng.uniform(0.5, 2.0, shape[1]))
    )
    a = rng.normal(0.0, 1.0, shape)
    supported = rng.uniform(size=shape) < 0.3
    supported[0, 0] = True
    free = np.flatnonzero(~supported.ravel())
    n = free.size
    system, rhs = np.zeros((n, n)), np.zeros(n)
    where = {int(f): k for k, f in enumerate(free)}
    gx, gy = np.diff(part.x.peaks_m), np.diff(part.y.peaks_m)
    for k, f in enumerate(free):
        i, j = divmod(int(f), shape[1])
        for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            ni, nj = i + di, j + dj
            if not (0 <= ni < shape[0] and 0 <= nj < shape[1]):
                continue
            w = 1.0 / (gx[min(i, ni)] ** 2 if di else gy[min(j, nj)] ** 2)
            system[k, k] += w
            nb = ni * shape[1] + nj
            if nb in where:
                system[k, where[nb]] -= w
            else:
                rhs[k] += w * a[ni, nj]
    expected = a.copy()
    expected.ravel()[free] = np.linalg.solve(system, rhs)
    out = follow_neighbours(part, a, supported)
    np.testing.assert_allclose(out, expected, rtol=0.0, atol=1e-10)


def test_follow_neighbours__a_singular_system_is_a_training_error() -> None:
    """Peaks 1e-8 m beside ones 1 m apart: the system is singular in floating point (was a bare
    numpy LinAlgError)."""
    from fuzzyterrain.errors import TrainingError

    part = UnevenPartition.from_peaks(np.array([0.0, 1.0, 1.0 + 1e-8]), np.array([0.0, 1e-8]))
    supported = np.zeros((3, 2), dtype=bool)
    supported[0] = True
    with pytest.raises(TrainingError, match=r"could not follow their neighbours.*1e-08 m to 1 m"):
        follow_neighbours(part, np.array([[1.0, 2.0], [0.0, 0.0], [0.0, 0.0]]), supported)
