from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyterrain.fuzzy.partition import TriangularPartition, UnevenPartition, uneven_peaks


def test_uneven_peaks__eq3_worked_by_hand() -> None:
    """Eq. 3, ``f_i = sign(i) (r^|i| - 1) / (r^k - 1) u_max``, evaluated by hand.

    k = 3, r = 2, u_max = 10 m: r^k - 1 = 7, so f_1 = 10/7, f_2 = 30/7, f_3 = 70/7 = 10 m.
    k = 2, r = 3, u_max = 8 m: r^k - 1 = 8, so f_1 = 2 m, f_2 = 8 m. Fails on ``r^(|i|-1)``,
    ``r^(k+1)``, a missing ``- 1`` in the numerator, or a sign lost on the negative side.
    """
    x = uneven_peaks(3, 2.0, 10.0, symmetric=True)
    np.testing.assert_allclose(x, [-10.0, -30 / 7, -10 / 7, 0.0, 10 / 7, 30 / 7, 10.0], atol=1e-12)
    y = uneven_peaks(3, 2.0, 10.0, symmetric=False)
    np.testing.assert_allclose(y, [0.0, 10 / 7, 30 / 7, 10.0], atol=1e-12)
    np.testing.assert_allclose(uneven_peaks(2, 3.0, 8.0, symmetric=True), [-8, -2, 0, 2, 8])
    assert x[0] == -10.0 and x[-1] == 10.0 and x[3] == 0.0  # exact ends and centre


def test_uneven_peaks__spacing_grows_by_r_away_from_the_sensor() -> None:
    peaks = uneven_peaks(7, 1.3, 10.0, symmetric=False)
    spacing = np.diff(peaks)
    np.testing.assert_allclose(spacing[1:] / spacing[:-1], 1.3)
    np.testing.assert_allclose(uneven_peaks(7, 1.3, 10.0, symmetric=True)[7:], peaks, atol=0)


@pytest.mark.parametrize(("k", "rules", "params"), [(7, (15, 8), 143), (3, (7, 4), 39)])
def test_uneven_partition__paper_rule_counts_and_parameters(
    k: int, rules: tuple[int, int], params: int
) -> None:
    part = UnevenPartition.geometric(k=k)
    assert part.shape == rules
    assert part.n_rules == rules[0] * rules[1]
    assert part.n_parameters == params
    assert part.bounds_m == (-10.0, 10.0, 0.0, 10.0)


@settings(max_examples=50, deadline=None)
@given(
    k=st.integers(1, 12),
    r=st.floats(1.01, 3.0),
    u=st.lists(st.floats(-12, 12, allow_nan=False), min_size=1, max_size=50),
)
def test_memberships__standard_fuzzy_partition(k: int, r: float, u: list[float]) -> None:
    part = TriangularPartition(uneven_peaks(k, r, 10.0, symmetric=True))
    uu = np.array(u)
    mu = part.memberships(uu)
    inside = (uu >= -10) & (uu <= 10)
    np.testing.assert_allclose(mu[inside].sum(axis=1), 1.0, atol=1e-12)
    assert np.all((mu[inside] >= 0) & (mu[inside] <= 1))
    assert np.all(np.count_nonzero(mu[inside] > 0, axis=1) <= 2)
    assert np.all(np.isnan(mu[~inside]))


def test_memberships__triangles_peak_at_their_peak() -> None:
    part = TriangularPartition(np.array([0.0, 1.0, 3.0]))
    np.testing.assert_allclose(part.memberships(np.array([0.0, 1.0, 3.0])), np.eye(3))
    np.testing.assert_allclose(part.memberships(2.0), [0.0, 0.5, 0.5])
    np.testing.assert_allclose(part.memberships(0.25), [0.75, 0.25, 0.0])
    assert part.memberships(np.zeros((2, 5))).shape == (2, 5, 3)


def test_locate__agrees_with_searchsorted() -> None:
    peaks = uneven_peaks(7, 1.3, 10.0, symmetric=True)
    part = TriangularPartition(peaks)
    u = np.concatenate([np.random.default_rng(0).uniform(-10, 10, 10000), peaks])
    idx, w, inside = part.locate(u)
    ref = np.clip(np.searchsorted(peaks, u, side="right") - 1, 0, peaks.size - 2)
    assert inside.all()
    np.testing.assert_array_equal(idx, ref)
    np.testing.assert_allclose(w, (u - peaks[ref]) / np.diff(peaks)[ref], atol=1e-14)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"k": 0}, "k must be an integer >= 1"),
        ({"k": 2.5}, r"k must be an integer >= 1 and <= 1000, got 2.5 \(float\)"),
        ({"r": 1.0}, r"r \(expansion ratio\) must be a finite number > 1, got 1.0"),
        ({"r": float("nan")}, "r .* > 1"),
        ({"u_max_m": 0.0}, r"u_max_m must be a finite number >= 0.001 and <= 1e\+06, got 0.0"),
        ({"u_max_m": 1e-300}, r"u_max_m must be .*, got 1e-300"),
        ({"r": 1e45}, r"r \(expansion ratio\) must be in \(1, 31.6228\] for k = 7 .*got 1e\+45\."),
        ({"k": 2, "r": 1e200}, r"must be in \(1, 1e\+09\] for k = 2 .*got 1e\+200\."),
        ({"k": 34, "r": 1.9}, r"must be in \(1, 1.87382\] for k = 34 .* r\*\*\(k-1\) <= 1e\+09"),
        ({"r": float("inf")}, r"r \(expansion ratio\) must be a finite number > 1, got inf"),
        ({"u_max_m": -3.0}, "u_max_m"),
        ({"k": 40}, r"at most 2500 rules are supported, got 81 x 41 = 3321"),
    ],
)
def test_uneven_partition__rejects_bad_parameters(kw: dict[str, float], match: str) -> None:
    with pytest.raises((ValueError, TypeError), match=match):
        UnevenPartition.geometric(**kw)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("k", "r", "u_max_m"),
    [(1, 1e9, 10.0), (2, 1e9, 10.0), (7, 10 ** (9 / 6), 10.0), (34, 10 ** (9 / 33), 1e-3)],
)
def test_uneven_peaks__largest_accepted_ratio_gives_finite_distinct_peaks(
    k: int, r: float, u_max_m: float
) -> None:
    for symmetric in (True, False):
        peaks = uneven_peaks(k, r, u_max_m, symmetric=symmetric)
        gaps = np.diff(peaks)
        assert np.all(np.isfinite(peaks)) and np.all(gaps > 0)
        assert gaps.max() / gaps.min() <= 1e9 * (1 + 1e-9)
        assert np.all(np.isfinite(TriangularPartition(peaks).memberships(peaks)))
    UnevenPartition.geometric(k=k, r=r, u_max_m=u_max_m)  # validates as a whole, too


