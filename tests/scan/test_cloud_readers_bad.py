"""Every reader rejects truncated, corrupted, empty or mislabelled files with a clear error."""

from __future__ import annotations

import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from fuzzyterrain.errors import ScanFormatError, TransformNotFoundError
from fuzzyterrain.scan.readers import read_point_cloud

GRID = (4, 6)
HEADER = (
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
)


def _pcd(tmp_path: Path, header: str, body: bytes = b"1 2 3\n4 5 6\n") -> Path:
    path = tmp_path / "bad.pcd"
    path.write_bytes(header.encode() + body)
    return path


def _raises(path: Path, match: str, **kwargs: object) -> None:
    name = path.name.replace(".", r"\.")
    with pytest.raises(ScanFormatError, match=rf"{name}.*: .*{match}"):
        read_point_cloud(path, **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("SIZE 4 4 4", "SIZE 4 4", r"as many SIZE, TYPE and COUNT entries as FIELDS \(3\), got 2"),
        ("TYPE F F F", "TYPE F F X", "unknown type X4"),
        ("SIZE 4 4 4", "SIZE 4 4 2", "unknown type F2"),
        ("FIELDS x y z", "FIELDS x y q", "expected fields x, y, z with COUNT 1"),
        ("FIELDS x y z", "FIELDS x y y", "appears twice"),
        ("COUNT 1 1 1", "COUNT 1 1 2", "expected fields x, y, z with COUNT 1"),
        ("POINTS 2", "POINTS 3", r"POINTS = WIDTH x HEIGHT = 2, got \[3\]"),
        ("WIDTH 2", "WIDTH two", "WIDTH must hold integers"),
        ("WIDTH 2", "WIDTH -2", "must be non-negative"),
        ("DATA ascii", "DATA zip", r"unknown PCD DATA 'zip'; expected one of \['ascii'"),
        ("DATA ascii", "", "unknown PCD header entry '1'"),
        ("VERSION 0.7", "COLOR 1", "unknown PCD header entry 'COLOR'"),
        ("WIDTH 2", "WIDTH 2\nWIDTH 2", "appears twice"),
        ("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0", "VIEWPOINT must be 7 numbers"),
        ("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 2 0 0 0", "VIEWPOINT: expected a unit quat"),
        ("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 0 0 0 0", "VIEWPOINT: expected a unit quat"),
        (
            "COUNT 1 1 1",
            "COUNT 1 1 1 100000000000",
            r"as many SIZE, TYPE and COUNT entries as FIELDS \(3\), got 3, 3 and 4",
        ),
    ],
)
def test_pcd__mislabelled_headers(tmp_path: Path, old: str, new: str, match: str) -> None:
    _raises(_pcd(tmp_path, HEADER.replace(old, new)), match)


@pytest.mark.parametrize("count", ["100000000000", "262145", "99999999999999999999999"])
def test_pcd__huge_count_is_refused_before_allocating(tmp_path: Path, count: str) -> None:
    header = HEADER.replace("FIELDS x y z", "FIELDS x y z h").replace("SIZE 4 4 4", "SIZE 4 4 4 4")
    header = header.replace("TYPE F F F", "TYPE F F F F").replace(
        "COUNT 1 1 1", f"COUNT 1 1 1 {count}"
    )
    for data in ("ascii", "binary", "binary_compressed"):
        path = _pcd(tmp_path, header.replace("DATA ascii", f"DATA {data}"))
        _raises(path, rf"at most 1048576 bytes per point .* by field 'h' \(COUNT {count}")


def test_pcd__bad_data(tmp_path: Path) -> None:
    _raises(_pcd(tmp_path, HEADER, b"1 2 3\n4 5\n"), "ascii PCD data is not a table")
    _raises(_pcd(tmp_path, HEADER.replace("DATA ascii\n", ""), b""), "ending in a DATA line")
    _raises(_pcd(tmp_path, HEADER, b"1 2 3\n"), r"expected 2 ascii rows of 3 values, got \(1, 3\)")
    _raises(_pcd(tmp_path, HEADER, b""), "expected 2 ascii rows of point data, got none")
    _raises(_pcd(tmp_path, HEADER, b"nan nan nan\nnan 1 2\n"), "at least one finite point")
    binary = HEADER.replace("ascii", "binary")
    _raises(_pcd(tmp_path, binary, bytes(20)), "expected 24 bytes of binary point data, got 20")
    empty = HEADER.replace("WIDTH 2", "WIDTH 0").replace("POINTS 2", "POINTS 0")
    _raises(_pcd(tmp_path, empty, b""), r"empty PCD \(POINTS 0\)")
    huge = binary.replace("WIDTH 2", "WIDTH 99999999").replace("POINTS 2", "POINTS 99999999")
    _raises(_pcd(tmp_path, huge, bytes(24)), "far more than the file can hold")
    _raises(_pcd(tmp_path, "\xff\n".encode("latin-1").decode("latin-1")), "non-ASCII bytes")


