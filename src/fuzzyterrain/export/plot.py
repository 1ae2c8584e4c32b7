"""``map.png``: the fuzzy surface (paper Fig. 5) beside the reliability mask and the masked map
(Fig. 7). Needs matplotlib (``pip install fuzzyterrain[plot]``), imported lazily.

Georeferenced maps (UTM, state plane: coordinates of hundreds of kilometres) are drawn relative
to a round reference so that tick labels stay short; the axis labels name it
(``x − 515,300 (m)``). See :func:`axis_reference_m`.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import real
from fuzzyterrain._files import atomic_file
from fuzzyterrain._limits import MAX_COORDINATE_M
from fuzzyterrain.errors import FuzzyTerrainError
from fuzzyterrain.export._common import check_path
from fuzzyterrain.export.grid import MapGrid, check_grid

if TYPE_CHECKING:
    from matplotlib.axis import Axis
    from matplotlib.backend_bases import RendererBase
    from matplotlib.figure import Figure
    from matplotlib.text import Text
    from matplotlib.transforms import Bbox
    from mpl_toolkits.mplot3d import Axes3D

__all__ = [
    "LOCAL_LIMIT_M",
    "axis_label",
    "axis_reference_m",
    "map_figure",
    "plain_text",
    "plot_available",
    "plot_map",
]

LOCAL_LIMIT_M = 1e4
"""Axes whose coordinates all lie within ± this many metres are drawn as they are; farther ones
relative to :func:`axis_reference_m`."""
_MIN_UNIT_M = 100.0  # the reference is a multiple of at least 100 m
_LABELPAD_STEP_PT = 3.0  # how far a 3D axis label moves out per try
_LABELPAD_TRIES = 8
_LABEL_GAP_PX = 3.0  # least gap between a 3D axis label and its tick labels


def plot_available() -> bool:
    """Whether matplotlib can be imported."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def axis_reference_m(lo_m: float, hi_m: float) -> float:
    """The round value an axis spanning ``[lo_m, hi_m]`` is drawn relative to.

    0 when both ends are within ± :data:`LOCAL_LIMIT_M`; otherwise ``lo_m`` rounded down to a
    multiple of ``u = 10 ** max(2, floor(log10(hi_m - lo_m)))`` metres, so that the drawn values
    stay below ``u`` plus the span: short numbers (e.g. 515,372–515,400 m is drawn as 72–100 m
    relative to 515,300 m).

    Raises
    ------
    TypeError, ValueError
        If the ends are not numbers within ``±MAX_COORDINATE_M`` with ``lo_m <= hi_m``.
    """
    lo, hi = (
        real("lo_m", lo_m, lo=-MAX_COORDINATE_M, hi=MAX_COORDINATE_M),
        real("hi_m", hi_m, lo=-MAX_COORDINATE_M, hi=MAX_COORDINATE_M),
    )
    if not lo <= hi:
        msg = f"the axis ends must have lo_m <= hi_m, got {lo_m!r}, {hi_m!r}."
        raise ValueError(msg)
    if max(abs(lo), abs(hi)) < LOCAL_LIMIT_M:
        return 0.0
    span = hi - lo
    unit = max(_MIN_UNIT_M, 10.0 ** math.floor(math.log10(span))) if span > 0 else _MIN_UNIT_M
    return math.floor(lo / unit) * unit


def axis_label(name: str, reference_m: float) -> str:
    """An axis label: ``"x (m)"``, or ``"x − 515,300 (m)"`` for an axis drawn relative to a
    reference (``"x + 515,300 (m)"`` for a negative one)."""
    if reference_m == 0:
        return f"{name} (m)"
    sign = "−" if reference_m > 0 else "+"
    return f"{name} {sign} {abs(reference_m):,.0f} (m)"


def _drawn_tick_labels(axis: Axis) -> list[Text]:
    """The tick labels ``axis`` shows, where it last placed them (``get_ticklabels`` would move
    those of a 3D axis back to data coordinates)."""
    lo, hi = sorted(axis.get_view_interval())
    tol = 1e-9 * max(hi - lo, 1.0)
    ticks = axis.majorTicks[: len(axis.get_majorticklocs())]
    return [
        t.label1
        for t in ticks
        if lo - tol <= t.get_loc() <= hi + tol and t.label1.get_visible() and t.label1.get_text()
    ]


def _corners(box: Bbox) -> NDArray[np.float64]:
    """The corners ``(5, 2)`` (closed) of a box."""
    return np.array(
        [[box.x0, box.y0], [box.x1, box.y0], [box.x1, box.y1], [box.x0, box.y1], [box.x0, box.y0]]
    )


def _label_corners(fig: Figure, text: Text, renderer: RendererBase) -> NDArray[np.float64]:
    """The display corners ``(5, 2)`` (closed) of a text centred on its position (a 3D axis
    label), rotation included (its window extent is the axis-aligned box around them)."""
    from matplotlib.text import Text as _Text

    flat = _Text(0.0, 0.0, text.get_text(), fontproperties=text.get_fontproperties())
    flat.set_figure(fig)
    w, h = flat.get_window_extent(renderer).size
    centre = np.asarray(text.get_window_extent(renderer).get_points()).mean(axis=0)
    a = np.deg2rad(text.get_rotation())
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    half = np.array([[-w, -h], [w, -h], [w, h], [-w, h], [-w, -h]]) / 2.0
    return np.asarray(centre + half @ rot.T, dtype=np.float64)


