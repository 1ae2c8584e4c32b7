"""Sensor pose: rigid transforms, frame conventions and rotation axes.

A point cloud is read in its *input* frame (the sensor's, as the file stores it). An optional 4 × 4
``transform`` takes it to the *robot* frame, whose convention is ``frame``:

- ``"paper"``: X right, Y forward, Z up (the map frame itself);
- ``"rep103"``: ROS REP-103, x forward, y left, z up, so the map frame is X = −y, Y = x, Z = z.

A ROS bag is read as REP-103 unless told otherwise (ROS's own convention), every other file as
the paper's (:func:`default_frame`).

:func:`map_from_input` composes both into the one matrix that takes input coordinates to the map.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._files import existing_input
from fuzzyterrain.errors import ScanFormatError, TransformNotFoundError
from fuzzyterrain.scan._suffixes import is_bag

__all__ = [
    "FRAMES",
    "PAPER_FROM_REP103",
    "ROTATION_TOLERANCE",
    "Frame",
    "axis_vector",
    "default_frame",
    "map_from_input",
    "read_transform",
    "rotation_from_quaternion",
    "validate_transform",
]

Frame = Literal["paper", "rep103"]
FRAMES: tuple[Frame, ...] = ("paper", "rep103")
"""Robot-frame conventions :func:`map_from_input` accepts."""

ROTATION_TOLERANCE = 1e-3
"""Largest ``|RᵀR − I|`` entry accepted for a rotation (text files hold rounded values)."""

PAPER_FROM_REP103: NDArray[np.float64] = np.array(
    [[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)
"""Takes REP-103 coordinates (x forward, y left, z up) to the paper's (X right, Y forward, Z up)."""
PAPER_FROM_REP103.setflags(write=False)


_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def validate_transform(matrix: ArrayLike, *, source: str = "<matrix>") -> NDArray[np.float64]:
    """Check a rigid 4 × 4 transform and return it with an exactly orthonormal rotation.

    Parameters
    ----------
    matrix : (4, 4) array_like of float
        ``[[R, t], [0, 0, 0, 1]]`` with ``R`` a rotation (``|RᵀR − I| <= 1e-3``, det > 0).
    source : str
        Named in error messages (the transform file, for instance).

    Returns
    -------
    (4, 4) float64
        The matrix with ``R`` replaced by the nearest rotation (polar decomposition).

    Raises
    ------
    ScanFormatError
        If the matrix is not 4 × 4, not finite, its last row is not ``0 0 0 1`` or ``R`` is not a
        rotation.
    """
    arr = np.asarray(matrix)
    if arr.shape != (4, 4) or arr.dtype.kind not in "fiu":
        msg = f"{source}: expected a real 4 x 4 transform, got {arr.dtype} {arr.shape}."
        raise ScanFormatError(msg)
    m = np.array(arr, dtype=np.float64)
    if not np.all(np.isfinite(m)):
        msg = f"{source}: expected a finite 4 x 4 transform, got non-finite entries."
        raise ScanFormatError(msg)
    if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-9):
        msg = f"{source}: expected the last row 0 0 0 1, got {m[3].tolist()}."
        raise ScanFormatError(msg)
    rot = m[:3, :3]
    err = float(np.abs(rot.T @ rot - np.eye(3)).max())
    if err > ROTATION_TOLERANCE or np.linalg.det(rot) <= 0.0:
        msg = (
            f"{source}: expected a rotation (|R^T R - I| <= {ROTATION_TOLERANCE}, det > 0) in the "
            f"upper-left 3 x 3, got |R^T R - I| = {err:.3g}, det = {np.linalg.det(rot):.3g}."
        )
        raise ScanFormatError(msg)
    u, _, vt = np.linalg.svd(rot)
    m[:3, :3] = u @ vt
    m.setflags(write=False)
    return m


