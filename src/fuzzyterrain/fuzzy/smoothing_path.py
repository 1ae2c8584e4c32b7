"""One factorisation of the normal equations for every smoothing weight, and the posterior of ``H``.

:class:`SmoothingPath` solves :meth:`NormalEquations.solve
<fuzzyterrain.fuzzy.normal_equations.NormalEquations.solve>` for any smoothing weight ``λ`` and
gives the fit statistics of a smoothing search (GCV, REML) and the posterior covariance of the
consequents. :func:`posterior_std` turns that covariance into the standard deviation of the
elevation ``H`` at points: ``H(x, y) = φᵀ a`` with at most four non-zero rule strengths ``φ``, so ::

    Var H(x, y) = φᵀ C φ,    C = σ² (S + λP)⁻¹,    σ² = RSS / (W − tr)

(Bayesian posterior under the model of :meth:`SmoothingPath.reml`; with ``λ = 0`` and a tiny
ridge it is also the sampling variance of the least-squares fit under noise of variance
``σ² / w``).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import real
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy._threads import one_blas_thread
from fuzzyterrain.fuzzy.laplacian import laplacian_gram
from fuzzyterrain.fuzzy.normal_equations import DEFAULT_RIDGE, NormalEquations
from fuzzyterrain.fuzzy.sugeno import activations

__all__ = ["SmoothingPath", "posterior_std", "smoothing_path"]


def smoothing_path(equations: NormalEquations, *, ridge: float = DEFAULT_RIDGE) -> SmoothingPath:
    """One factorisation of ``equations`` for every smoothing weight at this ridge."""
    if not isinstance(equations, NormalEquations):
        msg = f"equations must be NormalEquations, got {type(equations).__name__}."
        raise TypeError(msg)
    return SmoothingPath(equations, real("ridge", ridge, lo=0.0))


class SmoothingPath:
    """Solutions, fit statistics and posterior covariance for any smoothing weight ``λ``.

    With ``S = G + ridge·I`` and ``P = (W / M) LᵀL``, the generalised eigendecomposition
    ``P V = S V Λ`` with ``Vᵀ S V = I`` gives ``(S + λ P)⁻¹ = V (I + λ Λ)⁻¹ Vᵀ`` for every ``λ``
    from one ``O(R³)`` factorisation; each solve is then ``O(R²)``.

    Parameters
    ----------
    equations : NormalEquations
    ridge : float
        Ridge weight ``>= 0`` (``S`` must be positive definite).
    """

    __slots__ = (
        "_centred_rhs",
        "_centred_zz",
        "_eigval",
        "_eigvec",
        "_gram_eig",
        "_log_terms",
        "_rhs_eig",
        "equations",
        "ridge",
    )

    def __init__(self, equations: NormalEquations, ridge: float) -> None:
        equations._check_data()
        self.equations = equations
        self.ridge = ridge
        S = equations.gram.copy()
        S[np.diag_indices_from(S)] += ridge
        P = equations.weight_sum * laplacian_gram(equations.partition)
        with one_blas_thread():
            try:
                eigval, eigvec = scipy.linalg.eigh(P, S, driver="gvd", check_finite=False)
            except np.linalg.LinAlgError as exc:
                msg = "the least-squares system is singular; use a ridge weight > 0."
                raise TrainingError(msg) from exc
            self._gram_eig = np.sum(eigvec * (equations.gram @ eigvec), axis=0)
        self._eigval = np.maximum(eigval, 0.0)
        self._eigvec = eigvec
        self._centred_rhs = equations.rhs_about_mean()
        self._rhs_eig = eigvec.T @ self._centred_rhs
        mean_off = equations.mean_m - equations.shift_m
        self._centred_zz = (
            equations.wzz_sum - 2 * mean_off * equations.wz_sum + mean_off**2 * equations.weight_sum
        )
        positive = self._eigval > 1e-12 * max(float(self._eigval.max(initial=0.0)), 1e-300)
        self._log_terms = (self._eigval[positive], int(np.count_nonzero(positive)))

    def _damping(self, smoothing: float) -> NDArray[np.float64]:
        return np.asarray(1.0 / (1.0 + real("smoothing", smoothing, lo=0.0) * self._eigval))

    def centred_consequents(self, smoothing: float) -> NDArray[np.float64]:
        """Consequents minus the data's mean, flat ``(R,)``."""
        return np.asarray(self._eigvec @ (self._damping(smoothing) * self._rhs_eig))

    def consequents(self, smoothing: float) -> NDArray[np.float64]:
        """The ``(n_x, n_y)`` consequents (equal to ``NormalEquations.solve``)."""
        a = self.centred_consequents(smoothing) + self.equations.mean_m
        return np.asarray(a.reshape(self.equations.partition.shape))

    def effective_parameters(self, smoothing: float) -> float:
        """Trace of the (weighted) hat matrix, ``tr((S + λP)⁻¹ G)``."""
        return float(np.sum(self._damping(smoothing) * self._gram_eig))

    def residual_sum(self, smoothing: float) -> float:
        """Weighted residual sum of squares ``Σ w (φᵀa − z)²`` of the solution."""
        return self._residual_sum(self.centred_consequents(smoothing))

    def _residual_sum(self, c: NDArray[np.float64]) -> float:
        rss = self._centred_zz - 2 * c @ self._centred_rhs + c @ self.equations.gram @ c
        return max(float(rss), 0.0)

    def gcv(self, smoothing: float) -> float:
        """Generalised cross-validation score ``W · RSS / (W − tr)²`` (lower is better)."""
        w = self.equations.weight_sum
        dof = w - self.effective_parameters(smoothing)
        if dof <= 0:
            return float("inf")
        return w * self.residual_sum(smoothing) / dof**2

    def penalty(self, smoothing: float) -> float:
        """``aᵀ P a`` of the solution (its roughness; zero on planes)."""
        d = self._damping(smoothing)
        return float(np.sum(self._eigval * (d * self._rhs_eig) ** 2))

    def reml(self, smoothing: float) -> float:
        """Restricted marginal likelihood criterion (``−2 log``, up to a constant; lower is better).

        Gaussian model ``z = φᵀa + ε``, ``ε ~ N(0, σ²/w)``, with the improper smoothness prior
        ``a ~ N(·, σ² (λP)⁺)`` and ``σ²`` profiled out (Wood 2011)::

            (W − M₀) log(RSS + λ aᵀPa) + Σ log(1 + λΛᵢ) − rank(P) log λ

        ``M₀`` is the dimension of the prior's null space (bilinear surfaces). ``λ = 0`` gives
        ``inf`` (the improper limit).
        """
        lam = real("smoothing", smoothing, lo=0.0)
        eigval, rank = self._log_terms
        dof = self.equations.weight_sum - (self._eigval.size - rank)
        if lam == 0 or dof <= 0:
            return float("inf")
        damped = self._damping(lam) * self._rhs_eig
        rss = self._residual_sum(np.asarray(self._eigvec @ damped))
        fit = rss + lam * float(np.sum(self._eigval * damped**2))
        return float(
            dof * math.log(max(fit, 1e-300)) + np.sum(np.log1p(lam * eigval)) - rank * math.log(lam)
        )

    def covariance(self, smoothing: float, *, sigma2: float) -> NDArray[np.float64]:
        """Posterior covariance of the flat consequents, ``σ² (S + λP)⁻¹``, ``(R, R)``."""
        sigma2 = real("sigma2", sigma2, lo=0.0)
        V = self._eigvec * self._damping(smoothing)
        with one_blas_thread():
            return np.asarray(sigma2 * (V @ self._eigvec.T))

    def noise_variance(self, smoothing: float) -> float:
        """Estimate ``σ² = RSS / (W − tr)`` of the unit-weight noise, m².

        Raises
        ------
        TrainingError
            When the fit leaves less than one residual degree of freedom (``W − tr < 1``).
        """
        dof = self.equations.weight_sum - self.effective_parameters(smoothing)
        if dof < 1:
            msg = (
                f"cannot estimate the noise: {self.equations.weight_sum:g} (weighted) points fit "
                f"{self.effective_parameters(smoothing):.4g} effective parameters."
            )
            raise TrainingError(msg)
        return self.residual_sum(smoothing) / dof


