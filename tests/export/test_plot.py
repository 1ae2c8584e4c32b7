from __future__ import annotations

import itertools
import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fuzzyterrain.export.grid import MapGrid
from fuzzyterrain.export.plot import axis_label, axis_reference_m, map_figure, plot_map

pytest.importorskip("matplotlib")

import matplotlib.pyplot as plt
from matplotlib.path import Path as MplPath
from matplotlib.text import Text
from matplotlib.transforms import Bbox

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

# lower corner x, y (m), elevations z0 .. z0 + dz (m), nodes along x and y, step (m)
UTM = (515_372.0, 4_918_345.0, 2323.0, 2.5, 57, 71, 0.5)  # lone-star.laz: 28 m x 35 m, UTM
STATE_PLANE = (193_870.0, 258_760.0, 105.0, 25.0, 67, 31, 5.0)  # autzen_trim.laz: 330 x 150 m
LOCAL = (-5.0, -5.0, -1.0, 2.0, 101, 101, 0.1)  # a scanner-centred map
FLAT = (515_372.0, 4_918_345.0, 2323.0, 0.01, 57, 71, 0.5)  # 1 cm of relief at 2323 m
CASES = {"utm": UTM, "state_plane": STATE_PLANE, "local": LOCAL, "flat": FLAT}


def _grid(x0: float, y0: float, z0: float, dz: float, n_x: int, n_y: int, step: float) -> MapGrid:
    xs, ys = x0 + np.arange(n_x) * step, y0 + np.arange(n_y) * step
    u, v = np.meshgrid(np.linspace(0, 1, n_x), np.linspace(0, 1, n_y), indexing="ij")
    z = z0 + dz * u * v
    reliability = np.clip(1.0 - np.hypot(u - 0.5, v - 0.5) * 1.5, 0.0, 1.0)
    masked = np.where(reliability >= 0.5, z, np.nan)
    return MapGrid(xs, ys, z, reliability, masked, step)


@pytest.fixture(params=list(CASES))
def drawn(request: pytest.FixtureRequest) -> Iterator[tuple[str, Any]]:
    fig = map_figure(_grid(*CASES[request.param]), title="/data/scan.laz")
    fig.canvas.draw()  # the real rendering places every label (3D ones only then)
    yield request.param, fig
    plt.close(fig)


def _axes_of(ax: Any) -> list[Any]:
    return [ax.xaxis, ax.yaxis, *([ax.zaxis] if hasattr(ax, "zaxis") else [])]


def _shown_tick_labels(axis: Any) -> list[Text]:
    """Tick labels inside the view, where the last draw put them (``get_ticklabels`` would move a
    3D axis' labels back to data coordinates)."""
    lo, hi = sorted(axis.get_view_interval())
    ticks = axis.majorTicks[: len(axis.get_majorticklocs())]
    tol = 1e-9 * (hi - lo)
    return [
        t.label1
        for t in ticks
        if lo - tol <= t.get_loc() <= hi + tol and t.label1.get_visible() and t.label1.get_text()
    ]


def _box(box: Bbox) -> MplPath:
    return MplPath(
        [[box.x0, box.y0], [box.x1, box.y0], [box.x1, box.y1], [box.x0, box.y1], [box.x0, box.y0]],
        closed=True,
    )


def _rotated(fig: Any, text: Text, renderer: Any) -> MplPath:
    """The rotated rectangle of a centred text (a 3D axis label), not its axis-aligned box."""
    assert (text.get_ha(), text.get_va()) == ("center", "center")
    flat = Text(0, 0, text.get_text(), fontproperties=text.get_fontproperties())
    flat.set_figure(fig)
    w, h = flat.get_window_extent(renderer).size
    c = text.get_window_extent(renderer).get_points().mean(axis=0)
    a = math.radians(text.get_rotation())
    ux, uy = (
        np.array([math.cos(a), math.sin(a)]) * w / 2,
        np.array([-math.sin(a), math.cos(a)]) * h / 2,
    )
    return MplPath([c - ux - uy, c + ux - uy, c + ux + uy, c - ux + uy, c - ux - uy], closed=True)


