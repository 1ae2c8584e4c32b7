"""Uneven standard fuzzy partitions (SFP) of triangular membership functions (paper eq. 2–3).

A :class:`TriangularPartition` on one variable is given by its strictly increasing peaks
``f_0 < … < f_{n-1}``; MF ``i`` is the triangle with vertices ``(f_{i-1}, f_i, f_{i+1})`` (the end
MFs are half triangles), so at most two MFs are non-zero anywhere and they sum to 1 on the
universe ``[f_0, f_{n-1}]`` (eq. 2). :class:`UnevenPartition` is the rule structure of the paper:
``2k+1`` MFs on ``x ∈ [-u_max, u_max]`` and ``k+1`` on ``y ∈ [0, u_max]`` with peaks of eq. 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import boolean, integer, real
from fuzzyterrain._coordinates import real_array, xy_arrays
from fuzzyterrain._limits import MAX_COORDINATE_M, MAX_U_MAX_M, MIN_U_MAX_M

__all__ = [
    "MAX_RULES",
    "MAX_SPACING_RATIO",
    "MAX_U_MAX_M",
    "MIN_PEAK_GAP_RATIO",
    "MIN_U_MAX_M",
    "TriangularPartition",
    "UnevenPartition",
    "checked_partition",
    "uneven_peaks",
]

_LUT_SIZE_MAX = 1 << 18
MIN_PEAK_GAP_RATIO = 1e-12
"""Smallest distance between adjacent peaks, as a share of their span (``1 / gap`` would lose all
precision below it; :func:`uneven_peaks` keeps at least 1.0e-11)."""
MAX_RULES = 2500
"""Largest rule grid accepted (the dense normal matrix alone takes 50 MB at this size)."""
MAX_SPACING_RATIO = 1e9
"""Largest ratio ``r^(k-1)`` of the widest to the narrowest peak spacing of eq. 3, so the peaks
stay finite and distinct: ``r <= MAX_SPACING_RATIO ** (1 / (k - 1))`` (``<= 1e9`` for ``k = 1``)."""
# MIN_U_MAX_M and MAX_U_MAX_M (from _limits): with MAX_SPACING_RATIO and k <= 1000 the peaks of
# eq. 3 lie at least u_max / (k · MAX_SPACING_RATIO) >= 1e-15 m apart.


def uneven_peaks(k: int, r: float, u_max_m: float, *, symmetric: bool) -> NDArray[np.float64]:
    """Peaks of eq. 3: ``f_i = sign(i) (r^|i| - 1) / (r^k - 1) u_max``.

    Parameters
    ----------
    k : int
        Number of MFs on each side of 0 (``1 <= k <= 1000``).
    r : float
        Expansion ratio, ``1 < r <= 1e9 ** (1 / (k - 1))`` (see :data:`MAX_SPACING_RATIO`);
        larger ``r`` concentrates MFs near the sensor.
    u_max_m : float
        Half-width of the x universe and depth of the y universe, metres (``1e-3 <= u_max_m <=
        1e6``).
    symmetric : bool
        ``True`` for ``i = -k..k`` (x), ``False`` for ``i = 0..k`` (y).

    Returns
    -------
    (2k+1,) or (k+1,) float64
        Strictly increasing peaks.
    """
    k = integer("k", k, lo=1, hi=1000)
    symmetric = boolean("symmetric", symmetric)
    r = real("r (expansion ratio)", r, lo=1.0, lo_open=True)
    r_max = 10.0 ** (math.log10(MAX_SPACING_RATIO) / max(k - 1, 1))
    if r > r_max:
        msg = (
            f"r (expansion ratio) must be in (1, {r_max:g}] for k = {k} (the widest peak spacing "
            f"may be at most {MAX_SPACING_RATIO:g} times the narrowest: r**(k-1) <= "
            f"{MAX_SPACING_RATIO:g}), got {r:g}."
        )
        raise ValueError(msg)
    u_max_m = real("u_max_m", u_max_m, lo=MIN_U_MAX_M, hi=MAX_U_MAX_M)
    i = np.arange(-k if symmetric else 0, k + 1)
    peaks = np.sign(i) * (float(r) ** np.abs(i) - 1.0) / (float(r) ** k - 1.0) * float(u_max_m)
    peaks[0] = -float(u_max_m) if symmetric else 0.0  # exact end points despite rounding
    peaks[-1] = float(u_max_m)
    return peaks.astype(np.float64)


@dataclass(frozen=True, slots=True, eq=False)
class TriangularPartition:
    """Standard fuzzy partition of one variable by triangular MFs with shared vertices.

    Parameters
    ----------
    peaks_m : (n,) array_like of float
        Strictly increasing, finite peaks, ``n >= 2``; the universe is ``[peaks[0], peaks[-1]]``.
    """

    peaks_m: NDArray[np.float64]
    _lut: NDArray[np.intp] | None = field(init=False, repr=False)
    _inv_h: float = field(init=False, repr=False)
    _next_peak: NDArray[np.float64] = field(init=False, repr=False)
    _inv_width: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        peaks = real_array("peaks_m", self.peaks_m, "peak positions in metres").copy()
        if peaks.ndim != 1 or peaks.size < 2:
            msg = f"peaks_m must be a 1-D list of at least 2 peaks, got shape {peaks.shape}."
            raise ValueError(msg)
        if not np.all(np.abs(peaks) <= MAX_COORDINATE_M):  # NaN compares False
            msg = (
                f"peaks_m must be finite and within ±{MAX_COORDINATE_M:g} m, got {peaks.tolist()}."
            )
            raise ValueError(msg)
        if not np.all(np.diff(peaks) > 0):
            msg = f"peaks_m must be strictly increasing, got {peaks.tolist()}."
            raise ValueError(msg)
        span = float(peaks[-1] - peaks[0])
        if np.diff(peaks).min() < MIN_PEAK_GAP_RATIO * span:  # 1 / gap would lose all precision
            i = int(np.argmin(np.diff(peaks)))
            msg = (
                f"peaks_m must be at least {MIN_PEAK_GAP_RATIO:g} of their span ({span:g} m) "
                f"apart, got {float(peaks[i + 1])!r} after {float(peaks[i])!r}."
            )
            raise ValueError(msg)
        peaks.setflags(write=False)
        object.__setattr__(self, "peaks_m", peaks)
        # Lookup table from a uniform bin to the interval holding the bin's left edge; bins are no
        # wider than the narrowest interval, so one comparison corrects the estimate (O(1)/point).
        n_bins = math.ceil(2 * span / float(np.diff(peaks).min())) + 1  # <= 2e12 + 2 (gap check)
        if not n_bins <= _LUT_SIZE_MAX:  # very uneven peaks: exact binary search instead
            object.__setattr__(self, "_lut", None)
            object.__setattr__(self, "_inv_h", 0.0)
            object.__setattr__(self, "_next_peak", np.append(peaks[1:-1], np.inf))
            object.__setattr__(self, "_inv_width", 1.0 / np.diff(peaks))
            return
        inv_h = n_bins / span
        edges = peaks[0] + np.arange(n_bins + 1) / inv_h
        lut = np.clip(np.searchsorted(peaks, edges, side="right") - 1, 0, peaks.size - 2)
        object.__setattr__(self, "_lut", lut.astype(np.intp))
        # right end of each interval but the last (+inf: u == peaks[-1] stays in it), 1 / width
        object.__setattr__(self, "_next_peak", np.append(peaks[1:-1], np.inf))
        object.__setattr__(self, "_inv_width", 1.0 / np.diff(peaks))
        object.__setattr__(self, "_inv_h", inv_h)

    @property
    def size(self) -> int:
        """Number of membership functions."""
        return int(self.peaks_m.size)

    @property
    def lower_m(self) -> float:
        """Lower end of the universe."""
        return float(self.peaks_m[0])

    @property
    def upper_m(self) -> float:
        """Upper end of the universe."""
        return float(self.peaks_m[-1])

    def locate(
        self, u: ArrayLike
    ) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.bool_]]:
        """Interval and interpolation weight of each value.

        Parameters
        ----------
        u : array_like of float, any shape

        Returns
        -------
        index : int array, shape of ``u``
            ``i`` such that ``peaks[i] <= u <= peaks[i+1]`` (0 outside the universe).
        weight : float array, shape of ``u``
            ``mu_{i+1}(u)``; ``mu_i(u) = 1 - weight``; NaN outside the universe.
        inside : bool array, shape of ``u``
            ``peaks[0] <= u <= peaks[-1]`` (NaN is outside).
        """
        arr = real_array("u", u, "coordinates in metres")  # was: None located as NaN, True as 1
        shape = arr.shape
        uu = arr.ravel()
        peaks = self.peaks_m
        inside = uu >= peaks[0]
        inside &= uu <= peaks[-1]
        all_inside = bool(inside.all())
        if self._lut is None:
            idx = np.searchsorted(peaks, np.where(inside, uu, peaks[0]), side="right") - 1
            np.clip(idx, 0, peaks.size - 2, out=idx)
        else:
            with np.errstate(over="ignore"):  # far outside (1e308): inf, zeroed below
                t = uu - peaks[0]
                t *= self._inv_h
            if not all_inside:
                t[~inside] = 0.0
            idx = self._lut.take(t.astype(np.intp))
            idx += self._next_peak.take(idx) <= uu
        weight = uu - peaks.take(idx)
        weight *= self._inv_width.take(idx)
        if not all_inside:
            weight[~inside] = np.nan
        np.clip(weight, 0.0, 1.0, out=weight)
        return idx.reshape(shape), weight.reshape(shape), inside.reshape(shape)

    def memberships(self, u: ArrayLike) -> NDArray[np.float64]:
        """Dense membership degrees.

        Parameters
        ----------
        u : array_like of float, any shape

        Returns
        -------
        (*u.shape, n) float64
            ``mu_i(u)``; rows sum to 1 inside the universe; NaN outside.
        """
        idx, w, inside = self.locate(u)  # checks u
        out = np.zeros((*idx.shape, self.size), dtype=np.float64)
        np.put_along_axis(out, idx[..., None], (1.0 - w)[..., None], axis=-1)
        np.put_along_axis(out, idx[..., None] + 1, w[..., None], axis=-1)
        out[~inside] = np.nan
        return out


@dataclass(frozen=True, slots=True, eq=False)
class UnevenPartition:
    """The rule structure: an SFP on x times an SFP on y, ``n_x × n_y`` rules.

    Build the paper's partition with :meth:`geometric` (eq. 3) or pass explicit peaks.

    Parameters
    ----------
    x : TriangularPartition
        MFs of x (right), ``2k+1`` for the paper's structure.
    y : TriangularPartition
        MFs of y (forward), ``k+1`` for the paper's structure.
    """

    x: TriangularPartition
    y: TriangularPartition

    def __post_init__(self) -> None:
        for name in ("x", "y"):
            value = getattr(self, name)
            if not isinstance(value, TriangularPartition):
                msg = f"{name} must be a TriangularPartition, got {type(value).__name__}."
                raise TypeError(msg)
        if self.x.size * self.y.size > MAX_RULES:
            msg = (
                f"at most {MAX_RULES} rules are supported, got {self.x.size} x {self.y.size} = "
                f"{self.x.size * self.y.size}."
            )
            raise ValueError(msg)

    @classmethod
    def geometric(cls, *, k: int = 7, r: float = 1.3, u_max_m: float = 10.0) -> UnevenPartition:
        """The paper's uneven SFP (eq. 3): defaults give 15 × 8 rules on 20 m × 10 m."""
        return cls(
            x=TriangularPartition(uneven_peaks(k, r, u_max_m, symmetric=True)),
            y=TriangularPartition(uneven_peaks(k, r, u_max_m, symmetric=False)),
        )

    @classmethod
    def from_peaks(cls, x_peaks_m: ArrayLike, y_peaks_m: ArrayLike) -> UnevenPartition:
        """A partition from explicit, strictly increasing peak lists (they span the universe).

        Raises
        ------
        TypeError, ValueError
            As :class:`TriangularPartition`, the message naming ``x_peaks_m`` or ``y_peaks_m``.
        """
        axes = []
        for name, peaks in (("x_peaks_m", x_peaks_m), ("y_peaks_m", y_peaks_m)):
            try:
                axes.append(TriangularPartition(peaks))  # type: ignore[arg-type]
            except (TypeError, ValueError) as exc:  # was: "peaks_m must ..." for either axis
                raise type(exc)(str(exc).replace("peaks_m", name, 1)) from None
        return cls(x=axes[0], y=axes[1])

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_x, n_y)`` MFs, i.e. the shape of the consequent grid."""
        return (self.x.size, self.y.size)

    @property
    def n_rules(self) -> int:
        """Number of rules ``n_x * n_y``."""
        return self.x.size * self.y.size

    def same_peaks(self, other: UnevenPartition) -> bool:
        """Whether ``other`` has exactly these peaks on both axes (the same rules and cells)."""
        return self is other or (
            np.array_equal(self.x.peaks_m, other.x.peaks_m)
            and np.array_equal(self.y.peaks_m, other.y.peaks_m)
        )

    @property
    def n_parameters(self) -> int:
        """Parameters as the paper counts them: one per rule plus one per MF (shared vertices)."""
        return self.n_rules + self.x.size + self.y.size

    @property
    def bounds_m(self) -> tuple[float, float, float, float]:
        """Universe ``(x_min, x_max, y_min, y_max)``."""
        return (self.x.lower_m, self.x.upper_m, self.y.lower_m, self.y.upper_m)

    def contains(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.bool_]:
        """Whether each ``(x, y)`` lies in the universe (closed rectangle)."""
        xx, yy = xy_arrays(x, y)
        x0, x1, y0, y1 = self.bounds_m
        return np.asarray((xx >= x0) & (xx <= x1) & (yy >= y0) & (yy <= y1))


def checked_partition(value: object, name: str = "partition") -> UnevenPartition:
    """``value`` if it is an :class:`UnevenPartition`, else ``TypeError`` naming ``name``."""
    if not isinstance(value, UnevenPartition):
        msg = f"{name} must be an UnevenPartition, got {type(value).__name__}."
        raise TypeError(msg)
    return value
