"""The range-image NPZ format: ``range_m``, ``phi_rad``, ``psi_rad``, optional ``sensor_height_m``.

``range_m`` is ``(n_psi, n_phi)`` float32 with NaN for no return; ``phi_rad`` and ``psi_rad`` are
strictly monotonic float64 radians; ``sensor_height_m`` is a float64 scalar (NaN = unknown);
``min_range_m``/``max_range_m`` are the valid range interval written by :func:`write_scan`.
Extra keys (a simulator's metadata, for instance) are allowed and ignored by :func:`read_scan`:
their arrays are never decoded, so they may hold anything, even pickled objects.
"""

from __future__ import annotations

import math
import os
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._checks import real
from fuzzyterrain._files import atomic_file, checked_path, read_npz_arrays
from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.range_scan import (
    DEFAULT_MAX_RANGE_M,
    DEFAULT_MIN_RANGE_M,
    MAX_RANGE_LIMIT_M,
    RangeScan,
    checked_scan,
)

__all__ = [
    "OPTIONAL_KEYS",
    "REQUIRED_KEYS",
    "read_scan",
    "scan_from_arrays",
    "write_npz",
    "write_scan",
]

REQUIRED_KEYS = ("range_m", "phi_rad", "psi_rad")
OPTIONAL_KEYS = ("sensor_height_m", "min_range_m", "max_range_m")


def read_scan(
    path: str | os.PathLike[str],
    *,
    min_range_m: float | None = None,
    max_range_m: float | None = None,
) -> RangeScan:
    """Read a range-image NPZ file.

    Parameters
    ----------
    path : path-like
        ``.npz`` file with the keys of :data:`REQUIRED_KEYS` (and optionally ``sensor_height_m``).
    min_range_m, max_range_m : float, optional
        Returns outside this interval become no-returns. Default: the limits stored in the file
        (keys ``min_range_m``/``max_range_m``, written by :func:`write_scan`), else 0.1 m and
        30 m (Hokuyo UTM-30LX).

    Returns
    -------
    RangeScan

    Raises
    ------
    TypeError
        If ``path`` is not a str or path-like, or a range limit is not a number.
    FileNotFoundError
        If ``path`` does not exist.
    ScanFormatError
        If the file is not a valid range-image NPZ (the message names the file and the problem;
        for a file not named ``.npz`` that is no NPZ archive, it points to
        :func:`fuzzyterrain.read`, which reads every supported format).
    """
    try:
        arrays = read_npz_arrays(path, "Scan", (*REQUIRED_KEYS, *OPTIONAL_KEYS))
    except ScanFormatError as exc:
        if Path(path).suffix.lower() == ".npz":
            raise
        msg = (
            f"{exc} read_scan reads range-image .npz files only; fuzzyterrain.read reads every "
            "supported format (point clouds, bags)."
        )
        raise ScanFormatError(msg) from exc
    src = str(Path(path))
    return scan_from_arrays(arrays, source=src, min_range_m=min_range_m, max_range_m=max_range_m)