def test_map_figure__no_offset_text_and_short_tick_labels(drawn: tuple[str, Any]) -> None:
    _, fig = drawn
    for ax in fig.axes:  # the 3D view, both images and both colour bars
        for axis in _axes_of(ax):
            assert axis.get_offset_text().get_text() == ""
            texts = [t.get_text() for t in _shown_tick_labels(axis)]
            plan = ax.get_title() and axis in (ax.xaxis, ax.yaxis)  # x, y of the map panels
            assert all(len(t) <= (4 if plan else 8) for t in texts), texts
            assert texts or not ax.get_title()


def test_map_figure__tick_labels_axis_labels_and_titles_do_not_overlap(
    drawn: tuple[str, Any],
) -> None:
    _, fig = drawn
    renderer = fig.canvas.get_renderer()
    titles = [fig._suptitle] + [ax.title for ax in fig.axes if ax.get_title()]
    title_boxes = [_box(t.get_window_extent(renderer)) for t in titles]
    for a, b in itertools.combinations(title_boxes, 2):
        assert not a.intersects_path(b, filled=True)
    for ax in fig.axes:
        for axis in _axes_of(ax):
            ticks = [_box(t.get_window_extent(renderer)) for t in _shown_tick_labels(axis)]
            for a, b in itertools.combinations(ticks, 2):
                assert not a.intersects_path(b, filled=True), axis.label.get_text()
            if hasattr(ax, "zaxis"):
                label = _rotated(fig, axis.label, renderer)
            else:
                label = _box(axis.label.get_window_extent(renderer))
            for box in ticks + title_boxes:
                assert not label.intersects_path(box, filled=True), axis.label.get_text()
            for box in ticks:
                assert not any(box.intersects_path(t, filled=True) for t in title_boxes)


@pytest.mark.parametrize(
    ("case", "labels", "extent"),
    [
        ("utm", ("x − 515,300 (m)", "y − 4,918,300 (m)"), (72.0, 100.0, 45.0, 80.0)),
        ("state_plane", ("x − 193,800 (m)", "y − 258,700 (m)"), (70.0, 400.0, 60.0, 210.0)),
        ("local", ("x (m)", "y (m)"), (-5.0, 5.0, -5.0, 5.0)),
    ],
)
def test_map_figure__georeferenced_axes_are_relative_to_a_named_round_reference(
    case: str, labels: tuple[str, str], extent: tuple[float, ...]
) -> None:
    fig = map_figure(_grid(*CASES[case]))
    try:
        view, *images = (ax for ax in fig.axes if ax.get_title())
        for ax in (view, *images):
            assert (ax.get_xlabel(), ax.get_ylabel()) == labels
        for ax in images:
            np.testing.assert_allclose(ax.images[0].get_extent(), extent, rtol=0, atol=1e-9)
        for (lo, hi), (e0, e1) in zip(
            (view.get_xlim(), view.get_ylim()), (extent[:2], extent[2:]), strict=True
        ):  # the 3D view: the same coordinates, with mplot3d's margins
            assert (lo + hi) / 2 == pytest.approx((e0 + e1) / 2, rel=0, abs=1e-6)
            assert e1 - e0 < hi - lo < 1.2 * (e1 - e0)
    finally:
        plt.close(fig)


@pytest.mark.parametrize(
    ("lo", "hi", "reference"),
    [
        (515_372.0, 515_400.0, 515_300.0),
        (4_918_345.0, 4_918_380.0, 4_918_300.0),
        (193_870.0, 194_200.0, 193_800.0),
        (258_760.0, 258_910.0, 258_700.0),
        (500_123.0, 550_123.0, 500_000.0),  # 50 km: a multiple of 10 km
        (-515_400.0, -515_372.0, -515_400.0),
        (515_372.5, 515_372.5, 515_300.0),
        (-5.0, 5.0, 0.0),
        (0.0, 9_999.0, 0.0),
        (-9_999.0, 9_999.0, 0.0),
        (9_990.0, 10_010.0, 9_900.0),
    ],
)
def test_axis_reference_m__known_answers(lo: float, hi: float, reference: float) -> None:
    assert axis_reference_m(lo, hi) == reference


