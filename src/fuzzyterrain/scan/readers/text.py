"""Text point lists: XYZ, CSV, TXT, ASC — one point per line, optional header of column names.

Columns are separated by whitespace, commas, semicolons or tabs (detected from the first data
line). A first line that is not numbers is a header: columns named ``x``, ``y``, ``z`` (any case)
are used, otherwise the first three. Lines starting with ``#`` or ``//`` are comments.
"""

from __future__ import annotations

import io
import os

import numpy as np

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers._common import check_file, make_cloud

__all__ = ["read_text"]


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def read_text(path: str | os.PathLike[str]) -> PointCloud:
    """Read a text point list.

    Parameters
    ----------
    path : path-like
        UTF-8 text, one point per line, at least three numeric columns (metres); every data line
        must have the same number of columns.

    Returns
    -------
    PointCloud
        Unorganized, scanner at the origin, rotation axis z.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ScanFormatError
        If it is not text, has fewer than three columns, rows of different lengths or
        non-numeric values.
    """
    p = check_file(path)
    src = str(p)
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        msg = f"{src}: expected UTF-8 text, got undecodable bytes at offset {exc.start}."
        raise ScanFormatError(msg) from exc
    lines = [
        ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith(("#", "//"))
    ]
    if not lines:
        msg = f"{src}: expected lines of x y z, got an empty file."
        raise ScanFormatError(msg)
    first = lines[0]
    delimiter = next((d for d in (",", ";", "\t") if d in first), None)

    def split(line: str) -> list[str]:
        return [t.strip() for t in line.split(delimiter)] if delimiter else line.split()

    head = split(first)
    names: list[str] | None = None
    if not all(_is_number(t) for t in head):
        names = [t.strip().strip('"').lower() for t in head]
        lines = lines[1:]
        if not lines:
            msg = f"{src}: expected points after the header line, got none."
            raise ScanFormatError(msg)
    try:
        table = np.loadtxt(
            io.StringIO("\n".join(lines)),
            dtype=np.float64,
            delimiter=delimiter,
            ndmin=2,
            comments=None,
        )
    except ValueError as exc:
        msg = f"{src}: expected rows of the same number of numeric columns ({exc})."
        raise ScanFormatError(msg) from exc
    if table.shape[1] < 3:
        msg = f"{src}: expected at least 3 columns (x y z), got {table.shape[1]}."
        raise ScanFormatError(msg)
    cols = [0, 1, 2]
    if names is not None:
        if len(names) != table.shape[1]:
            msg = f"{src}: header names {len(names)} columns, the rows hold {table.shape[1]}."
            raise ScanFormatError(msg)
        if {"x", "y", "z"} <= set(names):
            cols = [names.index(a) for a in ("x", "y", "z")]
    return make_cloud(table[:, cols], source=src)