def rotation_from_quaternion(
    q_wxyz: ArrayLike, *, source: str = "<quaternion>"
) -> NDArray[np.float64]:
    """The rotation matrix of a unit quaternion ``(w, x, y, z)``.

    Parameters
    ----------
    q_wxyz : (4,) array_like of float
        Scalar first, as in PCD's VIEWPOINT; ``|q|`` within ``1e-3`` of 1 (it is normalised).
    source : str
        Named in error messages.

    Returns
    -------
    (3, 3) float64
        ``R`` with ``v_rotated = R @ v``.

    Raises
    ------
    ScanFormatError
        If ``q`` is not 4 finite numbers of unit norm.
    """
    try:
        q = np.asarray(q_wxyz, dtype=np.float64)
    except (TypeError, ValueError):
        q = np.zeros(0)
    norm = float(np.linalg.norm(q)) if q.shape == (4,) else math.nan
    if not (math.isfinite(norm) and abs(norm - 1.0) <= ROTATION_TOLERANCE):
        msg = (
            f"{source}: expected a unit quaternion w x y z (norm within {ROTATION_TOLERANCE} of "
            f"1), got {q_wxyz!r}."
        )
        raise ScanFormatError(msg)
    w, x, y, z = q / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def read_transform(path: str | os.PathLike[str]) -> NDArray[np.float64]:
    """Read a 4 × 4 transform from a text file.

    Parameters
    ----------
    path : path-like
        Four lines of four numbers separated by spaces or commas; ``#`` starts a comment.

    Returns
    -------
    (4, 4) float64
        See :func:`validate_transform`.

    Raises
    ------
    TransformNotFoundError
        If the file does not exist (a ScanFormatError and a FileNotFoundError).
    ScanFormatError
        If it does not hold a valid rigid transform (the message names the file).
    """
    p = existing_input(Path(path), "Transform file", error=TransformNotFoundError)
    src = str(p)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        msg = f"Transform file {src!r} is not a readable text file ({exc})."
        raise ScanFormatError(msg) from exc
    rows = []
    for line in text.splitlines():
        tokens = line.split("#", 1)[0].replace(",", " ").split()
        if tokens:
            rows.append(tokens)
    if len(rows) != 4 or any(len(r) != 4 for r in rows):
        msg = (
            f"{src}: expected a 4 x 4 matrix (4 lines of 4 numbers), got "
            f"{len(rows)} line(s) of {sorted({len(r) for r in rows})} number(s)."
        )
        raise ScanFormatError(msg)
    try:
        values = [[float(v) for v in r] for r in rows]
    except ValueError as exc:
        msg = f"{src}: expected numbers in the 4 x 4 matrix, got {exc}."
        raise ScanFormatError(msg) from exc
    return validate_transform(values, source=src)


def default_frame(path: str | os.PathLike[str]) -> Frame:
    """The robot-frame convention a file is read in when none is given.

    Parameters
    ----------
    path : path-like
        The scan file (it is not opened).

    Returns
    -------
    {"paper", "rep103"}
        ``"rep103"`` for a ROS bag (``.bag .db3 .mcap`` or a folder, a ROS 2 bag): ROS messages
        are REP-103 by convention (x forward, y left, z up); ``"paper"`` for every other file.
    """
    return "rep103" if is_bag(path) else "paper"


def map_from_input(
    transform: str | os.PathLike[str] | ArrayLike | None = None, *, frame: Frame = "paper"
) -> NDArray[np.float64]:
    """The transform from a cloud's input frame to the map frame.

    Parameters
    ----------
    transform : path-like, (4, 4) array_like or None
        Input frame to robot frame (a file for :func:`read_transform`, or the matrix); None is the
        identity.
    frame : {"paper", "rep103"}
        Convention of the robot frame.

    Returns
    -------
    (4, 4) float64
        ``M`` such that ``p_map = M[:3, :3] @ p_input + M[:3, 3]``.
    """
    if frame not in FRAMES:
        msg = f"frame must be one of {list(FRAMES)}, got {frame!r}."
        raise ValueError(msg)
    if transform is None:
        robot = np.eye(4)
    elif isinstance(transform, str | os.PathLike):
        robot = read_transform(transform)
    else:
        robot = validate_transform(transform)
    out = PAPER_FROM_REP103 @ robot if frame == "rep103" else np.array(robot)
    out.setflags(write=False)
    return out


def axis_vector(spec: str | ArrayLike) -> NDArray[np.float64]:
    """A unit rotation axis from ``"x" | "y" | "z"``, ``"AX,AY,AZ"`` or a 3-vector.

    Returns
    -------
    (3,) float64
        The normalised axis.

    Raises
    ------
    ValueError
        If ``spec`` is none of these or the vector is zero or not finite.
    """
    if isinstance(spec, str):
        key = spec.strip().lower()
        if key in _AXES:
            return np.array(_AXES[key])
        try:
            vec = np.array([float(v) for v in key.split(",")])
        except ValueError:
            vec = np.zeros(0)
        if vec.shape != (3,):
            msg = f"rotation_axis must be one of ['x', 'y', 'z'] or 'AX,AY,AZ', got {spec!r}."
            raise ValueError(msg)
    else:
        raw = np.asarray(spec)
        if raw.dtype.kind not in "fiu":  # bool, complex, str, object: no axis
            msg = f"rotation_axis must be a real 3-vector, got {raw.dtype} values {spec!r}."
            raise ValueError(msg)
        vec = raw.astype(np.float64)
    finite = vec.shape == (3,) and bool(np.all(np.isfinite(vec)))
    norm = math.hypot(*vec.tolist()) if finite else 0.0  # no overflow for finite components
    if not finite or norm < 1e-9:
        msg = f"rotation_axis must be a finite non-zero 3-vector, got {spec!r}."
        raise ValueError(msg)
    return np.asarray(vec / norm)
