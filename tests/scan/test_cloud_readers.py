"""Golden round trips: files written by each format's own library, read back by our readers."""

from __future__ import annotations

import warnings
from pathlib import Path
from types import ModuleType, SimpleNamespace

import numpy as np
import pytest

from fuzzyterrain.errors import InputWarning, ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.pose import PAPER_FROM_REP103
from fuzzyterrain.scan.readers import (
    CLOUD_SUFFIXES,
    pointcloud2_topics,
    pointcloud2_xyz,
    read_pcd,
    read_point_cloud,
)

ROWS, COLS = 4, 6  # cloud_writers.ROWS, COLS
GRID = (ROWS, COLS)
ATOL = 1e-6  # float32 storage of float32-exact samples


def _check(cloud: PointCloud, xyz: np.ndarray, grid: tuple[int, int] | None, atol: float) -> None:
    assert cloud.grid_shape == grid
    expected = xyz if grid is not None else xyz[~np.isnan(xyz[:, 0])]
    np.testing.assert_allclose(cloud.xyz_m, expected, atol=atol, equal_nan=True)
    assert cloud.source.startswith(str(Path(cloud.source.split("[")[0])))


@pytest.mark.parametrize("encoding", ["ascii", "binary", "binary_compressed"])
@pytest.mark.parametrize("grid", [GRID, None])
def test_pcd__round_trip(
    writers: ModuleType, tmp_path: Path, encoding: str, grid: tuple[int, int] | None
) -> None:
    xyz = writers.sample_xyz(organized=grid is not None)
    path = writers.write_pcd(tmp_path / "c.pcd", xyz, encoding=encoding, grid=grid)
    _check(read_point_cloud(path), xyz, grid, ATOL)


@pytest.mark.parametrize("encoding", ["ascii", "binary", "binary_compressed"])
def test_pcd__files_written_by_pypcd4(writers: ModuleType, tmp_path: Path, encoding: str) -> None:
    pytest.importorskip("pypcd4", reason="pypcd4 (an independent PCD writer) is not installed")
    xyz = writers.sample_xyz()
    _check(
        read_pcd(writers.write_pcd_pypcd4(tmp_path / "p.pcd", xyz, encoding=encoding)),
        xyz,
        None,
        1e-5,
    )


