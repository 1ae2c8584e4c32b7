from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

from fuzzyterrain.fuzzy.box_qp import solve_box_qp


@pytest.mark.parametrize("max_iter", [100, 0])  # 0 forces the BVLS fallback
def test_solve_box_qp__kkt_point_inside_the_box(max_iter: int) -> None:
    rng = np.random.default_rng(3)
    for _ in range(10):
        A = rng.normal(size=(80, 30))
        v = rng.normal(0.5, 2.0, 80)  # many unconstrained values far outside [0, 1]
        G, b = A.T @ A, A.T @ v
        a = solve_box_qp(G, b, 0.0, 1.0, max_iter=max_iter)
        assert a.min() >= 0.0 and a.max() <= 1.0
        ref = scipy.optimize.lsq_linear(A, v, bounds=(0, 1), method="bvls", tol=1e-14).x
        np.testing.assert_allclose(a, ref, atol=1e-8)
        unconstrained = np.linalg.solve(G, b)
        assert unconstrained.min() < 0 or unconstrained.max() > 1  # the bounds are active


def test_solve_box_qp__interior_solution_is_the_unconstrained_one() -> None:
    G = np.array([[2.0, 0.5], [0.5, 1.0]])
    x = np.array([0.3, 0.6])
    np.testing.assert_allclose(solve_box_qp(G, G @ x, 0.0, 1.0), x, atol=1e-14)