@pytest.mark.parametrize(
    ("lo", "hi", "match"),
    [
        (1.0, 0.0, r"^the axis ends must have lo_m <= hi_m, got 1.0, 0.0\.$"),
        (math.nan, 1.0, r"^lo_m must be a finite number >= -1e\+09 and <= 1e\+09, got nan\.$"),
        (0.0, math.inf, r"^hi_m must be a finite number >= -1e\+09 and <= 1e\+09, got inf\.$"),
    ],
)
def test_axis_reference_m__bad_ends(lo: float, hi: float, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        axis_reference_m(lo, hi)


def test_axis_label__names_the_reference() -> None:
    assert axis_label("x", 0.0) == "x (m)"
    assert axis_label("y", 4_918_300.0) == "y − 4,918,300 (m)"
    assert axis_label("x", -515_400.0) == "x + 515,400 (m)"


def test_plot_map__the_png_records_the_frame(tmp_path: Path) -> None:
    from dataclasses import replace

    from PIL import Image

    from fuzzyterrain.mapping.frame import MapFrame

    frame = MapFrame(convention="rep103", frame_id="odom")
    grid = replace(_grid(*UTM), frame=frame)
    with Image.open(plot_map(tmp_path / "map.png", grid)) as image:
        recorded = json.loads(image.text["Description"])
    assert recorded == frame.as_json() and recorded["convention"] == "rep103"


def test_plot_map__writes_a_png_and_bad_arguments_leave_no_file(tmp_path: Path) -> None:
    grid = _grid(*UTM)
    path = plot_map(tmp_path / "map.png", grid, title="t")
    assert path.read_bytes()[:8] == PNG_MAGIC
    path.unlink()
    with pytest.raises(TypeError, match="grid must be a MapGrid"):
        plot_map(tmp_path / "map.png", None)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="title must be a str, got int"):
        plot_map(tmp_path / "map.png", grid, title=1)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"path must be a path \(str or os\.PathLike\)"):
        plot_map(None, grid)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"plot path must end in one of \['.png'\]"):
        plot_map(tmp_path / "out.xyz", grid)  # was: a PNG written under the .xyz name
    assert list(tmp_path.iterdir()) == []


def test_axis_reference_m__refuses_ends_beyond_any_coordinate() -> None:
    """Was: OverflowError "cannot convert float infinity to integer" for ±1e308."""
    with pytest.raises(ValueError, match=r"^lo_m must be a finite number >= -1e\+09"):
        axis_reference_m(-1e308, 1e308)
    with pytest.raises(ValueError, match=r"lo_m <= hi_m"):
        axis_reference_m(2.0, 1.0)
    assert axis_reference_m(515_372.0, 515_400.0) == 515_300.0


@pytest.mark.parametrize(
    ("title", "shown"),
    [
        ("a$\\foo$b.xyz", "a$\\foo$b.xyz"),  # was: matplotlib's ParseFatalException (mathtext)
        ("a$^$b.xyz", "a$^$b.xyz"),
        ("lat\udce9.xyz", "lat\\udce9.xyz"),  # a non-UTF-8 file name; was: a TypeError traceback
    ],
)
def test_plot_map__a_file_name_is_the_title_as_typed(
    tmp_path: Path, title: str, shown: str
) -> None:
    path = plot_map(tmp_path / "map.png", _grid(*LOCAL), title=title)
    assert path.read_bytes()[:8] == PNG_MAGIC
    fig = map_figure(_grid(*LOCAL), title=title)
    try:
        assert fig.get_suptitle() == shown.replace("$", r"\$")  # drawn as the "$" typed
    finally:
        plt.close(fig)


def test_plain_text__draws_any_file_name_as_typed() -> None:
    """reproduce's figures title and label them with scene names (file stems): the same
    escaping keeps them drawable (was: ParseFatalException, or a TypeError traceback)."""
    import io

    from fuzzyterrain.export.plot import plain_text

    for name in ("a$\\foo$b", "a$^$b", "lat\udce9", "100% $5"):
        fig = plt.figure()
        try:
            fig.suptitle(plain_text(name))
            fig.add_subplot().set_title(plain_text(name))
            fig.savefig(io.BytesIO(), format="png")
        finally:
            plt.close(fig)
    assert plain_text("lat\udce9") == "lat\\udce9" and plain_text("a$b") == "a\\$b"