def test_pcd__viewpoint_is_the_scanner_origin(writers: ModuleType, tmp_path: Path) -> None:
    path = writers.write_pcd(tmp_path / "v.pcd", writers.sample_xyz(), viewpoint="1 2 3 1 0 0 0")
    np.testing.assert_array_equal(read_pcd(path).origin_m, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(read_pcd(path).rotation_axis, [0.0, 0.0, 1.0])


@pytest.mark.parametrize(
    ("quaternion", "axis"),
    [
        ("0.7071068 0.7071068 0 0", [0.0, -1.0, 0.0]),  # +90° about x: sensor z -> -y
        ("0.7071068 0 0.7071068 0", [1.0, 0.0, 0.0]),  # +90° about y: sensor z -> +x
        ("0 0 0 1", [0.0, 0.0, 1.0]),  # 180° about z
        ("-1 0 0 0", [0.0, 0.0, 1.0]),  # -q is the same rotation
    ],
)
def test_pcd__viewpoint_rotation_turns_the_rotation_axis(
    writers: ModuleType, tmp_path: Path, quaternion: str, axis: list[float]
) -> None:
    """VIEWPOINT is the sensor pose in the cloud frame: the sensor's z axis is R(q) e_z."""
    xyz = writers.sample_xyz()
    path = writers.write_pcd(tmp_path / "v.pcd", xyz, viewpoint=f"1 2 3 {quaternion}")
    raw = read_pcd(path)
    np.testing.assert_array_equal(raw.origin_m, [1.0, 2.0, 3.0])  # the translation as it is
    np.testing.assert_allclose(raw.rotation_axis, axis, atol=1e-6)
    np.testing.assert_allclose(raw.xyz_m, xyz, atol=ATOL)  # points stay in the cloud frame
    cloud = read_point_cloud(path)  # the map frame: centred at the scanner, axes of the file
    np.testing.assert_array_equal(cloud.origin_m, 0.0)
    np.testing.assert_array_equal(cloud.xyz_m, raw.xyz_m - [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(cloud.rotation_axis, raw.rotation_axis)
    moved = read_point_cloud(path, rotation_axis="x")  # an explicit axis (input frame) wins
    np.testing.assert_array_equal(moved.rotation_axis, [1.0, 0.0, 0.0])


@pytest.mark.parametrize("text", [True, False])
def test_ply__round_trip(writers: ModuleType, tmp_path: Path, text: bool) -> None:
    xyz = writers.sample_xyz()
    _check(read_point_cloud(writers.write_ply(tmp_path / "c.ply", xyz, text=text)), xyz, None, ATOL)


@pytest.mark.parametrize("suffix", [".las", ".laz"])
def test_las__round_trip(writers: ModuleType, tmp_path: Path, suffix: str) -> None:
    xyz = writers.sample_xyz()
    _check(read_point_cloud(writers.write_las(tmp_path / f"c{suffix}", xyz)), xyz, None, 5e-4)


@pytest.mark.parametrize("grid", [GRID, None])
def test_e57__round_trip(writers: ModuleType, tmp_path: Path, grid: tuple[int, int] | None) -> None:
    xyz = writers.sample_xyz(organized=grid is not None)
    _check(
        read_point_cloud(writers.write_e57(tmp_path / "c.e57", xyz, grid=grid)), xyz, grid, 1e-12
    )


@pytest.mark.parametrize(
    ("name", "header"), [("c.xyz", None), ("c.txt", "# x y z"), ("c.csv", "X,Y,Z")]
)
def test_text__round_trip(
    writers: ModuleType, tmp_path: Path, name: str, header: str | None
) -> None:
    xyz = writers.sample_xyz()
    _check(
        read_point_cloud(writers.write_text(tmp_path / name, xyz, header=header)), xyz, None, 1e-6
    )


def test_text__named_columns_in_any_order(tmp_path: Path) -> None:
    path = tmp_path / "c.csv"
    path.write_text("intensity;Z;x;y\n7;3;1;2\n8;6;4;5\n")
    np.testing.assert_array_equal(read_point_cloud(path).xyz_m, [[1, 2, 3], [4, 5, 6]])


@pytest.mark.parametrize("header", ["intensity,Z,x,y", '"intensity","Z","x","y"', "_i,Z,x,y"])
def test_text__byte_order_mark_before_the_header(tmp_path: Path, header: str) -> None:
    path = tmp_path / "c.csv"
    path.write_text(f"{header}\n7,3,1,2\n8,6,4,5\n", encoding="utf-8-sig")  # Excel's CSV UTF-8
    assert path.read_bytes().startswith(b"\xef\xbb\xbf")
    np.testing.assert_array_equal(read_point_cloud(path).xyz_m, [[1, 2, 3], [4, 5, 6]])


def test_text__byte_order_mark_before_numbers(tmp_path: Path) -> None:
    path = tmp_path / "c.xyz"
    path.write_text("1 2 3\n4 5 6\n", encoding="utf-8-sig")
    np.testing.assert_array_equal(read_point_cloud(path).xyz_m, [[1, 2, 3], [4, 5, 6]])


def test_text__first_line_of_numbers_is_a_point(tmp_path: Path) -> None:
    path = tmp_path / "c.xyz"
    path.write_text("1e3 -2 +.5\n4 5 6\n")
    np.testing.assert_array_equal(read_point_cloud(path).xyz_m, [[1000, -2, 0.5], [4, 5, 6]])


def test_npy__shapes(writers: ModuleType, tmp_path: Path) -> None:
    xyz = writers.sample_xyz(organized=True)
    np.save(tmp_path / "o.npy", xyz.reshape(ROWS, COLS, 3))
    _check(read_point_cloud(tmp_path / "o.npy"), xyz, GRID, 0.0)
    np.save(tmp_path / "u.npy", xyz.astype(np.float32))
    _check(read_point_cloud(tmp_path / "u.npy"), xyz, None, 0.0)
    rec = np.zeros(len(xyz), dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"), ("i", "u1")])
    rec["x"], rec["y"], rec["z"] = xyz.T
    np.save(tmp_path / "s.npy", rec)
    _check(read_point_cloud(tmp_path / "s.npy"), xyz, None, 0.0)
    np.save(tmp_path / "g.npy", rec.reshape(ROWS, COLS))
    _check(read_point_cloud(tmp_path / "g.npy"), xyz, GRID, 0.0)


@pytest.mark.parametrize(
    ("ros1", "mcap", "big_endian"),
    [(True, False, False), (False, False, False), (False, True, True)],
)
def test_bag__round_trip_keeps_rows_and_columns(
    writers: ModuleType, tmp_path: Path, ros1: bool, mcap: bool, big_endian: bool
) -> None:
    first, second = writers.sample_xyz(organized=True), writers.sample_xyz(organized=True, seed=8)
    name = "b.bag" if ros1 else "b2"
    path = writers.write_bag(
        tmp_path / name, [first, second], ros1=ros1, grid=GRID, mcap=mcap, big_endian=big_endian
    )
    _check(read_point_cloud(path, frame="paper"), first, GRID, ATOL)  # the file's axes
    _check(read_point_cloud(path, index=1, frame="paper"), second, GRID, ATOL)
    _check(read_point_cloud(path, time_s=0.5, frame="paper"), second, GRID, ATOL)  # at 1 s, 2 s
    cloud = read_point_cloud(path, topic="/points", time_s=0.0)
    assert cloud.source.endswith("[/points @ 1.000 s]")
    assert pointcloud2_topics(path) == {"/points": 2}


def test_bag__ros2_storage_file_directly(writers: ModuleType, tmp_path: Path) -> None:
    xyz = writers.sample_xyz()
    for mcap, suffix in ((False, ".db3"), (True, ".mcap")):
        folder = writers.write_bag(tmp_path / f"b{suffix[1:]}", [xyz], ros1=False, mcap=mcap)
        _check(read_point_cloud(next(folder.glob(f"*{suffix}")), frame="paper"), xyz, None, ATOL)


@pytest.mark.parametrize("name", ["b.bag", "b2"])
def test_bag__read_as_rep103_unless_told(writers: ModuleType, tmp_path: Path, name: str) -> None:
    # ROS messages are REP-103 (x forward, y left, z up): the map's X right = -y, Y forward = x
    xyz = writers.sample_xyz()
    path = writers.write_bag(tmp_path / name, [xyz], ros1=name.endswith(".bag"))
    cloud = read_point_cloud(path)
    turned = np.column_stack([-xyz[:, 1], xyz[:, 0], xyz[:, 2]])
    _check(cloud, turned, None, ATOL)
    assert cloud.pose.convention == "rep103"
    np.testing.assert_array_equal(cloud.pose.map_from_input[:3, :3], PAPER_FROM_REP103[:3, :3])
    np.testing.assert_array_equal(cloud.rotation_axis, [0.0, 0.0, 1.0])  # z stays z
    assert read_point_cloud(path, frame="paper").pose.convention == "paper"
    # every other format keeps the paper's convention by default
    other = read_point_cloud(writers.write_ply(tmp_path / "c.ply", xyz))
    assert other.pose.convention == "paper"
    _check(other, xyz, None, ATOL)


@pytest.mark.parametrize("name", ["b.bag", "b2"])
def test_bag__the_message_header_is_kept(writers: ModuleType, tmp_path: Path, name: str) -> None:
    """The chosen message's ``header.frame_id`` and ``header.stamp`` (not its record time, 2 s),
    also through a transform, which moves the points and not the header."""
    from fuzzyterrain.scan.header import MessageHeader
    from fuzzyterrain.scan.readers import read_bag

    xyz = writers.sample_xyz()
    path = writers.write_bag(tmp_path / name, [xyz, xyz], ros1=name == "b.bag", frame_id="/velo")
    want = MessageHeader("/velo", 101 * 10**9 + 250_000_007)  # message 1, as written
    assert read_bag(path, index=1).header == want
    assert read_point_cloud(path, index=1).header == want
    moved = read_point_cloud(
        path, index=1, transform=np.diag([1.0, 1.0, 1.0, 1.0]), origin_m=[1, 0, 0]
    )
    assert moved.header == want and moved.pose is not None and moved.pose.transformed
    assert read_point_cloud(writers.write_ply(tmp_path / "c.ply", xyz)).header is None


def test_bag__a_stamp_a_ros2_time_cannot_hold_is_not_kept(
    writers: ModuleType, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """Was (in review): a negative stamp (legal: ``Time.sec`` is an int32) refused the whole
    message as malformed. The points are read; the stamp is left out and logged."""
    from fuzzyterrain.scan.readers import read_bag

    xyz = writers.sample_xyz()
    path = writers.write_bag(tmp_path / "b2", [xyz], ros1=False, stamps_ns=[-5 * 10**9 + 7])
    with caplog.at_level("INFO", logger="fuzzyterrain"):
        cloud = read_bag(path)
    assert cloud.header is not None and cloud.header.stamp_ns is None
    assert cloud.header.frame_id == "sensor" and cloud.n_points == xyz.shape[0]
    assert "header.stamp -4999999993 ns is outside [0, 2**31 s): not recorded." in caplog.text


def _message(writers: ModuleType, **overrides: object) -> SimpleNamespace:
    msg = writers.pointcloud2("ROS2_HUMBLE", writers.sample_xyz(), None)
    fields = {k: getattr(msg, k) for k in ("height", "width", "fields", "point_step")}
    fields.update(row_step=msg.row_step, data=msg.data, is_bigendian=False)  # type: ignore[attr-defined]
    fields.update(overrides)
    return SimpleNamespace(**fields)


def test_pointcloud2_xyz__bytes_data_and_padding(writers: ModuleType) -> None:
    msg = _message(writers)
    msg.data = bytes(msg.data)
    xyz, grid = pointcloud2_xyz(msg)
    np.testing.assert_allclose(xyz, writers.sample_xyz(), atol=ATOL)
    assert grid is None


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"fields": []}, r"expected PointCloud2 fields x, y, z, got \[\]"),
        ({"width": 0}, "at least one point"),
        ({"point_step": 0}, "point_step > 0"),
        ({"row_step": 10}, "row_step >= width"),
        ({"data": np.zeros(10, np.uint8)}, "data holds 10 bytes, the layout needs"),
        ({"height": -1}, "height must be a non-negative integer, got -1"),
        ({"point_step": 4}, "does not fit in point_step 4"),
    ],
)
def test_pointcloud2_xyz__rejects(
    writers: ModuleType, overrides: dict[str, object], match: str
) -> None:
    with pytest.raises(ScanFormatError, match=rf"<PointCloud2>: .*{match}"):
        pointcloud2_xyz(_message(writers, **overrides))


def test_pointcloud2_xyz__unknown_datatype(writers: ModuleType) -> None:
    msg = _message(writers)
    msg.fields = [
        SimpleNamespace(name=f.name, offset=f.offset, datatype=9, count=1) for f in msg.fields
    ]
    with pytest.raises(ScanFormatError, match=r"unknown PointField datatype 9; expected one of"):
        pointcloud2_xyz(msg)


def test_read_point_cloud__transform_frame_axis_and_filters(tmp_path: Path) -> None:
    xyz = np.array([[1.0, 0.0, -0.5], [0.2, 0.0, 0.0], [3.0, 1.0, 4.0], [2.0, -2.0, -0.4]])
    np.save(tmp_path / "c.npy", xyz)
    tf = tmp_path / "t.txt"
    tf.write_text("1 0 0 0.5\n0 1 0 0\n0 0 1 0.6\n0 0 0 1\n")  # sensor 0.5 m ahead, 0.6 m up
    cloud = read_point_cloud(
        tmp_path / "c.npy",
        transform=tf,
        frame="rep103",
        rotation_axis="x",
        min_range_m=0.5,
        max_height_m=2.0,
        resolution_rad=(0.01, 0.02),
    )
    robot = xyz[[0, 3]] + [0.5, 0.0, 0.6]
    np.testing.assert_allclose(cloud.xyz_m, np.stack([-robot[:, 1], robot[:, 0], robot[:, 2]], 1))
    np.testing.assert_allclose(cloud.origin_m, [0.0, 0.5, 0.6])
    np.testing.assert_allclose(cloud.rotation_axis, [0.0, 1.0, 0.0])  # sensor x = forward = Y
    assert cloud.resolution_rad == (0.01, 0.02)


def test_read_point_cloud__origin_override(writers: ModuleType, tmp_path: Path) -> None:
    np.save(tmp_path / "c.npy", writers.sample_xyz())
    cloud = read_point_cloud(tmp_path / "c.npy", origin_m=(1, 2, 3), rotation_axis=(0, 1, 1))
    np.testing.assert_array_equal(cloud.origin_m, 0.0)  # the map frame is centred at it
    np.testing.assert_array_equal(cloud.xyz_m, writers.sample_xyz() - [1.0, 2.0, 3.0])
    np.testing.assert_allclose(cloud.rotation_axis, [0.0, 2**-0.5, 2**-0.5])


def test_read_point_cloud__suffix_is_case_insensitive(writers: ModuleType, tmp_path: Path) -> None:
    xyz = writers.sample_xyz()
    _check(read_point_cloud(writers.write_ply(tmp_path / "C.PLY", xyz)), xyz, None, ATOL)
    assert ".pcd" in CLOUD_SUFFIXES and ".bag" in CLOUD_SUFFIXES


@pytest.mark.parametrize("encoding", ["ascii", "binary"])
def test_pcd__multi_count_and_padding_fields(tmp_path: Path, encoding: str) -> None:
    header = (
        "VERSION .7\nFIELDS rgb x y z _\nSIZE 1 4 4 8 1\nTYPE U F F F U\nCOUNT 3 1 1 1 2\n"
        f"WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA {encoding}\n"
    )
    xyz = np.array([[1.5, -2.0, 3.25], [4.0, 5.0, -6.5]])
    if encoding == "ascii":
        body = b"1 2 3 1.5 -2 3.25 0 0\n\t4 5 6  4 5 -6.5 0 0 \n"
    else:
        rec = np.zeros(
            2, [("rgb", "u1", (3,)), ("x", "<f4"), ("y", "<f4"), ("z", "<f8"), ("_", "u1", (2,))]
        )
        rec["x"], rec["y"], rec["z"] = xyz.T
        body = rec.tobytes()
    path = tmp_path / "m.pcd"
    path.write_bytes(header.encode() + body)
    np.testing.assert_array_equal(read_pcd(path).xyz_m, xyz)


def test_bag__progress_callback_counts_messages(writers: ModuleType, tmp_path: Path) -> None:
    clouds = [writers.sample_xyz(seed=s) for s in range(3)]
    path = writers.write_bag(tmp_path / "p", clouds, ros1=False)
    calls: list[tuple[int, int, str]] = []
    read_point_cloud(path, index=2, progress=lambda d, t, label: calls.append((d, t, label)))
    assert [c[:2] for c in calls] == [(1, 3), (2, 3), (3, 3)]
    assert calls[0][2] == "reading /points"


def test_las__progress_callback_reports_points(writers: ModuleType, tmp_path: Path) -> None:
    xyz = writers.sample_xyz()
    path = writers.write_las(tmp_path / "p.las", xyz)
    calls: list[tuple[int, int, str]] = []
    cloud = read_point_cloud(path, progress=lambda d, t, label: calls.append((d, t, label)))
    assert calls[-1][:2] == (len(xyz), len(xyz)) == (cloud.n_points, cloud.n_points)
    assert calls[-1][2] == "reading p.las"


@pytest.mark.parametrize("grid", [GRID, None])
def test_read_point_cloud__zero_filled_returns_are_no_returns(
    writers: ModuleType,
    tmp_path: Path,
    grid: tuple[int, int] | None,
    caplog: pytest.LogCaptureFixture,
) -> None:
    """Drivers fill missing returns with (0, 0, 0); they were counted as finite points (a husky
    copy with zeros for NaN: "131072 points (131072 finite)", RMSE over 123,823 raw points
    49.64 cm instead of 57,950 and 19.02 cm). A point with one zero coordinate stays."""
    xyz = writers.sample_xyz(organized=grid is not None)
    filled = xyz.copy()
    filled[[3, 10, 17]] = 0.0
    filled[5, 0] = 0.0  # x = 0 alone is a return
    expected = filled.copy()
    expected[[3, 10, 17]] = np.nan
    path = writers.write_pcd(tmp_path / "z.pcd", filled, encoding="binary", grid=grid)
    with caplog.at_level("INFO", logger="fuzzyterrain"):
        cloud = read_point_cloud(path)
    _check(cloud, expected, grid, ATOL)
    assert cloud.n_valid == xyz.shape[0] - 3
    assert "3 points at exactly (0, 0, 0) taken as no-returns" in caplog.text
    with pytest.raises(ScanFormatError, match=r"every point is at \(0, 0, 0\): a zero-filled"):
        read_point_cloud(writers.write_pcd(tmp_path / "all.pcd", np.zeros((6, 3)), grid=None))
    # a registered cloud whose scanner stood elsewhere keeps a point at (0, 0, 0)
    registered = writers.write_pcd(tmp_path / "r.pcd", filled, viewpoint="5 5 1.5 1 0 0 0")
    assert read_point_cloud(registered).n_valid == np.isfinite(filled).all(axis=1).sum()
    assert read_point_cloud(path, origin_m=(5.0, 5.0, 1.5)).n_valid == cloud.n_valid + 3


def test_read_point_cloud__a_resolution_coarser_than_any_lidar_warns(
    writers: ModuleType, tmp_path: Path
) -> None:
    """Was: (0.681, 0.352) rad, husky's degrees given as radians, read silently, and the map
    failed later with "2 of the 5 sub-sampled points …; raise p"."""
    path = writers.write_pcd(tmp_path / "c.pcd", writers.sample_xyz(), encoding="binary")
    with pytest.warns(InputWarning, match=r"is \(39, 20\.2\) degrees, coarser than 10 degrees"):
        read_point_cloud(path, resolution_rad=(0.681, 0.352))
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)
        read_point_cloud(path, resolution_rad=(0.0061, 0.0061))  # 0.35 degrees: no warning


