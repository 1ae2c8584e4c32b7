"""``map.png``: the fuzzy surface (paper Fig. 5) beside the reliability mask and the masked map
(Fig. 7). Needs matplotlib (``pip install fuzzyterrain[plot]``), imported lazily."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from fuzzyterrain._files import atomic_file
from fuzzyterrain.errors import FuzzyTerrainError
from fuzzyterrain.export.grid import MapGrid

__all__ = ["plot_available", "plot_map"]


def plot_available() -> bool:
    """Whether matplotlib can be imported."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def plot_map(path: str | os.PathLike[str], grid: MapGrid, *, title: str = "") -> Path:
    """Render the three panels of a sampled map to a PNG file.

    Parameters
    ----------
    path : path-like
        Output ``.png``.
    grid : MapGrid
        The sampled map (see :func:`fuzzyterrain.export.grid.sample_grid`).
    title : str
        Figure title.
    """
    try:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError as exc:
        msg = "plotting needs matplotlib: pip install 'fuzzyterrain[plot]'."
        raise FuzzyTerrainError(msg) from exc
    X, Y = np.meshgrid(grid.x_m, grid.y_m, indexing="ij")
    stride = max(1, round(0.25 / grid.step_m))  # ~0.25 m mesh for the 3D view
    fig = plt.figure(figsize=(16, 5), dpi=100)
    try:
        ax = fig.add_subplot(1, 3, 1, projection="3d")
        z = grid.elevation_m
        ax.plot_surface(
            X[::stride, ::stride],
            Y[::stride, ::stride],
            z[::stride, ::stride],
            cmap="terrain",
            linewidth=0,
            antialiased=False,
            rcount=200,
            ccount=200,
        )
        ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title="fuzzy elevation H(x, y)")
        extent = (grid.x_m[0], grid.x_m[-1], grid.y_m[0], grid.y_m[-1])
        ax2 = fig.add_subplot(1, 3, 2)
        im = ax2.imshow(
            grid.reliability.T,
            origin="lower",
            extent=extent,
            vmin=0,
            vmax=1,
            cmap="gray",
            aspect="equal",
        )
        fig.colorbar(im, ax=ax2, shrink=0.8, label="v")
        ax2.set(xlabel="x (m)", ylabel="y (m)", title="reliability mask V(x, y)")
        ax3 = fig.add_subplot(1, 3, 3)
        im3 = ax3.imshow(
            grid.masked_elevation_m.T, origin="lower", extent=extent, cmap="terrain", aspect="equal"
        )
        fig.colorbar(im3, ax=ax3, shrink=0.8, label="z (m)")
        ax3.set(xlabel="x (m)", ylabel="y (m)", title="masked elevation (V ≥ v_min)")
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        p = Path(path)
        with atomic_file(p) as tmp:
            fig.savefig(tmp, format="png")
    finally:
        plt.close(fig)
    return p
