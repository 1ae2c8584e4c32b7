"""Every public function that takes a path refuses a non-path and an empty one, by name."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import fuzzyterrain as ft
from fuzzyterrain.export.grid import write_grid
from fuzzyterrain.export.mesh import write_mesh
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers import read_point_cloud
from fuzzyterrain.simulate import read_ground_truth, truth_path_for


def _grid() -> ft.MapGrid:
    pts = np.random.default_rng(0).uniform([-5, 0, -1], [5, 10, -0.9], (500, 3))
    fmap = ft.build_map(PointCloud(pts)).map
    return ft.sample_grid(fmap, step_m=1.0)


_CALLS: list[tuple[str, Callable[[Any], object]]] = [
    ("path", ft.read),
    ("path", ft.read_scan),
    ("path", read_point_cloud),
    ("path", ft.load_map),
    ("path", read_ground_truth),
    ("scan_path", truth_path_for),
    ("path", lambda p: write_grid(p, _grid())),
    ("path", lambda p: write_mesh(p, _grid())),
]


@pytest.mark.parametrize(("name", "call"), _CALLS)
def test_paths__a_non_path_is_a_type_error(name: str, call: Callable[[Any], object]) -> None:
    """Was: ``read(None)`` raised pathlib's "expected str, bytes or os.PathLike object"."""
    with pytest.raises(TypeError, match=rf"^{name} must be a path \(str or os.PathLike\), got "):
        call(None)


@pytest.mark.parametrize(("name", "call"), _CALLS)
def test_paths__an_empty_path_is_refused(
    name: str, call: Callable[[Any], object], tmp_path: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Was: ``""`` named the current folder (``save_map("", m)``: "could not write '.'";
    ``read("")``: "'.': a directory is read only as a ROS 2 bag")."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match=rf"^{name} must not be empty"):
        call("")
    assert list(tmp_path.iterdir()) == []
