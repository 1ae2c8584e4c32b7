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
import zlib
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain.errors import OutputWriteError, ScanFormatError

__all__ = [
    "atomic_file",
    "checked_path",
    "current_umask",
    "existing_input",
    "publish_mode",
    "read_npz_arrays",
    "shown_as",
    "shown_path",
    "write_error",
]

_SHOWN_AS: ContextVar[tuple[tuple[Path, Path], ...]] = ContextVar("_SHOWN_AS", default=())
_NPY_MAGIC = b"\x93NUMPY"
_ZIP_MAGICS = (b"PK\x03\x04", b"PK\x05\x06")  # a member first, or an empty archive
_NPZ_ERRORS = (
    OSError,
    ValueError,  # bad member header, object array, truncated data
    EOFError,
    zipfile.BadZipFile,
    KeyError,
    NotImplementedError,  # unsupported ZIP compression method
    RuntimeError,  # encrypted member
    zlib.error,
)


def checked_path(name: str, value: object) -> Path:
    """``value`` as a :class:`~pathlib.Path`, or ``TypeError`` naming the parameter ``name`` (or
    ``ValueError`` for an empty path, which :class:`~pathlib.Path` would read as ``"."``)."""
    if not isinstance(value, str | os.PathLike):
        msg = f"{name} must be a path (str or os.PathLike), got {type(value).__name__}."
        raise TypeError(msg)
    if not os.fspath(value):
        msg = f"{name} must not be empty (a file or folder name)."
        raise ValueError(msg)
    return Path(value)


def existing_input(
    path: Path,
    what: str,
    *,
    folder: bool = False,
    error: type[FileNotFoundError] = FileNotFoundError,
) -> Path:
    """``path`` if it is a file (or, with ``folder``, a folder), else ``error`` in the one wording
    every reader uses, ``what`` naming the input: ``"Scan file 'a.npz' does not exist."``,
    ``"Scan file 'd' is a folder, not a file."``, ``"Bag 'b.db3' is not a regular file or
    folder."``."""
    if path.is_file() or (folder and path.is_dir()):
        return path
    if not path.exists():
        problem = "does not exist"
    elif path.is_dir():
        problem = "is a folder, not a file"
    else:
        problem = f"is not a regular file{' or folder' if folder else ''}"
    msg = f"{what} {str(path)!r} {problem}."
    raise error(msg)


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
        For an ``OSError`` while writing or renaming (disk full, file too large, ...), or when
        ``path`` is a folder.
    """
    if path.is_dir():  # was: "Device or resource busy" for '.', "Is a directory" after the write
        msg = f"could not write {str(shown_path(path))!r}: it is a folder; give a file's path."
        raise OutputWriteError(msg)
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


def read_npz_arrays(
    path: str | os.PathLike[str], what: str, keys: Iterable[str]
) -> dict[str, NDArray[np.generic]]:
    """The arrays stored under ``keys`` in an NPZ file (absent keys are left out), unpickling
    nothing.

    Members under other keys are never decoded, so extra keys of any kind (even object arrays)
    are ignored.

    Raises
    ------
    TypeError
        If ``path`` is not a str or path-like.
    FileNotFoundError
        If ``path`` is not a file (:func:`existing_input`, naming the ``what`` file).
    ScanFormatError
        If it is not a readable NPZ archive, or an array under ``keys`` cannot be read.
    """
    p = existing_input(checked_path("path", path), f"{what} file")
    try:
        with open(p, "rb") as fh:
            magic = fh.read(len(_NPY_MAGIC))
            if magic.startswith(_ZIP_MAGICS):
                fh.seek(0)
                with np.load(fh, allow_pickle=False) as data:
                    return {key: np.asarray(data[key]) for key in keys if key in data.files}
    except _NPZ_ERRORS as exc:
        msg = f"{p}: not a readable NPZ archive ({exc})."
        raise ScanFormatError(msg) from exc
    except MemoryError as exc:  # a member header claiming more memory than there is
        msg = f"{p}: an array header claims more memory than is available ({exc})."
        raise ScanFormatError(msg) from exc
    if magic == _NPY_MAGIC:
        msg = f"{p}: not an NPZ archive (it is a single .npy array)."
    else:
        msg = f"{p}: not a readable NPZ archive (it does not start with a ZIP signature)."
    raise ScanFormatError(msg)