def _clear_3d_labels(fig: Figure, ax: Axes3D) -> None:
    """Move each 3D axis label out (by at most ``_LABELPAD_TRIES`` steps) until it overlaps none
    of its axis' tick labels: mplot3d places it a fixed distance from the axis, whatever the tick
    labels' width."""
    from matplotlib.path import Path as MplPath

    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        for _ in range(_LABELPAD_TRIES):
            axis.get_tightbbox(renderer)  # places the label and tick labels of a 3D axis
            label = MplPath(_label_corners(fig, axis.label, renderer), closed=True)
            ticks = [
                MplPath(_corners(t.get_window_extent(renderer).padded(_LABEL_GAP_PX)), closed=True)
                for t in _drawn_tick_labels(axis)
            ]
            if not any(label.intersects_path(t, filled=True) for t in ticks):
                break
            axis.labelpad += _LABELPAD_STEP_PT


def plain_text(text: str) -> str:
    """``text`` (a file or scene name) for matplotlib, drawn as typed: ``$`` escaped (no
    mathtext: ``a$\\foo$b`` failed to draw) and undecodable bytes of a file name shown as
    ``\\udcXX`` (a TypeError in matplotlib otherwise)."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8").replace("$", r"\$")


def map_figure(grid: MapGrid, *, title: str = "") -> Figure:
    """The three panels of a sampled map as a matplotlib figure (what :func:`plot_map` saves).

    x and y are drawn relative to :func:`axis_reference_m` of each axis (named in the axis
    labels); no axis uses an offset text (``+4.9183e6``). The caller closes the figure
    (``matplotlib.pyplot.close(fig)``).

    Parameters
    ----------
    grid : MapGrid
        The sampled map (see :func:`fuzzyterrain.export.grid.sample_grid`).
    title : str
        Figure title.

    Raises
    ------
    FuzzyTerrainError
        If matplotlib is not installed.
    TypeError
        If ``grid`` is not a :class:`MapGrid` or ``title`` not a str.
    ValueError
        If the arrays of ``grid`` do not fit together (see
        :func:`fuzzyterrain.export.grid.check_grid`).
    """
    check_grid(grid)
    if not isinstance(title, str):
        msg = f"title must be a str, got {type(title).__name__}."
        raise TypeError(msg)
    try:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError as exc:
        msg = "plotting needs matplotlib: pip install 'fuzzyterrain[plot]'."
        raise FuzzyTerrainError(msg) from exc
    x_ref, y_ref = (axis_reference_m(a[0], a[-1]) for a in (grid.x_m, grid.y_m))
    xs, ys = grid.x_m - x_ref, grid.y_m - y_ref
    xlabel, ylabel = axis_label("x", x_ref), axis_label("y", y_ref)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    stride = max(1, round(0.25 / grid.step_m))  # ~0.25 m mesh for the 3D view
    with matplotlib.rc_context({"axes.formatter.useoffset": False}):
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
            ax.set(xlabel=xlabel, ylabel=ylabel, zlabel="z (m)", title="fuzzy elevation H(x, y)")
            extent = (xs[0], xs[-1], ys[0], ys[-1])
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
            ax2.set(xlabel=xlabel, ylabel=ylabel, title="reliability mask V(x, y)")
            ax3 = fig.add_subplot(1, 3, 3)
            masked = grid.masked_elevation_m.T
            im3 = ax3.imshow(masked, origin="lower", extent=extent, cmap="terrain", aspect="equal")
            fig.colorbar(im3, ax=ax3, shrink=0.8, label="z (m)")
            ax3.set(xlabel=xlabel, ylabel=ylabel, title="masked elevation (V ≥ v_min)")
            if title:
                fig.suptitle(plain_text(title))
            fig.tight_layout()  # (which leaves 3D axis labels out of account)
            _clear_3d_labels(fig, ax)
        except BaseException:
            plt.close(fig)
            raise
    return fig


def plot_map(path: str | os.PathLike[str], grid: MapGrid, *, title: str = "") -> Path:
    """Render the three panels of a sampled map (:func:`map_figure`) to a PNG file, atomically.

    Parameters
    ----------
    path : path-like
        Output ``.png``.
    grid : MapGrid
        The sampled map (see :func:`fuzzyterrain.export.grid.sample_grid`).
    title : str
        Figure title.

    Raises
    ------
    TypeError
        If ``path`` is not a path; otherwise as :func:`map_figure`.
    ValueError
        If ``path`` does not end in ``.png``; otherwise as :func:`map_figure`.
    FileNotFoundError
        If its folder does not exist.
    FuzzyTerrainError
        As :func:`map_figure`.
    """
    p = check_path(path, (".png",), "plot")
    fig = map_figure(grid, title=title)
    import matplotlib.pyplot as plt

    try:
        with atomic_file(p) as tmp:
            # the frame actually used, as map.json writes it, in the PNG's Description text
            frame = json.dumps(grid.frame.as_json(), allow_nan=False)
            fig.savefig(tmp, format="png", metadata={"Description": frame})
    finally:
        plt.close(fig)
    return p
