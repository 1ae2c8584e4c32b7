"""Writers of small point-cloud files in every supported format, with the formats' own libraries.

Used by the reader tests (golden round trips) and the fuzz tests (valid files to damage). The
PCD writer follows the PCL specification by hand (binary_compressed via LZF); pypcd4 is used as an
independent second writer where it is installed.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

ROWS, COLS = 4, 6


def sample_xyz(*, organized: bool = False, seed: int = 7) -> NDArray[np.float64]:
    """Deterministic points (float32-exact); organized samples have NaN no-returns."""
    rng = np.random.default_rng(seed)
    xyz = np.round(rng.uniform(-5.0, 5.0, size=(ROWS * COLS, 3)), 3).astype(np.float32)
    xyz[:, 2] = np.repeat(np.float32([-1.0, -0.5, 0.25]), ROWS * COLS // 3)  # LZF-compressible
    xyz = xyz.astype(np.float64)
    if organized:
        xyz[[3, 10, 17]] = np.nan
    return xyz


def write_pcd(
    path: Path,
    xyz: NDArray[np.float64],
    *,
    encoding: str = "binary",
    grid: tuple[int, int] | None = None,
    viewpoint: str = "0 0 0 1 0 0 0",
) -> Path:
    """PCD v0.7 with fields x y z (F4) and intensity (U2), following the PCL file spec."""
    n = xyz.shape[0]
    height, width = grid if grid is not None else (1, n)
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\n"
        f"SIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH {width}\nHEIGHT {height}\n"
        f"VIEWPOINT {viewpoint}\nPOINTS {n}\nDATA {encoding}\n"
    ).encode()
    inten = np.arange(n, dtype=np.uint16)
    if encoding == "ascii":
        lines = [f"{x:.6g} {y:.6g} {z:.6g} {i}" for (x, y, z), i in zip(xyz, inten, strict=True)]
        body = ("\n".join(lines) + "\n").encode()
    else:
        rec = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("i", "<u2")])
        rec["x"], rec["y"], rec["z"], rec["i"] = xyz[:, 0], xyz[:, 1], xyz[:, 2], inten
        if encoding == "binary":
            body = rec.tobytes()
        else:
            import lzf

            raw = b"".join(np.ascontiguousarray(rec[name]).tobytes() for name in "xyzi")
            packed = lzf.compress(raw)
            assert packed is not None
            body = struct.pack("<II", len(packed), len(raw)) + packed
    path.write_bytes(header + body)
    return path


def write_pcd_pypcd4(path: Path, xyz: NDArray[np.float64], *, encoding: str) -> Path:
    """The same points written by pypcd4 (an independent PCD implementation)."""
    from pypcd4 import Encoding, PointCloud

    pc = PointCloud.from_xyz_points(xyz.astype(np.float32))
    pc.save(path, encoding=Encoding(encoding))
    return path


def write_ply(path: Path, xyz: NDArray[np.float64], *, text: bool = False) -> Path:
    """PLY with a vertex element (x y z float32, plus a uchar property) and one face."""
    from plyfile import PlyData, PlyElement

    vert = np.zeros(len(xyz), dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"), ("red", "u1")])
    vert["x"], vert["y"], vert["z"] = xyz.T
    face = np.array([([0, 1, 2],)], dtype=[("vertex_indices", "i4", (3,))])
    PlyData(
        [PlyElement.describe(vert, "vertex"), PlyElement.describe(face, "face")], text=text
    ).write(str(path))
    return path


def write_las(
    path: Path, xyz: NDArray[np.float64], *, offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
) -> Path:
    """LAS 1.4 point format 6 (or LAZ when ``path`` ends in .laz), scale 1 mm; ``offset`` as
    georeferenced (UTM) files have one."""
    import laspy

    header = laspy.LasHeader(point_format=6, version="1.4")
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = np.asarray(offset, dtype=np.float64)
    las = laspy.LasData(header)
    las.x, las.y, las.z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    las.write(str(path))
    return path


def write_e57(path: Path, xyz: NDArray[np.float64], *, grid: tuple[int, int] | None) -> Path:
    """E57 with one cartesian scan; organized samples carry row/column indices and skip NaNs."""
    import pye57

    valid = ~np.isnan(xyz[:, 0])
    data: dict[str, NDArray[np.generic]] = {
        "cartesianX": xyz[valid, 0],
        "cartesianY": xyz[valid, 1],
        "cartesianZ": xyz[valid, 2],
    }
    if grid is not None:
        flat = np.flatnonzero(valid)
        data["rowIndex"] = (flat // grid[1]).astype(np.int64)
        data["columnIndex"] = (flat % grid[1]).astype(np.int64)
    e57 = pye57.E57(str(path), mode="w")
    try:
        e57.write_scan_raw(data)
    finally:
        e57.close()
    return path


def write_text(path: Path, xyz: NDArray[np.float64], *, header: str | None = None) -> Path:
    """One ``x y z`` (or CSV when ``path`` ends in .csv) line per point."""
    sep = "," if path.suffix == ".csv" else " "
    lines = [sep.join(f"{v:.6f}" for v in row) for row in xyz]
    path.write_text(("" if header is None else header + "\n") + "\n".join(lines) + "\n")
    return path


def pointcloud2(
    store_name: str,
    xyz: NDArray[np.float64],
    grid: tuple[int, int] | None,
    *,
    big_endian: bool = False,
    frame_id: str = "sensor",
    stamp_ns: int = 100 * 10**9,
) -> object:
    """A PointCloud2 with padding: x y z at 0/4/8 (float32) or 0/8/16 (float64, big-endian)."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(getattr(Stores, store_name))
    types = store.types
    height, width = grid if grid is not None else (1, xyz.shape[0])
    size, code, dt = (8, 8, ">f8") if big_endian else (4, 7, "<f4")
    point_step = 4 * size + 4
    row_step = width * point_step + 8
    buf = np.zeros((height, row_step), dtype=np.uint8)
    cols = np.zeros((height, width), dtype=[(a, dt, ()) for a in "xyzi"] + [("pad", "u1", (4,))])
    for k, a in enumerate("xyz"):
        cols[a] = xyz[:, k].reshape(height, width)
    buf[:, : width * point_step] = cols.view(np.uint8).reshape(height, -1)
    fields = [
        types["sensor_msgs/msg/PointField"](name=a, offset=k * size, datatype=code, count=1)
        for k, a in enumerate("xyzi")
    ]
    sec, nanosec = divmod(stamp_ns, 10**9)
    time = types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
    header_t = types["std_msgs/msg/Header"]
    if store_name.startswith("ROS1"):
        header = header_t(seq=0, stamp=time, frame_id=frame_id)
    else:
        header = header_t(stamp=time, frame_id=frame_id)
    return types["sensor_msgs/msg/PointCloud2"](
        header=header,
        height=height,
        width=width,
        fields=fields,
        is_bigendian=big_endian,
        point_step=point_step,
        row_step=row_step,
        data=buf.reshape(-1),
        is_dense=False,
    )