def posterior_std(
    fit: NormalEquations | SmoothingPath,
    x_m: ArrayLike,
    y_m: ArrayLike,
    *,
    smoothing: float = 0.0,
    ridge: float | None = None,
    sigma2: float | None = None,
) -> NDArray[np.float64]:
    """Posterior standard deviation of the elevation ``H`` at points, metres.

    Parameters
    ----------
    fit : NormalEquations or SmoothingPath
        The equations of the fit (or their factorisation, to reuse it for many calls).
    x_m, y_m : array_like of float, broadcastable
        Query points, metres.
    smoothing : float, default 0
        Smoothing weight of the fit.
    ridge : float, optional
        Ridge of the fit; only with ``NormalEquations`` (default 1e-6, ``DEFAULT_RIDGE``).
    sigma2 : float, optional
        Noise variance of a unit-weight point, m²; default :meth:`SmoothingPath.noise_variance`.

    Returns
    -------
    ndarray of float64, broadcast shape of ``x_m`` and ``y_m``
        ``sqrt(φᵀ C φ)``; NaN outside the universe.

    Raises
    ------
    TrainingError
        When the equations hold no data or leave less than one residual degree of freedom.
    """
    if isinstance(fit, NormalEquations):
        path = smoothing_path(fit) if ridge is None else smoothing_path(fit, ridge=ridge)
    elif isinstance(fit, SmoothingPath):
        if ridge is not None:
            msg = "ridge is fixed by the SmoothingPath; pass it to NormalEquations.smoothing_path."
            raise ValueError(msg)
        path = fit
    else:
        msg = f"fit must be NormalEquations or SmoothingPath, got {type(fit).__name__}."
        raise TypeError(msg)
    smoothing = real("smoothing", smoothing, lo=0.0)
    s2 = path.noise_variance(smoothing) if sigma2 is None else real("sigma2", sigma2, lo=0.0)
    xx, yy = np.broadcast_arrays(
        np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
    )
    act = activations(path.equations.partition, xx, yy)
    cov = path.covariance(smoothing, sigma2=s2)
    rule, phi = act.rule.T, act.strength.T  # (n, 4)
    var = np.einsum("nk,nkl,nl->n", phi, cov[rule[:, :, None], rule[:, None, :]], phi)
    std = np.sqrt(np.maximum(var, 0.0))
    std[~act.inside] = np.nan
    return np.asarray(std.reshape(xx.shape), dtype=np.float64)
