"""Helpers shared by the file exporters (GeoTIFF, GridMap bag, mesh): argument checks, atomic
writes and the error raised when an optional library is missing."""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from fuzzyterrain._files import atomic_file, publish_mode, write_error
from fuzzyterrain.errors import FuzzyTerrainError, OutputExistsError, OutputWriteError
from fuzzyterrain.export.grid import GridValues, MapGrid
from fuzzyterrain.mapping.frame import MapFrame
from fuzzyterrain.mapping.layers import check_layer_name

__all__ = [
    "EXPORT_EXTRA_HINT",
    "atomic_dir",
    "atomic_file",
    "check_grid",
    "check_path",
    "missing_library",
]

EXPORT_EXTRA_HINT = "pip install 'fuzzyterrain[export]'"

_STEP_RTOL = 1e-6
"""Relative tolerance on the spacing of ``x_m``/``y_m`` against ``step_m``."""


def missing_library(library: str, what: str, exc: ImportError) -> FuzzyTerrainError:
    """The error to raise (``from exc``) when an optional ``library`` needed for ``what`` is
    missing."""
    msg = f"{what} needs {library}, which is not installed ({exc}): {EXPORT_EXTRA_HINT}."
    return FuzzyTerrainError(msg)


def check_path(path: object, suffixes: tuple[str, ...], what: str) -> Path:
    """``path`` as a :class:`~pathlib.Path`, checked to end in one of ``suffixes`` (``()`` = no
    suffix check) and to lie in an existing folder.

    Raises
    ------
    TypeError
        If ``path`` is not a ``str`` or ``os.PathLike``.
    ValueError
        If the suffix is not one of ``suffixes`` (case-insensitive).
    FileNotFoundError
        If the parent folder does not exist.
    """
    if not isinstance(path, str | os.PathLike):
        msg = f"path must be a str or os.PathLike, got {type(path).__name__}."
        raise TypeError(msg)
    p = Path(path)
    if p.name in {"", ".", ".."}:
        msg = f"{what} path must name a file, got {str(p)!r}."
        raise ValueError(msg)
    if suffixes and p.suffix.lower() not in suffixes:
        msg = f"{what} path must end in one of {list(suffixes)}, got {str(p)!r}."
        raise ValueError(msg)
    if not p.absolute().parent.is_dir():
        msg = f"folder {str(p.absolute().parent)!r} of {what} output {str(p)!r} does not exist."
        raise FileNotFoundError(msg)
    return p


def check_grid(grid: object) -> MapGrid:
    """Check that ``grid`` is a regular :class:`MapGrid` with at least 2 × 2 nodes.

    Raises
    ------
    TypeError
        If ``grid`` is not a :class:`MapGrid`, its extra layers not ``GridValues`` or its frame
        not a ``MapFrame``.
    ValueError
        If its arrays do not have shapes ``(n_x,)``, ``(n_y,)`` and ``(n_x, n_y)``, its axes are not
        finite and equally spaced by ``step_m``, it has fewer than 2 nodes along an axis, or an
        extra layer's name is invalid or taken.
    """
    if not isinstance(grid, MapGrid):
        msg = f"grid must be a MapGrid (see sample_grid), got {type(grid).__name__}."
        raise TypeError(msg)
    step = grid.step_m
    if not (isinstance(step, int | float) and math.isfinite(step) and step > 0):
        msg = f"grid.step_m must be a finite number > 0, got {step!r}."
        raise ValueError(msg)
    for name in ("x_m", "y_m"):
        axis = np.asarray(getattr(grid, name))
        if axis.ndim != 1 or axis.size < 2:
            msg = f"grid.{name} must have shape (n,) with n >= 2, got {axis.shape}."
            raise ValueError(msg)
        d = np.diff(axis)
        if not (np.all(np.isfinite(axis)) and np.allclose(d, step, rtol=_STEP_RTOL, atol=0.0)):
            msg = f"grid.{name} must be finite and equally spaced by step_m = {step:g} m."
            raise ValueError(msg)
    shape = (grid.x_m.size, grid.y_m.size)
    for name in ("elevation_m", "reliability", "masked_elevation_m"):
        got = np.shape(getattr(grid, name))
        if got != shape:
            msg = f"grid.{name} must have shape (n_x, n_y) = {shape}, got {got}."
            raise ValueError(msg)
    if not isinstance(grid.extra, tuple) or not all(isinstance(g, GridValues) for g in grid.extra):
        msg = f"grid.extra must be a tuple of GridValues, got {grid.extra!r}."
        raise TypeError(msg)
    if len(grid.layers) != 3 + len(grid.extra):
        msg = f"grid.extra must have distinct names, got {[g.name for g in grid.extra]}."
        raise ValueError(msg)
    for g in grid.extra:
        check_layer_name(g.name)
        if np.shape(g.values) != shape:
            got = np.shape(g.values)
            msg = f"grid layer {g.name!r} must have shape (n_x, n_y) = {shape}, got {got}."
            raise ValueError(msg)
    if not isinstance(grid.frame, MapFrame):
        msg = f"grid.frame must be a MapFrame, got {type(grid.frame).__name__}."
        raise TypeError(msg)
    return grid


@contextmanager
def atomic_dir(path: Path) -> Iterator[Path]:
    """Yield a not-yet-existing folder path with the name of ``path`` inside a hidden staging folder
    beside it; when the block succeeds the folder is renamed to ``path``, when it raises the
    staging folder is removed.

    Raises
    ------
    OutputExistsError
        If ``path`` exists (before or after the block); a folder output is never overwritten.
    OutputWriteError
        For another ``OSError`` while creating, writing or renaming (disk full, ...).
    """
    if path.exists() or path.is_symlink():
        msg = f"{str(path)!r} already exists; choose a new name or remove it first."
        raise OutputExistsError(msg)
    try:
        stage = Path(
            tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".partial", dir=path.absolute().parent)
        )
    except OSError as exc:
        raise write_error(path, exc) from exc
    try:
        inner = stage / path.name
        yield inner
        if path.exists() or path.is_symlink():
            msg = f"{str(path)!r} appeared while it was being written; not replacing it."
            raise OutputExistsError(msg)
        publish_mode(inner, 0o777)
        os.rename(inner, path)
    except OSError as exc:
        if isinstance(exc, FileExistsError | OutputWriteError):
            raise
        raise write_error(path, exc) from exc
    finally:
        shutil.rmtree(stage, ignore_errors=True)
