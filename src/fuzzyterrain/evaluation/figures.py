"""The paper's Figs. 4–7 from :class:`~fuzzyterrain.evaluation.results.FigureData` (lazy mpl).

* Fig. 4 ``fig4_training_points.png``: raw scan points (top) and the p = 0.5 training points.
* Fig. 5 ``fig5_fuzzy_surfaces.png``: fuzzy surfaces 7 × 4, p = 0.1 (top) and 15 × 8, p = 0.5.
* Fig. 6 ``fig6_qslim.png``: QSlim meshes with 100 (top) and 1000 faces.
* Fig. 7 ``fig7_reliability.png``: reliability mask of 15 × 8, p = 0.5 (top) and the elevation
  where ``V ≥ v_min`` (bottom).
* ``anfis_learning_curve.png`` (not in the paper): training and validation RMSE and step size
  per epoch of [23]'s hybrid learning in every scene.

Point clouds are thinned by a fixed stride for drawing (deterministic; stated in the title).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._files import atomic_file
from fuzzyterrain.errors import FuzzyTerrainError
from fuzzyterrain.evaluation.results import ExperimentResults, FigureData
from fuzzyterrain.export.plot import plain_text

__all__ = [
    "FIGURE_FILES",
    "LEARNING_CURVE_FILE",
    "plot_anfis_learning_curves",
    "plot_fig4_training_points",
    "plot_fig5_fuzzy_surfaces",
    "plot_fig6_qslim",
    "plot_fig7_reliability",
    "write_figures",
]

FIGURE_FILES = (
    "fig4_training_points.png",
    "fig5_fuzzy_surfaces.png",
    "fig6_qslim.png",
    "fig7_reliability.png",
)
"""File names written by :func:`write_figures` (Fig. 6 only with QSlim meshes)."""
LEARNING_CURVE_FILE = "anfis_learning_curve.png"
"""File name of :func:`plot_anfis_learning_curves` in the reproduction's output."""

_MAX_DRAWN_POINTS = 40_000
_SURFACE_STEP_M = 0.2
_VIEW = {"elev": 35.0, "azim": -115.0}


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError as exc:
        msg = "the figures need matplotlib: pip install 'fuzzyterrain[plot]'."
        raise FuzzyTerrainError(msg) from exc
    return plt


def _figure(plt: Any, title: str) -> tuple[Any, list[Any]]:
    fig = plt.figure(figsize=(9, 10), dpi=100)
    axes = [fig.add_subplot(2, 1, i, projection="3d") for i in (1, 2)]
    fig.suptitle(plain_text(title))
    return fig, axes


def _save(plt: Any, fig: Any, path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    try:
        fig.tight_layout()
        with atomic_file(p) as tmp:
            fig.savefig(tmp, format="png")
    finally:
        plt.close(fig)
    return p


def _label(ax: Any, title: str) -> None:
    ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title=plain_text(title))
    ax.view_init(**_VIEW)


def _scatter(ax: Any, pts: NDArray[np.float64], title: str) -> None:
    stride = max(1, math.ceil(pts.shape[0] / _MAX_DRAWN_POINTS))
    shown = pts[::stride]
    ax.scatter(shown[:, 0], shown[:, 1], shown[:, 2], c=shown[:, 2], cmap="terrain", s=0.3)
    thin = "" if stride == 1 else f", every {stride}th drawn"
    _label(ax, f"{title}: {pts.shape[0]} points{thin}")