def test_pcd__bad_compressed_block(tmp_path: Path) -> None:
    header = HEADER.replace("ascii", "binary_compressed")
    _raises(_pcd(tmp_path, header, b"\x01\x00"), "8-byte compressed-size header")
    _raises(
        _pcd(tmp_path, header, (99).to_bytes(4, "little") + (24).to_bytes(4, "little")),
        "does not fit the file",
    )
    _raises(
        _pcd(tmp_path, header, (4).to_bytes(4, "little") + (25).to_bytes(4, "little")),
        "expected 24 bytes once decompressed",
    )
    garbage = (4).to_bytes(4, "little") + (24).to_bytes(4, "little") + b"\xff\xff\xff\xff"
    _raises(_pcd(tmp_path, header, garbage), "LZF data")


def test_ply__bad_files(tmp_path: Path, writers: ModuleType) -> None:
    path = tmp_path / "bad.ply"
    path.write_text("ply\nformat ascii 1.0\nelement point 1\nproperty float x\nend_header\n1\n")
    _raises(path, r"expected a PLY element 'vertex', got elements \['point'\]")
    path.write_text(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "end_header\n1 2\n"
    )
    _raises(path, r"expected fields \['x', 'y', 'z'\], got \['x', 'y'\] \(missing \['z'\]\)")
    path.write_text(
        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n"
    )
    _raises(path, "expected at least one point, got an empty cloud")
    data = writers.write_ply(tmp_path / "ok.ply", writers.sample_xyz()).read_bytes()
    path.write_bytes(data[:-40])
    _raises(path, "not a readable PLY file")
    path.write_bytes(b"")
    _raises(path, "not a readable PLY file")


def test_las__bad_files(tmp_path: Path, writers: ModuleType) -> None:
    data = writers.write_las(tmp_path / "ok.las", writers.sample_xyz()).read_bytes()
    path = tmp_path / "bad.las"
    path.write_bytes(data[:-7])
    _raises(path, "header says 24 points of 30 bytes, more than the file holds")
    path.write_bytes(data[:200])
    _raises(path, "expected a LAS header")
    path.write_bytes(b"PLYF" + data[4:])
    _raises(path, "signature 'LASF'")
    laz = writers.write_las(tmp_path / "ok.laz", writers.sample_xyz()).read_bytes()
    path = tmp_path / "bad.laz"
    path.write_bytes(laz[:-30])
    _raises(path, "chunk table")


def test_las__empty_file(tmp_path: Path, writers: ModuleType) -> None:
    path = writers.write_las(tmp_path / "empty.las", np.zeros((0, 3)))
    _raises(path, r"empty LAS file \(point count 0\)")


