"""ROS 1 (``.bag``) and ROS 2 (directory, ``.db3``, ``.mcap``) bags through rosbags.

One ``sensor_msgs/PointCloud2`` message is read: on ``topic`` (default: the bag's only
PointCloud2 topic), the ``index``-th message (default 0) or the first at or after ``time_s``
seconds from the bag's start (as ``rosbag play -s`` / ``ros2 bag play --start-offset`` count).
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Callable
from pathlib import Path

from fuzzyterrain._checks import integer
from fuzzyterrain._files import checked_path, existing_input
from fuzzyterrain._text import counted
from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.header import MAX_STAMP_NS, MessageHeader
from fuzzyterrain.scan.readers._common import decoding, make_cloud, require
from fuzzyterrain.scan.readers.pointcloud2 import pointcloud2_xyz

__all__ = ["POINTCLOUD2", "pointcloud2_topics", "read_bag"]

logger = logging.getLogger(__name__)

POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
"""Message type read from bags (rosbags spells ROS 1 types the same way)."""


def _bag_path(path: str | os.PathLike[str]) -> Path:
    return existing_input(checked_path("path", path), "Bag", folder=True)


def pointcloud2_topics(path: str | os.PathLike[str]) -> dict[str, int]:
    """PointCloud2 topics of a bag and their message counts."""
    p = _bag_path(path)
    require("rosbags", package="rosbags", what="ROS bags")
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    with (
        decoding(str(p), "ROS bag"),
        AnyReader([p], default_typestore=get_typestore(Stores.LATEST)) as reader,
    ):
        topics: dict[str, int] = {}
        for conn in reader.connections:
            if conn.msgtype == POINTCLOUD2:
                topics[conn.topic] = topics.get(conn.topic, 0) + int(conn.msgcount)
    return topics


def read_bag(
    path: str | os.PathLike[str],
    *,
    topic: str | None = None,
    index: int | None = None,
    time_s: float | None = None,
    progress: Callable[[int, int, str], None] | None = None,
) -> PointCloud:
    """Read one PointCloud2 message of a ROS 1 or ROS 2 bag.

    Parameters
    ----------
    path : path-like
        ROS 1 ``.bag`` file, ROS 2 bag directory, or ROS 2 ``.db3`` / ``.mcap`` storage file.
    topic : str, optional
        PointCloud2 topic; may be omitted when the bag has exactly one.
    index : int, optional
        0-based message number on the topic (default 0). Exclusive with ``time_s``.
    time_s : float, optional
        Take the first message at or after this many seconds from the bag's start.
    progress : callable ``(done, total, label)``, optional
        Called for every message read on the way to the chosen one (for a progress bar).

    Returns
    -------
    PointCloud
        In the message's frame (``header.frame_id``), sensor at the origin, rotation axis z;
        organized ``(height, width)`` when ``height > 1``; the message's ``header`` (frame and
        stamp, :class:`~fuzzyterrain.scan.header.MessageHeader`); no pose: it is not in the map
        frame (to map a bag read it with :func:`~fuzzyterrain.scan.readers.read_point_cloud` or
        :func:`fuzzyterrain.read`, which turn REP-103 to the map's axes by default).

    Raises
    ------
    FileNotFoundError
        If the bag does not exist.
    TypeError
        If ``index`` is not an integer.
    ValueError
        If both ``index`` and ``time_s`` are given, or either is negative.
    ScanFormatError
        If the bag is unreadable, has no such topic or message, or the message is malformed.
    """
    p = _bag_path(path)
    src = str(p)
    if index is not None and time_s is not None:
        msg = f"give a message index or a time, not both (got index={index}, time_s={time_s})."
        raise ValueError(msg)
    if index is not None:
        index = integer("index", index, lo=0)
    if time_s is not None and not (math.isfinite(time_s) and time_s >= 0.0):
        msg = f"time_s must be a finite number of seconds >= 0, got {time_s!r}."
        raise ValueError(msg)
    require("rosbags", package="rosbags", what="ROS bags")
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    with (
        decoding(src, "ROS bag"),
        AnyReader([p], default_typestore=get_typestore(Stores.LATEST)) as reader,
    ):
        clouds = sorted({c.topic for c in reader.connections if c.msgtype == POINTCLOUD2})
        if topic is None:
            if len(clouds) != 1:
                others = sorted({f"{c.topic} ({c.msgtype})" for c in reader.connections})
                if not clouds:
                    msg = (
                        f"{src}: expected a {POINTCLOUD2} topic, found none "
                        f"(the bag has {others or 'no topic'})."
                    )
                else:
                    msg = (
                        f"{src}: expected one {POINTCLOUD2} topic, got {len(clouds)}: "
                        f"{clouds}; choose one by its topic (topic)."
                    )
                raise ScanFormatError(msg)
            topic = clouds[0]
        elif topic not in clouds:
            msg = f"{src}: topic {topic!r} is not a PointCloud2 topic; must be one of {clouds}."
            raise ScanFormatError(msg)
        conns = [c for c in reader.connections if c.topic == topic and c.msgtype == POINTCLOUD2]
        start = None if time_s is None else reader.start_time + round(time_s * 1e9)
        skip = index or 0
        found = None
        for n, (conn, stamp_ns, raw) in enumerate(reader.messages(connections=conns, start=start)):
            if progress is not None:
                progress(n + 1, skip + 1, f"reading {topic}")
            if n == skip:
                found = (conn, stamp_ns, raw)
                break
        if found is None:
            total = sum(c.msgcount for c in conns)
            count = counted(total, "message")
            if time_s is not None:
                span_s = (reader.end_time - reader.start_time) * 1e-9
                where = f"at or after {time_s:g} s"
                count += f"; the bag spans 0 ... {span_s:.3f} s from its start (time_s)"
            else:
                where, count = f"number {skip}", count + (", numbered from 0" if total else "")
            msg = f"{src}: topic {topic!r} has no message {where} (it has {count})."
            raise ScanFormatError(msg)
        conn, stamp_ns, raw = found
        message = reader.deserialize(raw, conn.msgtype)
        label = f"{src}[{topic} @ {stamp_ns * 1e-9:.3f} s]"
        xyz, grid = pointcloud2_xyz(message, source=label)
        header = _header(message, label)
    cloud = make_cloud(xyz, source=label, grid_shape=grid, header=header)
    logger.info(
        "%s: PointCloud2 in frame %r, %d points, %s.",
        label,
        header.frame_id,
        len(xyz),
        cloud.layout,
    )
    return cloud


def _header(message: object, label: str) -> MessageHeader:
    """The ``std_msgs/Header`` of a deserialized PointCloud2 (ROS 1 stamps read as ROS 2's); a
    stamp outside ``[0, MAX_STAMP_NS)`` is not kept (logged): it is metadata, not the data."""
    header = getattr(message, "header", None)
    stamp = getattr(header, "stamp", None)
    try:
        ns = int(stamp.sec) * 10**9 + int(stamp.nanosec)  # type: ignore[union-attr]
        kept = 0 <= ns < MAX_STAMP_NS
        if not kept:
            logger.info("%s: header.stamp %d ns is outside [0, 2**31 s): not recorded.", label, ns)
        return MessageHeader(header.frame_id, ns if kept else None)  # type: ignore[union-attr]
    except (AttributeError, TypeError, ValueError) as exc:
        msg = f"{label}: the message's header is malformed ({exc})."
        raise ScanFormatError(msg) from None
