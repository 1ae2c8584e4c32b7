"""The header of the message a cloud came from: its ROS frame and its time stamp.

A point cloud read from a ROS bag keeps the ``header`` of its ``sensor_msgs/PointCloud2`` message:
``frame_id`` (the frame its points are in, e.g. ``os_sensor``) and ``stamp`` (when they were
measured). The map records the stamp, and names its frame after ``frame_id`` when it is in that
frame's axes and origin (:func:`~fuzzyterrain.mapping.frame.frame_of`), so a GridMap written from
it lands on the scan in ROS tools.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MAX_STAMP_NS", "MessageHeader", "check_stamp_ns", "is_tf2_frame_name", "tf2_frame_name"]

MAX_STAMP_NS = 2**31 * 10**9
"""Stamps are below this (``builtin_interfaces/Time``'s int32 seconds), nanoseconds."""


def check_stamp_ns(value: object, name: str = "stamp_ns") -> int:
    """``value`` as an int if it is an integer in ``[0, MAX_STAMP_NS)`` (nanoseconds since the
    epoch), else ``TypeError`` / ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        msg = f"{name} must be an int (nanoseconds since the epoch), got {value!r}."
        raise TypeError(msg)
    if not 0 <= int(value) < MAX_STAMP_NS:
        msg = f"{name} must be in [0, 2**31 · 1e9) ns, got {value}."
        raise ValueError(msg)
    return int(value)


def is_tf2_frame_name(name: str) -> bool:
    """Whether tf2 accepts ``name`` as a frame: not empty, no leading ``/``, no whitespace."""
    return bool(name) and not name.startswith("/") and not any(ch.isspace() for ch in name)


def tf2_frame_name(frame_id: str) -> str | None:
    """``frame_id`` as tf2 names frames (a leading ``/`` of ROS 1 dropped), or ``None`` if it
    names none (empty, or with whitespace)."""
    name = frame_id.lstrip("/")
    return name if is_tf2_frame_name(name) else None


@dataclass(frozen=True, slots=True)
class MessageHeader:
    """``std_msgs/Header`` of the message a cloud was read from.

    Parameters
    ----------
    frame_id : str
        The message's ``header.frame_id``, as written (possibly empty).
    stamp_ns : int or None
        The message's ``header.stamp``, nanoseconds since the epoch; None when it is outside
        ``[0, MAX_STAMP_NS)`` (before 1970, or past 2038, which a ROS 2 ``Time`` cannot hold).

    Raises
    ------
    TypeError
        If ``frame_id`` is not a str or ``stamp_ns`` not an int or None.
    ValueError
        If ``stamp_ns`` is negative or beyond :data:`MAX_STAMP_NS`.
    """

    frame_id: str
    stamp_ns: int | None

    def __post_init__(self) -> None:
        if not isinstance(self.frame_id, str):
            msg = f"frame_id must be a str, got {type(self.frame_id).__name__}."
            raise TypeError(msg)
        if self.stamp_ns is not None:
            object.__setattr__(self, "stamp_ns", check_stamp_ns(self.stamp_ns))