def test_uneven_partition__accepts_numpy_scalars() -> None:
    part = UnevenPartition.geometric(k=np.int64(3), r=np.float32(1.3), u_max_m=np.float64(10))
    assert part.shape == (7, 4)


def test_uneven_partition__explicit_peaks() -> None:
    part = UnevenPartition.from_peaks([-4.0, 0.0, 1.0, 4.0], [0.0, 2.0, 5.0])
    assert part.shape == (4, 3)
    assert part.bounds_m == (-4.0, 4.0, 0.0, 5.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        UnevenPartition.from_peaks([0.0, 2.0, 1.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="at least 2 peaks"):
        UnevenPartition.from_peaks([0.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="finite"):
        UnevenPartition.from_peaks([0.0, np.inf], [0.0, 1.0])
    with pytest.raises(TypeError, match="TriangularPartition"):
        UnevenPartition(x=[0.0, 1.0], y=TriangularPartition(np.array([0.0, 1.0])))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "peaks",
    [
        uneven_peaks(25, 1.3, 10.0, symmetric=True),  # lookup table close to its size cap
        uneven_peaks(40, 1.3, 10.0, symmetric=True),  # too uneven: binary search
        uneven_peaks(60, 1.3, 10.0, symmetric=True),
        np.array([0.0, 1e-6, 2e-6, 3e-6, 10.0]),
    ],
)
def test_locate__exact_for_very_uneven_peaks(peaks: np.ndarray) -> None:
    part = TriangularPartition(peaks)
    rng = np.random.default_rng(1)
    u = np.concatenate(
        [rng.uniform(peaks[0], peaks[-1], 50000), peaks, (peaks[1:] + peaks[:-1]) / 2]
    )
    idx, w, inside = part.locate(u)
    ref = np.clip(np.searchsorted(peaks, u, side="right") - 1, 0, peaks.size - 2)
    assert inside.all()
    np.testing.assert_array_equal(idx, ref)
    np.testing.assert_allclose(w, (u - peaks[ref]) / np.diff(peaks)[ref], atol=1e-9)
    np.testing.assert_allclose(part.memberships(u).sum(axis=-1), 1.0, atol=1e-12)


def test_locate__both_paths_are_exercised() -> None:
    assert TriangularPartition(uneven_peaks(25, 1.3, 10.0, symmetric=True))._lut is not None
    assert TriangularPartition(uneven_peaks(40, 1.3, 10.0, symmetric=True))._lut is None


def test_memberships__tiny_gaps() -> None:
    part = TriangularPartition(np.array([0.0, 1e-6, 2e-6, 3e-6, 10.0]))
    np.testing.assert_allclose(part.memberships(2.5e-6), [0.0, 0.0, 0.5, 0.5, 0.0], atol=1e-9)


@pytest.mark.parametrize(
    ("peaks", "match"),
    [
        ([0.0, 1e-310, 1.0], r"at least 1e-12 of their span \(1 m\) apart, got 1e-310 after 0\.0"),
        ([0.0, 5e-13, 1.0], r"at least 1e-12 of their span \(1 m\) apart, got 5e-13 after 0\.0"),
        ([-1e308, 1e308], r"peaks_m must be finite and within ±1e\+09 m"),
        ([0.0, np.nan], r"peaks_m must be finite and within ±1e\+09 m"),
    ],
)
def test_triangular_partition__refuses_peaks_it_cannot_resolve(
    peaks: list[float], match: str
) -> None:
    """Was: OverflowError "cannot convert float infinity to integer" (a 1e-310 m gap) and
    "cannot convert float NaN to integer" with overflow warnings (peaks at ±1e308 m)."""
    with pytest.raises(ValueError, match=match):
        TriangularPartition(np.array(peaks))
    TriangularPartition(np.array([0.0, 1e-12, 1.0]))  # 1e-12 of the span: accepted
    TriangularPartition(np.array([-1e9, 1e9]))
