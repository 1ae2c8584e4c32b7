"""Fixtures of the point-cloud reader tests: writers of small files in every format."""

from __future__ import annotations

from importlib.util import module_from_spec, spec_from_file_location
from pathlib import Path
from types import ModuleType

import pytest

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
"""The real scans of ``../shared/data`` (see its README.md), beside the repository."""


def _load_writers() -> ModuleType:
    spec = spec_from_file_location("cloud_writers", Path(__file__).with_name("cloud_writers.py"))
    assert spec is not None and spec.loader is not None
    module = module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def writers() -> ModuleType:
    """The :mod:`cloud_writers` helpers (test modules cannot import siblings: importlib mode)."""
    return _load_writers()


@pytest.fixture(scope="session")
def real_data() -> Path:
    """``../shared/data``, or skip when the real scans are absent."""
    if not DATA.is_dir():
        pytest.skip(f"real scans not found at {DATA} (../shared/data beside the repository)")
    return DATA
