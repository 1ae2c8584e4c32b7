"""First hit of rays on a bilinear height field: conservative marching, then bisection.

Let ``f(t) = z(t) - h(x(t), y(t))`` be the height of the ray point above the terrain. Each step is
the largest of three *safe* steps, each of which provably cannot jump over a crossing:

* Lipschitz step ``f / (max(-dz, 0) + L |d_xy|)``, where ``L`` bounds the terrain gradient in the
  3 x 3 fine tiles (0.5 m) around the current point (exact bound for bilinear cells: the larger
  edge difference per axis), with the horizontal move capped at one fine tile;
* max-height steps on fine (0.5 m) and coarse (4 m) tiles: while the ray stays above the highest
  node of the 3 x 3 tiles around it, it cannot meet the terrain (move capped at one tile);

and never less than ``min_step_m`` (1 mm along the ray). A crossing can therefore be missed only
if the ray enters *and* leaves the terrain within one floored 1 mm step: since ``f`` changes at
most ``K = |dz| + L |d_xy| <= 1 + L`` per metre, such a missed penetration is at most
``K * 0.5 mm`` deep (about 1 mm at worst for the default terrain, whose steepest slope is about
1.1, on rocks; a few tenths of a millimetre on ordinary ground). Grazing a bump by
1 mm or 0.3 mm is detected (tested). The bracket around the first sign change (at most one floored
step long) is refined by bisection to ``tol_m`` (0.1 mm) and a final secant step, so returned
ranges are accurate to well below 1 mm (tested against dense sampling).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.simulate.heightfield import HeightField, bilinear

__all__ = ["TerrainTracer", "build_tracer", "trace_terrain"]

_F = NDArray[np.float64]


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class TerrainTracer:
    """A height field with the tile bounds the marching needs (build with :func:`build_tracer`).

    ``fine_hmax_m``, ``fine_lip`` and ``coarse_hmax_m`` are per-tile maxima already dilated over the
    3 x 3 neighbourhood of each tile.
    """

    field: HeightField
    fine_cells: int
    coarse_cells: int
    fine_hmax_m: _F
    fine_lip: _F
    coarse_hmax_m: _F
    z_min_m: float
    z_max_m: float
    min_step_m: float
    tol_m: float


def _tile_max(cells: _F, k: int) -> _F:
    """Max over k x k blocks of a (ny-1, nx-1) cell array, dilated over 3 x 3 blocks."""
    from scipy.ndimage import maximum_filter

    ny, nx = cells.shape
    ty, tx = -(-ny // k), -(-nx // k)
    padded = np.pad(cells, ((0, ty * k - ny), (0, tx * k - nx)), mode="edge")
    blocks = padded.reshape(ty, k, tx, k).max(axis=(1, 3))
    out: _F = maximum_filter(blocks, size=3, mode="nearest")
    return out


def build_tracer(
    field: HeightField,
    *,
    fine_tile_m: float = 0.5,
    coarse_tile_m: float = 4.0,
    min_step_m: float = 0.001,
    tol_m: float = 1e-4,
) -> TerrainTracer:
    """Precompute the tile bounds of ``field`` (cheap: a few passes over the grid)."""
    z = field.z64
    c = field.cell_m
    ex = np.abs(np.diff(z, axis=1))  # (ny, nx-1)
    ey = np.abs(np.diff(z, axis=0))  # (ny-1, nx)
    lip = np.hypot(np.maximum(ex[:-1], ex[1:]), np.maximum(ey[:, :-1], ey[:, 1:])) / c
    hmax = np.maximum(np.maximum(z[:-1, :-1], z[:-1, 1:]), np.maximum(z[1:, :-1], z[1:, 1:]))
    kf = max(1, round(fine_tile_m / c))
    kc = max(kf, round(coarse_tile_m / c))
    return TerrainTracer(
        field=field,
        fine_cells=kf,
        coarse_cells=kc,
        fine_hmax_m=_tile_max(hmax, kf),
        fine_lip=_tile_max(lip, kf) * (1.0 + 1e-9) + 1e-12,
        coarse_hmax_m=_tile_max(hmax, kc),
        z_min_m=float(z.min()),
        z_max_m=float(z.max()),
        min_step_m=min_step_m,
        tol_m=tol_m,
    )


def _box_interval(tr: TerrainTracer, o: _F, d: _F, t_max: _F) -> tuple[_F, _F]:
    """Ray parameters where each ray is inside the field's bounding box, clipped to [0, t_max]."""
    x0, x1, y0, y1 = tr.field.bounds_m
    # The z slab is padded: for a flat field z_min = z_max and the entry point would be the hit.
    lo = np.array([x0, y0, tr.z_min_m - 0.01])
    hi = np.array([x1, y1, tr.z_max_m + 0.01])
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        ta = (lo - o) * inv
        tb = (hi - o) * inv
    t0 = np.minimum(ta, tb)
    t1 = np.maximum(ta, tb)
    # A zero direction component: inside the slab -> unbounded, outside -> empty.
    inside = (o >= lo) & (o <= hi)
    zero = d == 0
    t0 = np.where(zero, np.where(inside, -np.inf, np.inf), t0)
    t1 = np.where(zero, np.where(inside, np.inf, -np.inf), t1)
    return np.maximum(t0.max(axis=1), 0.0), np.minimum(t1.min(axis=1), t_max)


