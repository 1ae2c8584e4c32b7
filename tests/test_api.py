from __future__ import annotations

import importlib
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import fuzzyterrain


@pytest.mark.parametrize("name", sorted(set(fuzzyterrain.__all__) - {"__version__"}))
def test_public_api__every_name_is_the_documented_object(name: str) -> None:
    fuzzyterrain.build_map  # noqa: B018  (imports subpackages, which must not shadow names)
    value = getattr(fuzzyterrain, name)
    module = importlib.import_module(fuzzyterrain._EXPORTS[name])
    assert value is getattr(module, name)
    assert callable(value)  # every export is a class or a function


def test_public_api__unknown_name_raises() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        fuzzyterrain.nope  # noqa: B018


def test_import__is_lazy() -> None:
    code = "import sys, fuzzyterrain; print('numpy' in sys.modules, 'scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def _scan() -> object:
    return fuzzyterrain.RangeScan(
        range_m=np.full((2, 3), 2.0, np.float32),
        phi_rad=np.linspace(-0.5, 0.5, 3),
        psi_rad=np.array([-0.3, -0.2]),
    )


def _map() -> object:
    part = fuzzyterrain.UnevenPartition.geometric(k=1)
    surface = fuzzyterrain.SugenoSurface(part, np.zeros(part.shape))
    return fuzzyterrain.FuzzyElevationMap(surface, surface)


@pytest.mark.parametrize(
    ("name", "args", "match"),
    [
        ("read_scan", lambda p: (None,), r"path must be a path \(str or os\.PathLike\)"),
        ("write_scan", lambda p: (None, _scan()), r"path must be a path \(str or os\.PathLike\)"),
        ("write_scan", lambda p: (p / "s.npz", None), "scan must be a RangeScan, got NoneType"),
        ("load_map", lambda p: (None,), r"path must be a path \(str or os\.PathLike\)"),
        ("save_map", lambda p: (None, _map()), r"path must be a path \(str or os\.PathLike\)"),
        ("save_map", lambda p: (p / "m.json", None), "fuzzy_map must be a FuzzyElevationMap"),
        ("sample_grid", lambda p: (None,), "fuzzy_map must be a FuzzyElevationMap, got NoneType"),
    ],
)
def test_public_api__none_arguments_are_type_errors_naming_the_parameter(
    tmp_path: Path, name: str, args: Callable[[Path], tuple[object, ...]], match: str
) -> None:
    with pytest.raises(TypeError, match=match):
        getattr(fuzzyterrain, name)(*args(tmp_path))
    assert list(tmp_path.iterdir()) == []