def test_e57__bad_files(tmp_path: Path, writers: ModuleType) -> None:
    data = writers.write_e57(tmp_path / "ok.e57", writers.sample_xyz(), grid=None).read_bytes()
    path = tmp_path / "bad.e57"
    path.write_bytes(data[:-100])
    _raises(path, "not a readable E57 file")
    path.write_bytes(b"\0" * 2048)
    _raises(path, "not a readable E57 file")
    _raises(
        tmp_path / "ok.e57",
        r"no scan number 3 \(index\); the file holds 1 scan, numbered from 0\.",
        index=3,
    )
    # was: "not a readable E57 file (TypeError: __getitem__(): incompatible function arguments"
    with pytest.raises(TypeError, match=r"^index must be an integer >= 0, got 0\.0 \(float\)"):
        read_point_cloud(tmp_path / "ok.e57", index=0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^index must be an integer >= 0, got -1"):
        read_point_cloud(tmp_path / "ok.e57", index=-1)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("1 2 3\n4 5\n", r"line 2: expected 3 numbers like the first data line, got '4 5'"),
        ("1 2\n3 4\n", "at least 3 columns"),
        ("1 2 3\n# c\n\n4 5 x\n", r"line 4: expected 3 numbers .*, got '4 5 x'"),
        ("0x10 1 1\n2 2 2\n", r"line 1: expected numbers or a header of column names, got '0x10"),
        ("# c\nx 1 z\n2 2 2\n", r"line 2: expected numbers or a header of column names"),
        ("x,y,2z\n1,2,3\n", "line 1: expected numbers or a header of column names"),
        ("1,2,3\nx,y,z\n", r"line 2: expected 3 numbers .*, got 'x,y,z'"),
        ("# only a comment\n\n", "expected lines of x y z, got an empty file"),
        ("x y z\n", "expected points after the header line"),
        ("x,y\n1,2,3\n", "header names 2 columns, the rows hold 3"),
        ("nan nan nan\n", "at least one finite point"),
    ],
)
def test_text__bad_files(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / "bad.xyz"
    path.write_text(text)
    _raises(path, match)


def test_text__binary_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    path.write_bytes(b"1 2 3\n\xff\xfe\n")
    _raises(path, "expected UTF-8 text, got undecodable bytes at offset 6")


def test_decoders_running_out_of_memory__large_input_is_memory_small_input_is_damage(
    tmp_path: Path, writers: ModuleType, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A small file that exhausts memory has a damaged size field (ScanFormatError); a large one
    may simply be too large (MemoryError). Swapping the two branches fails one of the raises."""
    import plyfile

    from fuzzyterrain.scan.readers import _common

    path = writers.write_ply(tmp_path / "big.ply", writers.sample_xyz())

    def no_memory(*args: object, **kwargs: object) -> None:
        raise MemoryError

    monkeypatch.setattr(plyfile.PlyData, "read", no_memory)
    with pytest.raises(ScanFormatError, match=r"big\.ply: not a readable PLY file \(a size field"):
        read_point_cloud(path)
    monkeypatch.setattr(_common, "SMALL_INPUT_BYTES", 10)
    with pytest.raises(MemoryError, match=r"big\.ply: not enough memory to read this PLY file"):
        read_point_cloud(path)


def test_npy__bad_files(tmp_path: Path) -> None:
    path = tmp_path / "bad.npy"
    np.save(path, np.zeros((4, 2)))
    _raises(path, r"shape \(n, 3\) or \(rows, cols, 3\), got float64 \(4, 2\)")
    np.save(path, np.zeros((4, 3), dtype=complex))
    _raises(path, "expected a real array")
    np.save(path, np.array([[None, 1, 2]], dtype=object), allow_pickle=True)
    _raises(path, "objects are not loaded")
    np.save(path, np.zeros((0, 0, 3)))
    _raises(path, "expected at least one point")
    np.save(path, np.ones((5, 3)))
    path.write_bytes(path.read_bytes()[:-8])
    _raises(path, "header needs 120 data bytes, the file holds 112")
    path.write_bytes(b"not numpy at all")
    _raises(path, "not a valid .npy file")


def test_bag__selection_errors(tmp_path: Path, writers: ModuleType) -> None:
    xyz = writers.sample_xyz(organized=True)
    path = writers.write_bag(tmp_path / "b.bag", [xyz], ros1=True, grid=GRID)
    _raises(
        path,
        r"topic '/scan' is not a PointCloud2 topic; must be one of \['/points'\]",
        topic="/scan",
    )
    _raises(path, "topic '/chatter' is not a PointCloud2 topic", topic="/chatter")
    _raises(path, r"topic '/points' has no message number 1 \(it has 1 message, numbered", index=1)
    _raises(
        path,
        r"has no message at or after 5 s \(it has 1 message; the bag spans 0 \.\.\. 0\.000 s from its "
        r"start \(time_s\)\)",
        time_s=5.0,
    )
    with pytest.raises(ValueError, match="give a message index or a time, not both"):
        read_point_cloud(path, index=0, time_s=0.0)
    with pytest.raises(ValueError, match="index must be an integer >= 0, got -1"):
        read_point_cloud(path, index=-1)
    with pytest.raises(TypeError, match=r"index must be an integer >= 0, got 0\.0 \(float\)"):
        read_point_cloud(path, index=0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="time_s must be a finite number of seconds >= 0"):
        read_point_cloud(path, time_s=float("nan"))


def test_bag__topic_must_be_chosen_among_several(tmp_path: Path, writers: ModuleType) -> None:
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    path = tmp_path / "two.bag"
    msg = writers.pointcloud2("ROS1_NOETIC", writers.sample_xyz(), None)
    with Writer(path) as writer:
        for topic in ("/a", "/b"):
            conn = writer.add_connection(topic, msg.__msgtype__, typestore=store)
            writer.write(conn, 10**9, store.serialize_ros1(msg, msg.__msgtype__))
    _raises(
        path,
        r"expected one sensor_msgs/msg/PointCloud2 topic, got 2: \['/a', '/b'\]; choose one by "
        r"its topic \(topic\)\.",  # the CLI: (--topic)
    )
    assert read_point_cloud(path, topic="/b").n_points == 24


def test_bag__without_pointclouds_and_nan_only(tmp_path: Path, writers: ModuleType) -> None:
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    path = tmp_path / "chat.bag"
    text = store.types["std_msgs/msg/String"](data="hi")
    with Writer(path) as writer:
        conn = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        writer.write(conn, 1, store.serialize_ros1(text, "std_msgs/msg/String"))
    _raises(
        path, r"PointCloud2 topic, found none \(the bag has \['/chatter \(std_msgs/msg/String\)'\]"
    )
    nan = writers.write_bag(tmp_path / "nan.bag", [np.full((24, 3), np.nan)], ros1=True, grid=GRID)
    _raises(nan, "at least one finite point, got none of 24")


def test_bag__not_a_bag(tmp_path: Path) -> None:
    path = tmp_path / "bad.bag"
    path.write_bytes(b"#ROSBAG V2.0\n" + bytes(50))
    _raises(path, "not a readable ROS bag")
    folder = tmp_path / "folder"
    folder.mkdir()
    _raises(folder, "a directory is read only as a ROS 2 bag, but it has no metadata.yaml")


def test_dispatch__suffixes_and_options(tmp_path: Path) -> None:
    npz = tmp_path / "scan.npz"
    npz.write_bytes(b"PK")
    _raises(npz, "range images, not point clouds; read them with fuzzyterrain.scan.read_scan")
    odd = tmp_path / "c.obj"
    odd.write_text("v 1 2 3\n")
    _raises(odd, r"unknown point-cloud suffix '.obj'; must be one of \['.asc', ")
    with pytest.raises(FileNotFoundError, match=r"nothing\.pcd' does not exist"):
        read_point_cloud(tmp_path / "nothing.pcd")
    xyz = tmp_path / "c.xyz"
    xyz.write_text("1 2 3\n")
    with pytest.raises(ValueError, match="topic applies to ROS bags only"):
        read_point_cloud(xyz, topic="/points")
    with pytest.raises(ValueError, match="index applies to ROS bags and E57 files only"):
        read_point_cloud(xyz, index=0)


def test_dispatch__missing_and_bad_transform(tmp_path: Path) -> None:
    xyz = tmp_path / "c.xyz"
    xyz.write_text("1 2 3\n")
    with pytest.raises(TransformNotFoundError, match=r"Transform file .*tf\.txt' does not exist"):
        read_point_cloud(xyz, transform=tmp_path / "tf.txt")
    tf = tmp_path / "tf.txt"
    tf.write_text("1 0 0\n0 1 0\n0 0 1\n")
    with pytest.raises(ScanFormatError, match=r"tf\.txt: expected a 4 x 4 matrix"):
        read_point_cloud(xyz, transform=tf)
    with pytest.raises(ScanFormatError, match=r"<matrix>: expected a real 4 x 4 transform"):
        read_point_cloud(xyz, transform=np.eye(3))


@pytest.mark.parametrize(
    ("module", "name", "package"),
    [
        ("plyfile", "c.ply", "plyfile"),
        ("laspy", "c.las", "laspy"),
        ("pye57", "c.e57", "pye57"),
        ("rosbags", "c.bag", "rosbags"),
        ("lzf", "c.pcd", "python-neo-lzf"),
    ],
)
def test_missing_optional_library_names_the_extra(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, module: str, name: str, package: str
) -> None:
    path = tmp_path / name
    if module == "lzf":
        path.write_bytes(
            HEADER.replace("ascii", "binary_compressed").encode()
            + (4).to_bytes(4, "little")
            + (24).to_bytes(4, "little")
            + bytes(4)
        )
    else:
        path.write_bytes(b"LASF" + bytes(400))
    monkeypatch.setitem(sys.modules, module, None)
    with pytest.raises(ImportError, match=rf"'{package}': pip install 'fuzzyterrain\[io\]'"):
        read_point_cloud(path)