def _height_above(tr: TerrainTracer, o: _F, d: _F, t: _F) -> tuple[_F, _F, _F, _F]:
    """``f(t)`` plus the ray point's grid coordinates and z."""
    fld = tr.field
    gx = (o[0] + t * d[:, 0] - fld.x0_m) / fld.cell_m
    gy = (o[1] + t * d[:, 1] - fld.y0_m) / fld.cell_m
    pz = o[2] + t * d[:, 2]
    return pz - bilinear(fld.z64, gx, gy), gx, gy, pz


def trace_terrain(tr: TerrainTracer, o: _F, d: _F, t_max: _F) -> _F:
    """First terrain hit of rays ``o + t d`` with ``0 <= t <= t_max``.

    Parameters
    ----------
    tr : TerrainTracer
    o : (3,) float
        Common origin (must be above the terrain).
    d : (n, 3) float
        Unit directions.
    t_max : (n,) float
        Largest ray parameter of interest per ray.

    Returns
    -------
    (n,) float64
        Ray parameter of the first hit, ``inf`` where there is none before ``t_max``.
    """
    n = d.shape[0]
    out = np.full(n, np.inf)
    t_in, t_out = _box_interval(tr, o, d, t_max)
    idx = np.flatnonzero(t_in <= t_out)
    t, t_end, dd = t_in[idx], t_out[idx], d[idx]
    t_prev = t.copy()
    ny_t, nx_t = tr.fine_hmax_m.shape
    nyc, nxc = tr.coarse_hmax_m.shape
    tile_f = tr.fine_cells * tr.field.cell_m
    tile_c = tr.coarse_cells * tr.field.cell_m
    hit_idx: list[NDArray[np.intp]] = []
    hit_a: list[_F] = []
    hit_b: list[_F] = []
    hit_dirs: list[_F] = []
    max_iter = math.ceil(float(np.max(t_max, initial=0.0)) / tr.min_step_m) + 16
    for _ in range(max_iter):
        if idx.size == 0:
            break
        f, gx, gy, pz = _height_above(tr, o, dd, t)
        hit = f <= 0.0
        if np.any(hit):
            hit_idx.append(idx[hit])
            hit_a.append(t_prev[hit])
            hit_b.append(t[hit])
            hit_dirs.append(dd[hit])
        keep = ~hit & (t < t_end)
        idx, t, t_end, dd, f, gx, gy, pz = (
            idx[keep],
            t[keep],
            t_end[keep],
            dd[keep],
            f[keep],
            gx[keep],
            gy[keep],
            pz[keep],
        )
        ci = np.clip(gx.astype(np.intp), 0, tr.field.shape[1] - 2)
        cj = np.clip(gy.astype(np.intp), 0, tr.field.shape[0] - 2)
        fi, fj = (
            np.minimum(ci // tr.fine_cells, nx_t - 1),
            np.minimum(cj // tr.fine_cells, ny_t - 1),
        )
        ki = np.minimum(ci // tr.coarse_cells, nxc - 1)
        kj = np.minimum(cj // tr.coarse_cells, nyc - 1)
        down = np.maximum(-dd[:, 2], 0.0)
        dxy = np.hypot(dd[:, 0], dd[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            cap_f = tile_f / dxy
            cap_c = tile_c / dxy
            step = np.minimum(f / (down + tr.fine_lip[fj, fi] * dxy), cap_f)
            above_f = pz - tr.fine_hmax_m[fj, fi]
            step = np.maximum(step, np.where(above_f > 0, np.minimum(above_f / down, cap_f), 0.0))
            above_c = pz - tr.coarse_hmax_m[kj, ki]
            step = np.maximum(step, np.where(above_c > 0, np.minimum(above_c / down, cap_c), 0.0))
        step = np.maximum(step, tr.min_step_m)
        t_prev = t
        t = np.minimum(t + step, t_end)
    else:  # pragma: no cover - guaranteed by the minimum step
        msg = "terrain marching did not terminate"
        raise RuntimeError(msg)
    if hit_idx:
        idx = np.concatenate(hit_idx)
        out[idx] = _refine(
            tr, o, np.concatenate(hit_dirs), np.concatenate(hit_a), np.concatenate(hit_b)
        )
    return out


def _refine(tr: TerrainTracer, o: _F, d: _F, a: _F, b: _F) -> _F:
    """Bisection of brackets ``f(a) > 0 >= f(b)`` to ``tol_m``, then one secant step."""
    fa = _height_above(tr, o, d, a)[0]
    fb = _height_above(tr, o, d, b)[0]
    width = float(np.max(b - a, initial=0.0))
    n_iter = max(0, math.ceil(math.log2(width / tr.tol_m))) if width > tr.tol_m else 0
    for _ in range(n_iter):
        m = 0.5 * (a + b)
        fm = _height_above(tr, o, d, m)[0]
        pos = fm > 0.0
        a, fa = np.where(pos, m, a), np.where(pos, fm, fa)
        b, fb = np.where(pos, b, m), np.where(pos, fb, fm)
    denom = fa - fb
    with np.errstate(divide="ignore", invalid="ignore"):
        sec = a + fa * (b - a) / denom
    out: _F = np.where((denom > 0) & (sec >= a) & (sec <= b), sec, b)
    return out
