"""PLY files (ascii and binary), through plyfile: the ``vertex`` element's ``x y z``."""

from __future__ import annotations

import os

import numpy as np

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers._common import check_file, decoding, make_cloud, require, xyz_columns

__all__ = ["read_ply"]


def read_ply(path: str | os.PathLike[str]) -> PointCloud:
    """Read the vertices of a PLY file in its own (sensor) frame.

    Parameters
    ----------
    path : path-like
        ASCII or binary PLY with an element ``vertex`` holding numeric ``x``, ``y``, ``z``
        properties (other properties and elements, faces for instance, are ignored).

    Returns
    -------
    PointCloud
        Unorganized, scanner at the origin, rotation axis z.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ScanFormatError
        If the file is not a valid PLY with vertex coordinates.
    """
    p = check_file(path)
    src = str(p)
    plyfile = require("plyfile", package="plyfile", what="PLY files")
    with decoding(src, "PLY file"):
        data = plyfile.PlyData.read(str(p))  # binary vertices are memory-mapped, then copied
        names = [element.name for element in data.elements]
        if "vertex" not in names:
            msg = f"{src}: expected a PLY element 'vertex', got elements {names}."
            raise ScanFormatError(msg)
        vertex = data["vertex"].data
        columns = {name: np.asarray(vertex[name]) for name in vertex.dtype.names or ()}
    return make_cloud(xyz_columns(columns, ("x", "y", "z"), src), source=src)
