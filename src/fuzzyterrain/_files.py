"""File plumbing shared by every layer: atomic writes and guarded NPZ reads.

Nothing here knows about scans or maps; it sits below ``scan`` so that every writer of the project
publishes its files the same way (temporary name beside the target, then rename, permissions of a
plain ``open(path, "w")``), reports a failed write as one
:class:`~fuzzyterrain.errors.OutputWriteError` under the file's final name (:func:`shown_as`), and
every NPZ reader turns a damaged archive into a :class:`~fuzzyterrain.errors.ScanFormatError`
naming the file.
"""

from __future__ import annotations

import os
import tempfile
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.errors import OutputWriteError, ScanFormatError

__all__ = [
    "atomic_file",
    "current_umask",
    "publish_mode",
    "read_npz_arrays",
    "shown_as",
    "shown_path",
    "write_error",
]

_SHOWN_AS: ContextVar[tuple[tuple[Path, Path], ...]] = ContextVar("_SHOWN_AS", default=())


def current_umask() -> int:
    """The process umask (read without changing it for longer than a call)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def publish_mode(path: Path, mode: int) -> None:
    """Give ``path`` the permissions ``mode`` less the umask (what ``open``/``mkdir`` would)."""
    os.chmod(path, mode & ~current_umask())


@contextmanager
def shown_as(hidden: Path, final: Path) -> Iterator[None]:
    """Within the block, :func:`shown_path` reports ``hidden`` (a temporary file or staging folder)
    and anything inside it under ``final``, the name the user asked for."""
    token = _SHOWN_AS.set(((hidden.absolute(), final), *_SHOWN_AS.get()))
    try:
        yield
    finally:
        _SHOWN_AS.reset(token)


def shown_path(path: str | os.PathLike[str]) -> Path:
    """``path`` as messages should name it: under its final name while :func:`shown_as` hides it."""
    p = Path(path)
    a = p.absolute()
    for hidden, final in _SHOWN_AS.get():
        if a == hidden or hidden in a.parents:
            return final / a.relative_to(hidden)
    return p


def write_error(path: str | os.PathLike[str], exc: Exception) -> OutputWriteError:
    """The error to raise (``from exc``) when writing ``path`` failed with ``exc``."""
    reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    return OutputWriteError(f"could not write {str(shown_path(path))!r}: {reason.rstrip('.')}.")


@contextmanager
def atomic_file(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; it replaces ``path`` when the block succeeds and is
    removed when it raises.

    The final file gets the permissions of a plain ``open(path, "w")`` (``0o666`` less the umask).

    Raises
    ------
    OutputWriteError
        For an ``OSError`` while writing or renaming (disk full, file too large, ...).
    """
    try:
        path.absolute().parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=".tmp", dir=path.absolute().parent
        )
    except OSError as exc:
        raise write_error(path, exc) from exc
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        publish_mode(tmp, 0o666)
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError) and not isinstance(exc, OutputWriteError):
            raise write_error(path, exc) from exc
        raise


def read_npz_arrays(path: str | os.PathLike[str], what: str) -> dict[str, NDArray[np.generic]]:
    """All arrays of an NPZ file, without unpickling anything.

    Raises
    ------
    FileNotFoundError
        If ``path`` is not a file (the message says which ``what`` was expected).
    ScanFormatError
        If it is not a readable NPZ archive.
    """
    p = Path(path)
    if not p.is_file():
        msg = f"{what} file {str(p)!r} does not exist or is not a file."
        raise FileNotFoundError(msg)
    try:
        with open(p, "rb") as fh, np.load(fh, allow_pickle=False) as data:
            return {key: np.asarray(data[key]) for key in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        msg = f"{p}: not a readable NPZ archive ({exc})."
        raise ScanFormatError(msg) from exc