def _grid(bounds: tuple[float, float, float, float]) -> tuple[NDArray[np.float64], ...]:
    x0, x1, y0, y1 = bounds
    xs = np.linspace(x0, x1, round((x1 - x0) / _SURFACE_STEP_M) + 1)
    ys = np.linspace(y0, y1, round((y1 - y0) / _SURFACE_STEP_M) + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return X, Y


def plot_fig4_training_points(path: str | os.PathLike[str], data: FigureData) -> Path:
    """Fig. 4: raw scan points (top) and the spherical p = 0.5 training points (bottom)."""
    plt = _pyplot()
    fig, (top, bottom) = _figure(plt, f"Fig. 4 — training points, {data.scene}")
    _scatter(top, data.raw_points_m, "raw scan points")
    _scatter(bottom, data.training_points_m, "spherical sub-sampling p = 0.5")
    return _save(plt, fig, path)


def plot_fig5_fuzzy_surfaces(path: str | os.PathLike[str], data: FigureData) -> Path:
    """Fig. 5: the fuzzy surfaces 7 × 4, p = 0.1 (top) and 15 × 8, p = 0.5 (bottom)."""
    plt = _pyplot()
    fig, axes = _figure(plt, f"Fig. 5 — fuzzy elevation maps, {data.scene}")
    for ax, key, title in zip(
        axes,
        ("7x4 p=0.1", "15x8 p=0.5"),
        ("7 × 4 rules, p = 0.1", "15 × 8 rules, p = 0.5"),
        strict=True,
    ):
        m = data.maps[key]
        X, Y = _grid(m.partition.bounds_m)
        ax.plot_surface(X, Y, m.elevation(X, Y), cmap="terrain", linewidth=0, antialiased=False)
        _label(ax, title)
    return _save(plt, fig, path)


def plot_fig6_qslim(path: str | os.PathLike[str], data: FigureData) -> Path:
    """Fig. 6: QSlim meshes, the fewest faces on top.

    Raises
    ------
    ValueError
        If ``data`` holds no mesh.
    """
    if not data.meshes:
        msg = "Fig. 6 needs QSlim meshes (pymeshlab); data.meshes is empty."
        raise ValueError(msg)
    plt = _pyplot()
    fig, axes = _figure(plt, f"Fig. 6 — QSlim maps, {data.scene}")
    for ax, n in zip(axes, sorted(data.meshes)[:2], strict=False):
        mesh = data.meshes[n]
        v = mesh.vertices_m
        ax.plot_trisurf(
            v[:, 0],
            v[:, 1],
            v[:, 2],
            triangles=mesh.faces,
            cmap="terrain",
            linewidth=0.2,
            edgecolor="k",
        )
        _label(
            ax,
            f"{mesh.n_faces} faces ({n} requested), {mesh.n_parameters} parameters, "
            f"quadric z scale {mesh.quadric_z_scale:g}",
        )
    return _save(plt, fig, path)


def plot_fig7_reliability(path: str | os.PathLike[str], data: FigureData) -> Path:
    """Fig. 7: reliability mask of 15 × 8, p = 0.5 (top) and the masked elevation map (bottom)."""
    plt = _pyplot()
    m = data.maps["15x8 p=0.5"]
    fig, (top, bottom) = _figure(plt, f"Fig. 7 — reliability, {data.scene}, p = 0.5")
    X, Y = _grid(m.partition.bounds_m)
    z, v = m.elevation_and_reliability(X, Y)
    top.plot_surface(X, Y, v, cmap="viridis", vmin=0.0, vmax=1.0, linewidth=0, antialiased=False)
    _label(top, f"fuzzy reliability mask V (cell {m.cell_m:g} m)")
    top.set_zlabel("v")
    masked = np.ma.masked_where(~(v >= m.v_min), z)
    bottom.plot_surface(X, Y, masked, cmap="terrain", linewidth=0, antialiased=False)
    _label(bottom, f"15 × 8 elevation where V ≥ {m.v_min:g}")
    return _save(plt, fig, path)


def plot_anfis_learning_curves(path: str | os.PathLike[str], results: ExperimentResults) -> Path:
    """Training and validation RMSE (top, dashed) and step size (bottom) per epoch of [23] rows.

    Raises
    ------
    ValueError
        If no [23] row has a learning curve.
    """
    rows = [
        (s.name, m) for s in results.scenes for m in s.models if m.ok and m.learning_curve_rmse_m
    ]
    if not rows:
        msg = "the learning-curve figure needs [23] rows with a learning curve; none has one."
        raise ValueError(msg)
    plt = _pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 8), dpi=100, sharex=True)
    for scene, m in rows:
        epochs = np.arange(1, len(m.learning_curve_rmse_m) + 1)
        (line,) = top.plot(epochs, m.learning_curve_rmse_m, label=plain_text(f"{scene} training"))
        if m.learning_curve_validation_rmse_m:
            top.plot(
                epochs,
                m.learning_curve_validation_rmse_m,
                "--",
                color=line.get_color(),
                label=plain_text(f"{scene} validation"),
            )
        bottom.plot(epochs, m.learning_curve_step, color=line.get_color())
    top.set(yscale="log", ylabel="RMSE (m)", title="[23] hybrid learning, per epoch")
    top.legend()
    bottom.set(yscale="log", xlabel="epoch", ylabel="step size")
    return _save(plt, fig, path)


def write_figures(out_dir: str | os.PathLike[str], data: FigureData) -> list[Path]:
    """Write Figs. 4–7 into ``out_dir`` (Fig. 6 only if ``data`` holds meshes).

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out_dir)
    written = [
        plot_fig4_training_points(out / FIGURE_FILES[0], data),
        plot_fig5_fuzzy_surfaces(out / FIGURE_FILES[1], data),
    ]
    if data.meshes:
        written.append(plot_fig6_qslim(out / FIGURE_FILES[2], data))
    written.append(plot_fig7_reliability(out / FIGURE_FILES[3], data))
    return written