def test_bag__the_log_line_names_the_layout_in_words(
    writers: ModuleType, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """Was ``grid None.`` / ``grid (4, 6).``: Python reprs in a user's log."""
    flat = writers.write_bag(tmp_path / "f.bag", [writers.sample_xyz()], ros1=True)
    grid = writers.write_bag(
        tmp_path / "g.bag", [writers.sample_xyz(organized=True)], ros1=True, grid=GRID
    )
    with caplog.at_level("INFO", logger="fuzzyterrain.scan.readers.rosbag"):
        read_point_cloud(flat)
        read_point_cloud(grid)
    lines = [r.getMessage() for r in caplog.records if "PointCloud2 in frame" in r.getMessage()]
    assert lines[0].endswith(f"PointCloud2 in frame 'sensor', {ROWS * COLS} points, unorganized.")
    assert lines[1].endswith(f"points, organized {ROWS} x {COLS}.")


@pytest.mark.parametrize("suffix", [".xyz", ".npy"])
def test_read_point_cloud__dropped_rows_are_counted(
    tmp_path: Path, suffix: str, caplog: pytest.LogCaptureFixture
) -> None:
    """Was silent: 1,000 rows with 3 NaN or infinite read as "997 points (997 finite)" (a new
    user's trial). An unorganized cloud drops them and the reader says how many; a cloud
    without such rows says nothing of it."""
    xyz = np.random.default_rng(0).uniform(-5.0, 5.0, (1000, 3))
    bad = xyz.copy()
    bad[3] = np.nan
    bad[10, 2], bad[20, 0] = np.inf, -np.inf
    for name, data in (("bad", bad), ("good", xyz)):
        path = tmp_path / f"{name}{suffix}"
        np.savetxt(path, data) if suffix == ".xyz" else np.save(path, data)
    with caplog.at_level("INFO", logger="fuzzyterrain"):
        cloud = read_point_cloud(tmp_path / f"bad{suffix}")
    assert cloud.n_points == 997
    assert f"bad{suffix}: 3 points of 1000 dropped (a coordinate not finite" in caplog.text
    caplog.clear()
    with caplog.at_level("INFO", logger="fuzzyterrain"):
        read_point_cloud(tmp_path / f"good{suffix}")
    assert "dropped (a coordinate" not in caplog.text
