"""Helpers shared by the point-cloud readers."""

from __future__ import annotations

import importlib
import logging
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._files import checked_path, existing_input
from fuzzyterrain._limits import MAX_COORDINATE_M
from fuzzyterrain._text import counted
from fuzzyterrain.errors import MissingDependencyError, ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.header import MessageHeader

logger = logging.getLogger(__name__)

__all__ = ["check_file", "decoding", "make_cloud", "require", "xyz_columns"]


def check_file(path: str | os.PathLike[str], what: str = "Point-cloud file") -> Path:
    """Return ``path`` as a :class:`Path`, raising FileNotFoundError if it is not a file
    (:func:`~fuzzyterrain._files.existing_input`)."""
    return existing_input(checked_path("path", path), what)


def require(module: str, *, package: str, what: str) -> ModuleType:
    """Import an optional dependency or say how to install it.

    Raises
    ------
    MissingDependencyError
        If ``module`` is missing (an ``ImportError``); the message names ``package`` and the
        ``io`` extra.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        msg = (
            f"Reading {what} needs the optional package {package!r}: "
            f"pip install 'fuzzyterrain[io]' (or pip install {package})."
        )
        raise MissingDependencyError(msg) from exc


SMALL_INPUT_BYTES = 64 * 2**20
"""Inputs below this size (64 MiB) that exhaust memory while parsed are reported as damaged."""


def _input_bytes(source: str) -> int | None:
    """Size of a file, or of the files of a folder (a ROS 2 bag); None if it cannot be read."""
    try:
        path = Path(source)
        if path.is_dir():
            return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())
        return path.stat().st_size
    except (OSError, ValueError):
        return None


@contextmanager
def decoding(source: str, what: str) -> Iterator[None]:
    """Turn any error a third-party decoder raises on a damaged file into ScanFormatError.

    Parsers of binary formats raise a wide, undocumented range of exceptions on corrupt input
    (struct.error, IndexError, KeyError, UnicodeDecodeError, RuntimeError from C++, even pyo3's
    ``PanicException``, a BaseException, from Rust), so this wraps only the library calls that
    parse the file; our own errors and interrupts pass through unchanged. Running out of memory
    while parsing a file (or bag folder) smaller than :data:`SMALL_INPUT_BYTES` means a damaged
    size field asked for it (no reader needs gigabytes for such a file): a ScanFormatError; on a
    larger input it stays a MemoryError, whose message names the file.
    """
    try:
        yield
    except (ScanFormatError, FileNotFoundError, ImportError):
        raise
    except (KeyboardInterrupt, SystemExit, GeneratorExit):
        raise
    except MemoryError as exc:
        size = _input_bytes(source)
        if size is not None and size < SMALL_INPUT_BYTES:
            msg = (
                f"{source}: not a readable {what} (a size field asks for more memory than the "
                f"machine has, which a {size:,}-byte input cannot need: the file is damaged)."
            )
            raise ScanFormatError(msg) from exc
        msg = f"{source}: not enough memory to read this {what}."
        raise MemoryError(msg) from exc
    except BaseException as exc:  # also pyo3's PanicException (a Rust panic in lazrs)
        detail = (str(exc).strip().splitlines() or [""])[0][:200]
        msg = f"{source}: not a readable {what} ({type(exc).__name__}: {detail})."
        raise ScanFormatError(msg) from exc


def xyz_columns(
    columns: dict[str, NDArray[np.generic]], names: tuple[str, str, str], source: str
) -> NDArray[np.float64]:
    """Stack three named numeric columns into an ``(n, 3)`` float64 array.

    Raises
    ------
    ScanFormatError
        If a column is missing, not real-valued or the lengths differ.
    """
    missing = [n for n in names if n not in columns]
    if missing:
        msg = f"{source}: expected fields {list(names)}, got {sorted(columns)} (missing {missing})."
        raise ScanFormatError(msg)
    out = []
    for name in names:
        col = np.asarray(columns[name])
        if col.dtype.kind not in "fiu" or col.ndim != 1:
            msg = f"{source}: field {name!r} must be one real number per point, got {col.dtype}."
            raise ScanFormatError(msg)
        with np.errstate(invalid="ignore"):  # signalling NaNs in damaged files
            out.append(col.astype(np.float64))
    if len({c.size for c in out}) != 1:
        msg = f"{source}: fields {list(names)} have different lengths {[c.size for c in out]}."
        raise ScanFormatError(msg)
    return np.stack(out, axis=1)


def make_cloud(
    xyz_m: ArrayLike,
    *,
    source: str,
    grid_shape: tuple[int, int] | None = None,
    origin_m: ArrayLike = (0.0, 0.0, 0.0),
    rotation_axis: ArrayLike = (0.0, 0.0, 1.0),
    header: MessageHeader | None = None,
    crs: str | None = None,
) -> PointCloud:
    """Build the input-frame :class:`PointCloud` of a reader (rotation axis z by default); logs
    how many rows of an unorganized cloud it drops as not finite or beyond ``MAX_COORDINATE_M``
    (an organized one keeps them as no-returns)."""
    with np.errstate(invalid="ignore"):  # signalling NaNs in damaged files
        arr = np.asarray(xyz_m, dtype=np.float64)
    if arr.shape[0] == 0:
        msg = f"{source}: expected at least one point, got an empty cloud."
        raise ScanFormatError(msg)
    if grid_shape is None and arr.ndim == 2:
        dropped = int(np.count_nonzero(~np.all(np.abs(arr) <= MAX_COORDINATE_M, axis=1)))
        if dropped and dropped < arr.shape[0]:
            logger.info(
                "%s: %s of %d dropped (a coordinate not finite or beyond %g m).",
                source,
                counted(dropped, "point"),
                arr.shape[0],
                MAX_COORDINATE_M,
            )
    return PointCloud(
        arr,
        grid_shape=grid_shape,
        origin_m=np.asarray(origin_m),
        rotation_axis=np.asarray(rotation_axis),
        source=source,
        header=header,
        crs=crs,
    )
