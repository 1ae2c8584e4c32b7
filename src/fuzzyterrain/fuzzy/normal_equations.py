"""The normal equations of the zero-order Sugeno model as a value: sums, reweighting, solves.

For points ``(x_n, y_n, z_n)`` with weights ``w_n`` inside the universe of a partition, the design
row ``φ_n`` holds the (at most four) rule strengths ``μ_i(x_n) ν_j(y_n)``, which sum to 1 (SFP).
:class:`NormalEquations` keeps the sufficient statistics of the weighted least-squares problem ::

    G = Σ w_n φ_n φ_nᵀ,   b = Σ w_n φ_n (z_n − s),   Σ w_n,   Σ w_n (z_n − s),   Σ w_n (z_n − s)²

about a shift ``s`` (for precision), so that sums over scans, tiles or chunks are exact (``+``),
a robust fit re-weights the same located points (:meth:`NormalEquations.reweighted`), and one
factorisation serves a whole smoothing search
(:class:`~fuzzyterrain.fuzzy.smoothing_path.SmoothingPath`).

Objective of :meth:`NormalEquations.solve`, with ``m`` the weighted mean elevation::

    Σ w_n (φ_nᵀ a − z_n)²  +  ridge · ‖a − m‖²  +  smoothing · (W / M) · ‖L a‖²

The ridge pulls rules without data toward the data's mean, not toward ``z = 0``: because the rows
``φ_n`` sum to 1, translating every ``z_n`` by ``t`` translates every consequent by exactly ``t``.
``L`` is the consequent grid's Laplacian
(:func:`~fuzzyterrain.fuzzy.laplacian.laplacian_matrix`; zero on planes, ``M`` rows) and
``W = Σ w_n``, so ``smoothing`` weighs the mean squared Laplacian against the mean squared residual.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import real
from fuzzyterrain._limits import DEFAULT_RIDGE
from fuzzyterrain.errors import TrainingError
from fuzzyterrain.fuzzy._threads import one_blas_thread
from fuzzyterrain.fuzzy.box_qp import solve_box_qp
from fuzzyterrain.fuzzy.design import Design, accumulate, as_vector, locate, point_weights
from fuzzyterrain.fuzzy.laplacian import laplacian_gram
from fuzzyterrain.fuzzy.partition import UnevenPartition, checked_partition

__all__ = ["DEFAULT_RIDGE", "NormalEquations"]


@dataclass(frozen=True, slots=True, eq=False)
class NormalEquations:
    """Sufficient statistics of the weighted zero-order least-squares problem on one partition.

    Build with :meth:`from_points`; combine with ``+`` (same partition), which is exact.

    Attributes
    ----------
    partition : UnevenPartition
    gram : (R, R) float64
        ``G = Σ w φ φᵀ``, flat rule index ``i * n_y + j``.
    rhs : (R,) float64
        ``b = Σ w φ (z − shift_m)``.
    n_points : int
        Points inside the universe.
    weight_sum, wz_sum, wzz_sum : float
        ``Σ w``, ``Σ w (z − shift_m)``, ``Σ w (z − shift_m)²``.
    shift_m : float
        Reference elevation of the sums (a number near the data, for precision only).
    design : Design or None
        The located points, kept for :meth:`reweighted` (``None`` after ``+`` of values that
        dropped theirs, or when built with ``keep_design=False``).
    _unit_sums : (13, n_cells_present) float64 or None
        The design's per-cell moments with unit weights about ``shift_m``
        (:meth:`Design.cell_sums`), kept by :meth:`from_points` without weights so that a robust
        fit (:func:`~fuzzyterrain.fuzzy.robust.fit_ground`) re-weights without summing them again.
    """

    partition: UnevenPartition
    gram: NDArray[np.float64]
    rhs: NDArray[np.float64]
    n_points: int
    weight_sum: float
    wz_sum: float
    wzz_sum: float
    shift_m: float
    design: Design | None = None
    _unit_sums: NDArray[np.float64] | None = field(default=None, repr=False)

    @classmethod
    def from_points(
        cls,
        partition: UnevenPartition,
        x_m: ArrayLike,
        y_m: ArrayLike,
        z_m: ArrayLike,
        *,
        weights: ArrayLike | None = None,
        keep_design: bool = True,
    ) -> NormalEquations:
        """Accumulate the equations of points (those outside the universe are ignored).

        Parameters
        ----------
        partition : UnevenPartition
        x_m, y_m, z_m : (n,) array_like of float
            Inputs and targets, finite (NaN coordinates are refused, not dropped as outside).
        weights : (n,) array_like of float, optional
            Finite weights ``>= 0`` (default 1).
        keep_design : bool, default True
            Keep the located points so that :meth:`reweighted` can be used.
        """
        checked_partition(partition)
        design, inside = locate(partition, x_m, y_m, z_m)
        w = None
        if weights is not None:
            w = point_weights("weights", weights, inside.size)[inside]
        return cls._build(partition, design, w, keep_design=keep_design)

    @classmethod
    def from_grid(
        cls,
        partition: UnevenPartition,
        x_m: ArrayLike,
        y_m: ArrayLike,
        values: ArrayLike,
    ) -> NormalEquations:
        """The equations of the points of a full tensor grid (weights 1), without a design.

        Equal to :meth:`from_points` on ``meshgrid(x_m, y_m, indexing="ij")`` but built from the
        1-D memberships: ``G = (Mₓᵀ Mₓ) ⊗ (M_yᵀ M_y)`` and ``b = Mₓᵀ (V − s) M_y``.

        Parameters
        ----------
        partition : UnevenPartition
        x_m : (n_cx,) array_like of float
        y_m : (n_cy,) array_like of float
            Grid coordinates, all inside the universe.
        values : (n_cx, n_cy) array_like of float
            Finite targets at the grid points.
        """
        checked_partition(partition)
        x, y = as_vector("x_m", x_m), as_vector("y_m", y_m)
        d = np.array(values, dtype=np.float64)  # a copy: shifted in place below
        if d.shape != (x.size, y.size) or not np.isfinite(d).all():
            msg = f"values must be finite with shape ({x.size}, {y.size}), got shape {d.shape}."
            raise ValueError(msg)
        x0, x1, y0, y1 = partition.bounds_m
        if not (
            x.size and y.size and x0 <= x.min() <= x.max() <= x1 and y0 <= y.min() <= y.max() <= y1
        ):
            msg = "x_m and y_m must be non-empty and lie inside the universe of the partition."
            raise ValueError(msg)
        mx, my = partition.x.memberships(x), partition.y.memberships(y)
        shift = float(np.median(d)) if d.size else 0.0
        d -= shift
        return cls(
            partition,
            np.asarray(np.kron(mx.T @ mx, my.T @ my), dtype=np.float64),
            # einsum, not BLAS: a threaded GEMM here costs more than the whole sum
            np.asarray(np.einsum("aj,jb->ab", np.einsum("ia,ij->aj", mx, d), my).ravel()),
            int(d.size),
            float(d.size),
            float(d.sum()),
            float(np.einsum("ij,ij->", d, d)),
            shift,
        )

    @classmethod
    def _build(
        cls,
        partition: UnevenPartition,
        design: Design,
        weights: NDArray[np.float64] | None,
        *,
        keep_design: bool,
        shift_m: float | None = None,
    ) -> NormalEquations:
        shift = shift_m
        if shift is None:
            shift = float(np.median(design.z_m)) if design.z_m.size else 0.0
        gram, rhs, sums, moments = accumulate(partition, design, weights, shift)
        keep = keep_design and weights is None
        return cls(
            partition,
            gram,
            rhs,
            int(design.z_m.size),
            float(sums[0]),
            float(sums[1]),
            float(sums[2]),
            shift,
            design if keep_design else None,
            moments if keep else None,
        )

    def reweighted(self, weights: ArrayLike) -> NormalEquations:
        """The same located points with new weights, ``(n_points,)`` finite and ``>= 0``."""
        if self.design is None:
            msg = "these normal equations keep no design (built with keep_design=False or summed)."
            raise ValueError(msg)
        w = point_weights("weights", weights, self.n_points)
        return self._build(self.partition, self.design, w, keep_design=True, shift_m=self.shift_m)

    def shifted_to(self, shift_m: float) -> NormalEquations:
        """The same equations about another reference elevation (drops nothing).

        Exact in exact arithmetic; in floating point a far move costs precision (in a probe, a
        reference 1e8 m away changed the solution by 2 mm, 1e12 m away by 45 m): move it by at
        most about the data's own span, as the sums over scans and tiles do.
        """
        d = self.shift_m - real("shift_m", shift_m)
        g1 = self.gram.sum(axis=1)  # Σ w φ, because the rows φ sum to 1
        return NormalEquations(
            self.partition,
            self.gram,
            self.rhs + d * g1,
            self.n_points,
            self.weight_sum,
            self.wz_sum + d * self.weight_sum,
            self.wzz_sum + 2 * d * self.wz_sum + d * d * self.weight_sum,
            float(shift_m),
            self.design,
        )

    def __add__(self, other: object) -> NormalEquations:
        if not isinstance(other, NormalEquations):
            return NotImplemented
        a, b = self.partition, other.partition
        if not a.same_peaks(b):
            msg = "normal equations can only be added on the same partition."
            raise ValueError(msg)
        o = other.shifted_to(self.shift_m)
        design = None
        if self.design is not None and o.design is not None:
            d1, d2 = self.design, o.design
            design = Design(
                np.concatenate([d1.cell, d2.cell]),
                np.concatenate([d1.wx, d2.wx]),
                np.concatenate([d1.wy, d2.wy]),
                np.concatenate([d1.z_m, d2.z_m]),
            )
        return NormalEquations(
            self.partition,
            self.gram + o.gram,
            self.rhs + o.rhs,
            self.n_points + o.n_points,
            self.weight_sum + o.weight_sum,
            self.wz_sum + o.wz_sum,
            self.wzz_sum + o.wzz_sum,
            self.shift_m,
            design,
        )

    @property
    def mean_m(self) -> float:
        """Weighted mean target (``shift_m`` when there is no weight)."""
        if self.weight_sum <= 0:
            return self.shift_m
        return self.shift_m + self.wz_sum / self.weight_sum

    def rhs_about_mean(self) -> NDArray[np.float64]:
        """``Σ w φ (z − m)``, ``(R,)``, with ``m`` = :attr:`mean_m` (the centred right side)."""
        return np.asarray(self.rhs - (self.mean_m - self.shift_m) * self.gram.sum(axis=1))

    def solve(
        self,
        *,
        ridge: float = DEFAULT_RIDGE,
        smoothing: float = 0.0,
        bounds: tuple[float, float] | None = None,
    ) -> NDArray[np.float64]:
        """The ``(n_x, n_y)`` consequents minimising the objective of the module docstring.

        Parameters
        ----------
        ridge, smoothing : float
            Weights ``>= 0`` of the ridge (toward :attr:`mean_m`) and of the Laplacian penalty.
        bounds : (float, float), optional
            ``(lo, hi)`` with ``lo < hi``: minimise subject to ``lo <= a <= hi`` (a box QP,
            :func:`~fuzzyterrain.fuzzy.box_qp.solve_box_qp`) instead of the plain solve.

        Raises
        ------
        TrainingError
            When no point (or no weight) lies in the universe, or the system is singular:
            ``ridge = 0`` with consequents that neither the data nor the smoothing determine
            (rules that no point touches, points on a line), or a smoothing weight that swamps
            the data's terms.
        """
        ridge = real("ridge", ridge, lo=0.0)
        smoothing = real("smoothing", smoothing, lo=0.0)
        if bounds is not None:
            if not isinstance(bounds, tuple | list) or len(bounds) != 2:
                msg = f"bounds must be a pair (lo, hi) of numbers, got {bounds!r}."
                raise TypeError(msg)
            lo, hi = (real("bounds", v) for v in bounds)
            if not lo < hi:
                msg = f"bounds must be (lo, hi) with lo < hi, got {bounds!r}."
                raise ValueError(msg)
        self._check_data()
        system = self.gram.copy()
        system.flat[:: system.shape[0] + 1] += ridge  # the diagonal
        if smoothing > 0:
            system += (smoothing * self.weight_sum) * laplacian_gram(self.partition)
        mean = self.mean_m
        rhs = self.rhs_about_mean()
        try:
            with one_blas_thread():
                if bounds is None:  # LAPACK directly: scipy's cho_factor costs twice as much
                    factor, info = scipy.linalg.lapack.dpotrf(system, lower=False, clean=False)
                    if info:
                        raise np.linalg.LinAlgError
                    a = scipy.linalg.lapack.dpotrs(factor, rhs, lower=False)[0] + mean
                else:
                    a = np.clip(solve_box_qp(system, rhs, lo - mean, hi - mean) + mean, lo, hi)
        except np.linalg.LinAlgError as exc:
            empty = int(np.count_nonzero(np.diag(self.gram) <= 0))
            if smoothing > 0 and ridge > 0:  # the Laplacian swamps the data's and ridge's terms
                msg = (
                    f"the least-squares system is numerically singular: the smoothing weight "
                    f"{smoothing:g} is too large for the data ({empty} rules without data); "
                    "use a smaller smoothing weight."
                )
            elif smoothing > 0:  # no ridge: consequents left free, or the Laplacian swamps the data
                msg = (
                    f"the least-squares system is singular ({empty} rules without data): the data "
                    f"and the smoothing leave consequents free, or the smoothing weight "
                    f"{smoothing:g} swamps the data; use a ridge > 0 or a smaller smoothing weight."
                )
            else:
                msg = (
                    f"the least-squares system is singular ({empty} rules without data); "
                    "use a ridge or smoothing weight > 0."
                )
            raise TrainingError(msg) from exc
        return np.asarray(a, dtype=np.float64).reshape(self.partition.shape)

    def _check_data(self) -> None:
        if self.n_points == 0 or self.weight_sum <= 0:
            x0, x1, y0, y1 = self.partition.bounds_m
            msg = (
                f"no training point inside the universe x in [{x0:g}, {x1:g}] m, "
                f"y in [{y0:g}, {y1:g}] m (or none with a weight > 0)."
            )
            raise TrainingError(msg)
