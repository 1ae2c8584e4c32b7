from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface, activations

PART = UnevenPartition.geometric(k=3)


def _surface(seed: int = 0) -> SugenoSurface:
    return SugenoSurface(PART, np.random.default_rng(seed).normal(size=PART.shape))


def test_surface__interpolates_consequents_at_peaks() -> None:
    s = _surface()
    X, Y = np.meshgrid(PART.x.peaks_m, PART.y.peaks_m, indexing="ij")
    np.testing.assert_allclose(s(X, Y), s.consequents, atol=1e-12)


def test_surface__equals_the_fuzzy_inference_formula() -> None:
    s = _surface(1)
    rng = np.random.default_rng(2)
    x, y = rng.uniform(-10, 10, 500), rng.uniform(0, 10, 500)
    mu, nu = PART.x.memberships(x), PART.y.memberships(y)
    firing = mu[:, :, None] * nu[:, None, :]  # product t-norm
    np.testing.assert_allclose(firing.sum(axis=(1, 2)), 1.0, atol=1e-12)  # SFP: no normalisation
    expected = np.einsum("nij,ij->n", firing, s.consequents)
    np.testing.assert_allclose(s(x, y), expected, atol=1e-12)


def test_surface__any_shape_and_nan_outside() -> None:
    s = _surface()
    z = s(np.zeros((2, 3, 4)), 5.0)
    assert z.shape == (2, 3, 4)
    out = s(np.array([-10.5, 0.0, 0.0, np.nan]), np.array([5.0, -0.1, 10.1, 5.0]))
    assert np.all(np.isnan(out))
    assert np.isfinite(s(10.0, 10.0)) and np.isfinite(s(-10.0, 0.0))


def test_gradient__matches_finite_differences() -> None:
    s = _surface(3)
    rng = np.random.default_rng(4)
    x, y = rng.uniform(-9.9, 9.9, 300), rng.uniform(0.1, 9.9, 300)
    h = 1e-6
    gx, gy = s.gradient(x, y)
    np.testing.assert_allclose(gx, (s(x + h, y) - s(x - h, y)) / (2 * h), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(gy, (s(x, y + h) - s(x, y - h)) / (2 * h), rtol=1e-5, atol=1e-6)
    gx_out, _ = s.gradient(11.0, 5.0)
    assert np.isnan(gx_out)


def test_activations__at_most_four_rules_summing_to_one() -> None:
    rng = np.random.default_rng(5)
    act = activations(PART, rng.uniform(-10, 10, 100), rng.uniform(0, 10, 100))
    assert act.rule.shape == (4, 100)
    np.testing.assert_allclose(act.strength.sum(axis=0), 1.0)
    assert act.rule.max() < PART.n_rules


def test_surface__validates() -> None:
    with pytest.raises(ValueError, match=r"shape \(n_x, n_y\) = \(7, 4\), got \(4, 7\)"):
        SugenoSurface(PART, np.zeros((4, 7)))
    with pytest.raises(ValueError, match="finite"):
        SugenoSurface(PART, np.full(PART.shape, np.nan))
    with pytest.raises(TypeError, match="UnevenPartition"):
        SugenoSurface("7x4", np.zeros((7, 4)))  # type: ignore[arg-type]
    s = _surface()
    with pytest.raises(ValueError, match="read-only"):
        s.consequents[0, 0] = 1.0


@pytest.mark.parametrize(
    ("consequents", "error", "match"),
    [
        (np.full(PART.shape, "1.0"), TypeError, r"real \(int or float\) array, got dtype <U3"),
        (np.ones(PART.shape, dtype=bool), TypeError, "got dtype bool"),
        (np.full(PART.shape, None), TypeError, "got dtype object"),
        (np.full(PART.shape, 1e308), ValueError, r"finite with \|a_ij\| <= 1e\+300"),
        (np.full(PART.shape, np.nan), ValueError, r"finite with \|a_ij\| <= 1e\+300"),
    ],
)
def test_surface__consequents_must_be_real_and_bounded(
    consequents: np.ndarray, error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        SugenoSurface(PART, consequents)


def test_surface__integer_consequents_are_accepted_as_float() -> None:
    s = SugenoSurface(PART, np.arange(PART.n_rules).reshape(PART.shape))
    assert s.consequents.dtype == np.float64 and s.consequents[0, 1] == 1.0
