from __future__ import annotations

import subprocess
import sys

import pytest

import fuzzyterrain


@pytest.mark.parametrize("name", fuzzyterrain.__all__)
def test_public_api__every_name_resolves(name: str) -> None:
    assert getattr(fuzzyterrain, name) is not None


def test_public_api__unknown_name_raises() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        fuzzyterrain.nope  # noqa: B018


def test_import__is_lazy() -> None:
    code = "import sys, fuzzyterrain; print('numpy' in sys.modules, 'scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