def _header(k: int, frame_id: str, stamps_ns: list[int] | None) -> dict[str, Any]:
    """The header fields of message ``k`` of :func:`write_bag`."""
    stamp_ns = (100 + k) * 10**9 + 250_000_007 if stamps_ns is None else stamps_ns[k]
    return {"frame_id": frame_id, "stamp_ns": stamp_ns}


def write_bag(
    path: Path,
    clouds: list[NDArray[np.float64]],
    *,
    ros1: bool,
    grid: tuple[int, int] | None = None,
    topic: str = "/points",
    mcap: bool = False,
    big_endian: bool = False,
    frame_id: str = "sensor",
    stamps_ns: list[int] | None = None,
) -> Path:
    """A bag with one PointCloud2 per entry of ``clouds`` (recorded 1 s apart; message ``k``
    stamped ``100 + k`` s and 250,000,007 ns, or ``stamps_ns[k]``, in ``frame_id``) and a String
    topic."""
    from rosbags.typesys import Stores, get_typestore

    store_name = "ROS1_NOETIC" if ros1 else "ROS2_HUMBLE"
    store = get_typestore(getattr(Stores, store_name))
    pc2 = "sensor_msgs/msg/PointCloud2"
    text = store.types["std_msgs/msg/String"](data="hello")
    if ros1:
        from rosbags.rosbag1 import Writer as Writer1

        with Writer1(path) as writer:
            conn = writer.add_connection(topic, pc2, typestore=store)
            other = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
            writer.write(other, 10**9, store.serialize_ros1(text, "std_msgs/msg/String"))
            for k, xyz in enumerate(clouds):
                msg = pointcloud2(
                    store_name, xyz, grid, big_endian=big_endian, **_header(k, frame_id, stamps_ns)
                )
                writer.write(conn, (k + 1) * 10**9, store.serialize_ros1(msg, pc2))
        return path
    from rosbags.rosbag2 import StoragePlugin, Writer

    plugin = StoragePlugin.MCAP if mcap else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conn = writer.add_connection(topic, pc2, typestore=store)
        other = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        writer.write(other, 10**9, store.serialize_cdr(text, "std_msgs/msg/String"))
        for k, xyz in enumerate(clouds):
            msg = pointcloud2(
                store_name, xyz, grid, big_endian=big_endian, **_header(k, frame_id, stamps_ns)
            )
            writer.write(conn, (k + 1) * 10**9, store.serialize_cdr(msg, pc2))
    return path
