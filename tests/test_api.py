from __future__ import annotations

import importlib
import subprocess
import sys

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
