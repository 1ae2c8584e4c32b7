"""The header of a bag message a cloud keeps: its frame and stamp, checked at the boundary."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.header import MAX_STAMP_NS, MessageHeader, check_stamp_ns, tf2_frame_name


def test_message_header__keeps_its_values_and_checks_them() -> None:
    h = MessageHeader("os_sensor", np.int64(1_700_000_000_123_456_789))
    assert h.frame_id == "os_sensor" and h.stamp_ns == 1_700_000_000_123_456_789
    assert type(h.stamp_ns) is int
    assert MessageHeader("", None).stamp_ns is None  # a stamp a ROS 2 Time cannot hold
    with pytest.raises(TypeError, match="frame_id must be a str, got NoneType"):
        MessageHeader(None, 0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"stamp_ns must be an int \(nanoseconds since the epoch\)"):
        MessageHeader("a", 1.5)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="stamp_ns must be an int"):
        MessageHeader("a", True)
    with pytest.raises(ValueError, match=r"stamp_ns must be in \[0, 2\*\*31 · 1e9\) ns, got -1"):
        MessageHeader("a", -1)
    assert check_stamp_ns(MAX_STAMP_NS - 1) == MAX_STAMP_NS - 1
    with pytest.raises(ValueError, match="stamp_ns must be in"):
        check_stamp_ns(MAX_STAMP_NS)


@pytest.mark.parametrize(
    ("frame_id", "name"),
    [("os_sensor", "os_sensor"), ("/velodyne", "velodyne"), ("", None), ("/", None), ("a b", None)],
)
def test_tf2_frame_name__drops_ros1_slash_and_refuses_no_name(
    frame_id: str, name: str | None
) -> None:
    assert tf2_frame_name(frame_id) == name


def test_point_cloud__header_is_a_message_header_or_none() -> None:
    pts = np.array([[1.0, 2.0, 0.0], [2.0, 2.0, 0.0], [1.0, 3.0, 0.0]])
    assert PointCloud(pts).header is None
    assert PointCloud(pts, header=MessageHeader("s", 5)).header == MessageHeader("s", 5)
    with pytest.raises(TypeError, match=r"header must be a MessageHeader or None, got \('s', 5\)"):
        PointCloud(pts, header=("s", 5))  # type: ignore[arg-type]
