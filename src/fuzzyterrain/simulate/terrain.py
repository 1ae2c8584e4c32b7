"""Seeded procedural terrain: a bilinear height field in the sensor frame.

The terrain is the sum of

* a gentle plane (``slope_x``, ``slope_y``: rise per metre),
* smooth relief: a sum of random plane waves with wavelengths between ``relief_wavelength_min_m``
  and ``relief_wavelength_max_m`` (amplitude proportional to wavelength), scaled to a standard
  deviation of ``relief_std_m`` (tens of centimetres peak to peak over 20 m by default),
* roughness: Gaussian-filtered white noise with correlation length ``roughness_length_m`` and
  standard deviation ``roughness_std_m`` (centimetres),
* a few smooth rock mounds ``h = H (1 - s^2)^2`` (``s`` = elliptical radius / footprint radius),
  placed at random in front of the sensor, away from the ``keep_clear`` discs,

sampled on a square grid of nodes and shifted so that the ground under the sensor (XY = 0) is at
``z = -sensor_height_m``. Between nodes the surface is bilinear
(:class:`~fuzzyterrain.simulate.heightfield.HeightField`), which is both the simulated surface and
the ground truth, so evaluation against it is exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import checked_field, validate_fields
from fuzzyterrain._constraints import Integer, Real, Seed, TupleOf
from fuzzyterrain.simulate.heightfield import HeightField

__all__ = ["TerrainConfig", "make_terrain"]

#: (x_m, y_m, radius_m) discs kept free of rocks by default: the sensor and the paper's persons.
DEFAULT_KEEP_CLEAR: tuple[tuple[float, float, float], ...] = (
    (0.0, 0.0, 1.5),
    (0.05, 2.94, 1.2),
    (3.49, 1.83, 1.2),
    (-0.14, 7.26, 1.2),
)


_POSITIVE = Real(lo=0.0, lo_open=True)
_PAIR = TupleOf(_POSITIVE, length=2)
MAX_TERRAIN_NODES = 25_000_000
"""Most nodes of a simulated terrain grid (16x the default 1,241 x 1,241; its float64 heights and
relief then take a few hundred MB)."""


def _check_pair(name: str, pair: tuple[float, float]) -> None:
    if not pair[0] <= pair[1]:
        msg = f"{name} must be a (min, max) pair with 0 < min <= max, got {pair!r}."
        raise ValueError(msg)


def _at_least(name: str, value: float, other: str, lo: float) -> None:
    if not value >= lo:
        msg = f"{name} must be >= {other} = {lo:g}, got {value!r}."
        raise ValueError(msg)


@dataclass(frozen=True, slots=True, kw_only=True)
class TerrainConfig:
    """Parameters of the procedural terrain (all lengths in metres).

    Parameters
    ----------
    half_extent_m : float
        The grid covers ``[-half_extent_m, half_extent_m]`` in X and Y (default 31 m, beyond the
        scanner's 30 m maximum range). Must be a multiple of ``cell_m``.
    cell_m : float
        Node spacing of the height field (default 5 cm).
    slope_x, slope_y : float
        Rise of the ground plane per metre toward +X and +Y (default 0.5 % and 2 %).
    relief_std_m : float
        Standard deviation of the smooth relief (default 7 cm).
    relief_wavelength_min_m, relief_wavelength_max_m : float
        Wavelength band of the relief waves (default 3 m to 25 m).
    relief_waves : int
        Number of plane waves summed (default 24).
    roughness_std_m : float
        Standard deviation of the small-scale roughness (default 2.5 cm, chosen so that the
        paper's 15 x 8 map at p = 0.5 has an RMSE near its 0.024 m on the `none` scene).
    roughness_length_m : float
        Gaussian correlation length of the roughness (default 15 cm; must be >= ``cell_m``).
    n_rocks : int
        Number of rock mounds (default 5).
    rock_radius_m, rock_height_m : (float, float)
        Ranges from which each rock's footprint radius and height are drawn.
    rock_region_m : (float, float, float, float)
        ``(x_min, x_max, y_min, y_max)`` of the rock centres (default in front of the sensor).
    keep_clear : tuple of (x_m, y_m, radius_m)
        Discs no rock footprint may touch (default: the sensor and the paper's person positions).
    """

    half_extent_m: float = checked_field(31.0, _POSITIVE)
    cell_m: float = checked_field(0.05, _POSITIVE)
    slope_x: float = checked_field(0.005, Real(lo=-1.0, hi=1.0))
    slope_y: float = checked_field(0.02, Real(lo=-1.0, hi=1.0))
    relief_std_m: float = checked_field(0.07, Real(lo=0.0))
    relief_wavelength_min_m: float = checked_field(3.0, _POSITIVE)
    relief_wavelength_max_m: float = checked_field(25.0, _POSITIVE)
    relief_waves: int = checked_field(24, Integer(lo=1))
    roughness_std_m: float = checked_field(0.025, Real(lo=0.0))
    roughness_length_m: float = checked_field(0.15, _POSITIVE)
    n_rocks: int = checked_field(5, Integer(lo=0))
    rock_radius_m: tuple[float, float] = checked_field((0.25, 0.5), _PAIR)
    rock_height_m: tuple[float, float] = checked_field((0.08, 0.25), _PAIR)
    rock_region_m: tuple[float, float, float, float] = checked_field(
        (-8.0, 8.0, 1.5, 9.5), TupleOf(Real(), length=4)
    )
    keep_clear: tuple[tuple[float, float, float], ...] = checked_field(
        DEFAULT_KEEP_CLEAR, TupleOf(TupleOf(Real(), length=3))
    )

    def __post_init__(self) -> None:
        validate_fields(self)
        _at_least("half_extent_m", self.half_extent_m, "cell_m", self.cell_m)
        ratio = self.half_extent_m / self.cell_m
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            msg = (
                f"half_extent_m must be a multiple of cell_m (so XY = 0 is a node), got "
                f"{self.half_extent_m!r} / {self.cell_m!r} = {ratio:.6g}."
            )
            raise ValueError(msg)
        nodes = (2 * round(ratio) + 1) ** 2
        if nodes > MAX_TERRAIN_NODES:  # was: accepted, then a MemoryError (29 TiB at 1e5 m)
            msg = (
                f"the terrain grid would have {nodes:,} nodes ({2 * round(ratio) + 1:,} per side), "
                f"more than {MAX_TERRAIN_NODES:,}: use a smaller half_extent_m or a larger cell_m."
            )
            raise ValueError(msg)
        _at_least(
            "relief_wavelength_max_m",
            self.relief_wavelength_max_m,
            "relief_wavelength_min_m",
            self.relief_wavelength_min_m,
        )
        _at_least("roughness_length_m", self.roughness_length_m, "cell_m", self.cell_m)
        _check_pair("rock_radius_m", self.rock_radius_m)
        _check_pair("rock_height_m", self.rock_height_m)
        x0, x1, y0, y1 = self.rock_region_m
        limit = self.half_extent_m - self.rock_radius_m[1] - self.cell_m
        if not (x0 < x1 and y0 < y1) or (
            self.n_rocks > 0 and max(abs(x0), abs(x1), abs(y0), abs(y1)) > limit
        ):
            msg = (
                "rock_region_m must be (x_min, x_max, y_min, y_max) with min < max and, with "
                "rocks, |coordinates| <= half_extent_m - max rock radius - cell_m = "
                f"{limit:g}, got {self.rock_region_m!r}."
            )
            raise ValueError(msg)
        for disc in self.keep_clear:
            if not disc[2] >= 0:
                msg = f"keep_clear entries must be (x_m, y_m, radius_m >= 0), got {disc!r}."
                raise ValueError(msg)

    @classmethod
    def flat(cls, *, half_extent_m: float = 31.0, cell_m: float = 0.05) -> TerrainConfig:
        """A perfectly flat, level ground (for known-answer tests)."""
        return cls(
            half_extent_m=half_extent_m,
            cell_m=cell_m,
            slope_x=0.0,
            slope_y=0.0,
            relief_std_m=0.0,
            roughness_std_m=0.0,
            n_rocks=0,
        )


def _relief(
    cfg: TerrainConfig, axis: NDArray[np.float64], rng: np.random.Generator
) -> NDArray[np.float64]:
    """Sum of random plane waves on the (n, n) grid ``axis x axis``, scaled to ``relief_std_m``."""
    n = axis.size
    k = cfg.relief_waves
    lam = np.exp(
        rng.uniform(math.log(cfg.relief_wavelength_min_m), math.log(cfg.relief_wavelength_max_m), k)
    )
    theta = rng.uniform(0.0, 2 * math.pi, k)
    phase = rng.uniform(0.0, 2 * math.pi, k)
    if cfg.relief_std_m == 0.0:
        return np.zeros((n, n), dtype=np.float64)
    amp = cfg.relief_std_m * lam / math.sqrt(float(np.sum(lam**2)) / 2.0)  # sum a^2 / 2 = std^2
    kx = 2 * math.pi / lam * np.cos(theta)
    ky = 2 * math.pi / lam * np.sin(theta)
    # sum_k a_k cos(kx_k x + ky_k y + ph_k) = Re(EY EX), a (ny, K) x (K, nx) product; einsum
    # without ``optimize`` avoids BLAS, whose summation order may depend on the thread count.
    ey = amp[None, :] * np.exp(1j * np.outer(axis, ky))
    ex = np.exp(1j * (np.outer(kx, axis) + phase[:, None]))
    out: NDArray[np.float64] = np.ascontiguousarray(np.einsum("jk,ki->ji", ey, ex).real)
    return out


def _roughness(cfg: TerrainConfig, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
    from scipy.ndimage import gaussian_filter

    if cfg.roughness_std_m == 0.0:
        return np.zeros((n, n), dtype=np.float64)
    noise = rng.standard_normal((n, n))
    smooth: NDArray[np.float64] = gaussian_filter(
        noise, sigma=cfg.roughness_length_m / cfg.cell_m, mode="reflect", truncate=3.0
    )
    std = float(np.std(smooth))
    smooth *= cfg.roughness_std_m / std
    return smooth


def _rocks(
    cfg: TerrainConfig, axis: NDArray[np.float64], z: NDArray[np.float64], rng: np.random.Generator
) -> None:
    """Add ``cfg.n_rocks`` smooth mounds to ``z`` in place (rejection sampling of positions)."""
    x0, x1, y0, y1 = cfg.rock_region_m
    placed: list[tuple[float, float, float]] = []
    attempts = 0
    while len(placed) < cfg.n_rocks:
        attempts += 1
        if attempts > 1000 * (cfg.n_rocks + 1):
            msg = (
                f"could not place {cfg.n_rocks} rocks in rock_region_m={cfg.rock_region_m!r} "
                f"away from keep_clear={cfg.keep_clear!r}; placed {len(placed)}."
            )
            raise ValueError(msg)
        cx, cy = rng.uniform(x0, x1), rng.uniform(y0, y1)
        radius = rng.uniform(*cfg.rock_radius_m)
        height = rng.uniform(*cfg.rock_height_m)
        aspect = rng.uniform(0.6, 1.0)
        yaw = rng.uniform(0.0, math.pi)
        discs = [*cfg.keep_clear, *placed]
        if any(math.hypot(cx - dx, cy - dy) < radius + dr for dx, dy, dr in discs):
            continue
        placed.append((cx, cy, radius))
        i0 = max(int(np.searchsorted(axis, cx - radius)) - 1, 0)
        i1 = int(np.searchsorted(axis, cx + radius)) + 1
        j0 = max(int(np.searchsorted(axis, cy - radius)) - 1, 0)
        j1 = int(np.searchsorted(axis, cy + radius)) + 1
        xs, ys = np.meshgrid(axis[i0:i1], axis[j0:j1])
        c, s = math.cos(yaw), math.sin(yaw)
        u = ((xs - cx) * c + (ys - cy) * s) / radius
        v = (-(xs - cx) * s + (ys - cy) * c) / (radius * aspect)
        s2 = np.minimum(u * u + v * v, 1.0)
        z[j0:j1, i0:i1] += height * (1.0 - s2) ** 2


def make_terrain(
    config: TerrainConfig | None = None,
    *,
    seed: int | np.random.Generator | None = 0,
    sensor_height_m: float = 1.0,
) -> HeightField:
    """Generate the terrain of ``config`` for ``seed``.

    Parameters
    ----------
    config : TerrainConfig, optional
        Defaults to ``TerrainConfig()``.
    seed : int, numpy.random.Generator or None
        Source of randomness; the same integer seed gives the same field.
    sensor_height_m : float
        The field is shifted so that the ground under the sensor (XY = 0) is at
        ``z = -sensor_height_m`` exactly.

    Returns
    -------
    HeightField
        ``(n, n)`` nodes with ``n = 2 half_extent_m / cell_m + 1``.
    """
    if config is not None and not isinstance(config, TerrainConfig):
        msg = f"config must be a TerrainConfig or None, got {type(config).__name__}."
        raise TypeError(msg)
    cfg = config if config is not None else TerrainConfig()
    _POSITIVE.check("sensor_height_m", sensor_height_m)
    rng = np.random.default_rng(Seed().check("seed", seed))
    relief_rng, rough_rng, rock_rng = rng.spawn(3)
    half = round(cfg.half_extent_m / cfg.cell_m)
    axis = cfg.cell_m * np.arange(-half, half + 1, dtype=np.float64)
    z = _relief(cfg, axis, relief_rng)
    z += _roughness(cfg, axis.size, rough_rng)
    z += cfg.slope_x * axis[None, :] + cfg.slope_y * axis[:, None]
    _rocks(cfg, axis, z, rock_rng)
    z -= z[half, half]
    z -= sensor_height_m
    z32: NDArray[np.float32] = z.astype(np.float32)
    return HeightField(x0_m=float(axis[0]), y0_m=float(axis[0]), cell_m=cfg.cell_m, z_m=z32)