def scan_from_arrays(
    arrays: Mapping[str, NDArray[np.generic]],
    *,
    source: str = "<arrays>",
    min_range_m: float | None = None,
    max_range_m: float | None = None,
) -> RangeScan:
    """Validate the arrays of a range-image NPZ and build a :class:`RangeScan`.

    Keys other than :data:`REQUIRED_KEYS` and :data:`OPTIONAL_KEYS` are ignored (not accessed).
    """
    if not isinstance(arrays, Mapping):
        msg = f"arrays must be a mapping of str to array, got {type(arrays).__name__}."
        raise TypeError(msg)
    if not isinstance(source, str):
        msg = f"source must be a str, got {type(source).__name__}."
        raise TypeError(msg)
    arrays = {k: np.asarray(arrays[k]) for k in (*REQUIRED_KEYS, *OPTIONAL_KEYS) if k in arrays}
    missing = [key for key in REQUIRED_KEYS if key not in arrays]
    if missing:
        msg = f"{source}: missing key(s) {missing}; a range-image NPZ needs {list(REQUIRED_KEYS)}."
        if source.lower().endswith(".truth.npz"):  # the simulator writes x.truth.npz beside x.npz
            msg = (
                msg[:-1]
                + " (this name is a simulated scan's ground truth: map the scan beside it)."
            )
        raise ScanFormatError(msg)
    for key in REQUIRED_KEYS:
        if arrays[key].dtype.kind != "f":
            msg = f"{source}: {key} must be a floating-point array, got dtype {arrays[key].dtype}."
            raise ScanFormatError(msg)
    height = math.nan
    if "sensor_height_m" in arrays:
        h = arrays["sensor_height_m"]
        if h.size != 1 or h.dtype.kind not in "fiu":
            msg = f"{source}: sensor_height_m must be a numeric scalar, got {h.dtype} {h.shape}."
            raise ScanFormatError(msg)
        height = float(h.reshape(()))
    limits = {"min_range_m": min_range_m, "max_range_m": max_range_m}
    defaults = {"min_range_m": DEFAULT_MIN_RANGE_M, "max_range_m": DEFAULT_MAX_RANGE_M}
    for key, value in limits.items():
        if value is None and key in arrays:
            stored = arrays[key]
            if stored.size != 1 or stored.dtype.kind not in "fiu":
                msg = (
                    f"{source}: {key} must be a numeric scalar, got {stored.dtype} {stored.shape}."
                )
                raise ScanFormatError(msg)
            try:
                limits[key] = real(key, stored.reshape(()).item(), lo=0.0, hi=MAX_RANGE_LIMIT_M)
            except (TypeError, ValueError) as exc:
                msg = f"{source}: stored {exc}"
                raise ScanFormatError(msg) from exc
        elif value is None:
            limits[key] = defaults[key]
    scan = RangeScan(
        range_m=arrays["range_m"],  # any float: masked, then float32
        phi_rad=np.asarray(arrays["phi_rad"], dtype=np.float64),
        psi_rad=np.asarray(arrays["psi_rad"], dtype=np.float64),
        sensor_height_m=height,
        min_range_m=limits["min_range_m"],  # type: ignore[arg-type]
        max_range_m=limits["max_range_m"],  # type: ignore[arg-type]
        source=source,
    )
    if scan.n_returns == 0:
        msg = f"{source}: the scan holds no valid return (all beams are no-returns)."
        raise ScanFormatError(msg)
    return scan


def write_npz(fh: BinaryIO, payload: Mapping[str, NDArray[np.generic]]) -> None:
    """Write ``payload`` like ``np.savez_compressed`` but with fixed member timestamps.

    Equal arrays give byte-identical files (the simulator's determinism relies on it).
    """
    with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key, value in payload.items():
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asarray(value), allow_pickle=False)


def write_scan(
    path: str | os.PathLike[str],
    scan: RangeScan,
    *,
    extra: Mapping[str, NDArray[np.generic]] | None = None,
) -> Path:
    """Write ``scan`` as a range-image NPZ, atomically (temporary file, then rename).

    Parameters
    ----------
    path : path-like
        Destination; ``.npz`` is appended by numpy if missing, so pass a name ending in ``.npz``.
    scan : RangeScan
    extra : mapping of str to array, optional
        Additional numeric or string arrays stored beside the range-image keys (must not reuse
        their names).

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    TypeError
        If ``path`` is not a path, ``scan`` not a :class:`RangeScan` or ``extra`` not a mapping
        of str to array.
    ValueError
        If ``path`` does not end in ``.npz``, or an extra key collides or holds objects.
    """
    p = checked_path("path", path)
    checked_scan(scan)
    if extra is not None and not isinstance(extra, Mapping):
        msg = f"extra must be None or a mapping of str to array, got {type(extra).__name__}."
        raise TypeError(msg)
    if p.suffix.lower() != ".npz":
        msg = f"Range-image files must end in '.npz', got {str(p)!r}."
        raise ValueError(msg)
    payload: dict[str, NDArray[np.generic]] = {
        "range_m": np.asarray(scan.range_m, dtype=np.float32),
        "phi_rad": np.asarray(scan.phi_rad, dtype=np.float64),
        "psi_rad": np.asarray(scan.psi_rad, dtype=np.float64),
        "sensor_height_m": np.asarray(scan.sensor_height_m, dtype=np.float64),
        "min_range_m": np.asarray(scan.min_range_m, dtype=np.float64),
        "max_range_m": np.asarray(scan.max_range_m, dtype=np.float64),
    }
    for key, value in (extra or {}).items():
        if not isinstance(key, str):
            msg = f"extra keys must be str, got {type(key).__name__} {key!r}."
            raise TypeError(msg)
        if key in payload:
            msg = f"extra key {key!r} collides with a range-image key."
            raise ValueError(msg)
        payload[key] = np.asarray(value)
        if payload[key].dtype.hasobject:
            msg = f"extra[{key!r}] must be a numeric or string array, got dtype object."
            raise ValueError(msg)
    with atomic_file(p) as tmp, open(tmp, "wb") as fh:
        write_npz(fh, payload)
    return p
