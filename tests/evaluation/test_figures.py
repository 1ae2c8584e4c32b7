from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from fuzzyterrain.evaluation.figures import (
    FIGURE_FILES,
    LEARNING_CURVE_FILE,
    plot_anfis_learning_curves,
    plot_fig6_qslim,
    write_figures,
)
from fuzzyterrain.evaluation.results import ExperimentResults

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

pytest.importorskip("matplotlib")


def test_write_figures__four_pngs(tmp_path: Path, coarse_results: ExperimentResults) -> None:
    data = coarse_results.figure
    assert data is not None
    if not data.meshes:
        pytest.skip("pymeshlab is not installed")
    written = write_figures(tmp_path, data)
    assert [p.name for p in written] == list(FIGURE_FILES)
    for p in written:
        assert p.read_bytes()[:8] == PNG_MAGIC and p.stat().st_size > 10_000


def test_write_figures__without_meshes_skips_fig6(
    tmp_path: Path, coarse_results: ExperimentResults
) -> None:
    assert coarse_results.figure is not None
    data = replace(coarse_results.figure, meshes={})
    written = write_figures(tmp_path, data)
    assert "fig6_qslim.png" not in {p.name for p in written} and len(written) == 3
    with pytest.raises(ValueError, match=r"Fig\. 6 needs QSlim meshes"):
        plot_fig6_qslim(tmp_path / "x.png", data)


def test_plot_anfis_learning_curves__one_png_and_an_error_without_curves(
    tmp_path: Path, coarse_results: ExperimentResults
) -> None:
    """Catches a reproduce output without the [23] learning curve, or a figure drawn from none."""
    path = plot_anfis_learning_curves(tmp_path / LEARNING_CURVE_FILE, coarse_results)
    assert path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 10_000
    bare = replace(
        coarse_results,
        scenes=tuple(
            replace(s, models=tuple(replace(m, learning_curve_rmse_m=()) for m in s.models))
            for s in coarse_results.scenes
        ),
    )
    with pytest.raises(ValueError, match="needs \\[23\\] rows with a learning curve"):
        plot_anfis_learning_curves(tmp_path / "x.png", bare)
