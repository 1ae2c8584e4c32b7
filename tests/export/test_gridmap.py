"""GridMap bag export: write → read back with rosbags (types from the bag's own definitions),
grid_map's layout and index conventions, bad input, atomicity."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fuzzyterrain.errors import FuzzyTerrainError, OutputExistsError
from fuzzyterrain.export.grid import MapGrid
from fuzzyterrain.export.gridmap import (
    GRID_MAP_MSGTYPE,
    gridmap_available,
    gridmap_typestore,
    write_gridmap_bag,
)

pytest.importorskip("rosbags", reason="GridMap bag export needs rosbags ([export] extra)")

from rosbags.interfaces import QosDurability
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from ruamel.yaml import YAML


def crafted_grid(n_x: int = 5, n_y: int = 4, step_m: float = 0.5) -> MapGrid:
    """Grid with elevation 10·ix + iy (exact in float32) and a reliable block ix, iy ∈ [1, 3]."""
    x = np.asarray(-1.0 + step_m * np.arange(n_x), dtype=np.float64)
    y = np.asarray(2.0 + step_m * np.arange(n_y), dtype=np.float64)
    ix, iy = np.meshgrid(np.arange(n_x), np.arange(n_y), indexing="ij")
    z = 10.0 * ix + iy
    v = np.where((ix >= 1) & (ix <= 3) & (iy >= 1), 0.9, 0.05)
    masked = np.where(v >= 0.1, z, np.nan)
    return MapGrid(x, y, z.astype(np.float64), v, masked, step_m)


def read_single_message(path: Path) -> tuple[Any, Any, int]:
    """(connection, message, timestamp) of the bag's only message, decoded with types parsed from
    the message definition stored in the bag (what a reader without grid_map installed does)."""
    with Reader(path) as reader:
        assert len(reader.connections) == 1
        conn = reader.connections[0]
        store = get_typestore(Stores.EMPTY)
        store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        items = list(reader.messages())
        assert len(items) == 1
        _, stamp, raw = items[0]
    meta = YAML(typ="safe").load((path / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"
    ]
    return (conn, meta), store.deserialize_cdr(raw, conn.msgtype), stamp


def test_write_gridmap_bag__bag_metadata(tmp_path: Path) -> None:
    path = write_gridmap_bag(tmp_path / "map_gridmap", crafted_grid(), stamp_ns=1_500_000_000_123)
    assert sorted(p.name for p in path.iterdir()) == ["map_gridmap.db3", "metadata.yaml"]
    assert [p.name for p in tmp_path.iterdir()] == ["map_gridmap"]  # no staging folder left
    (conn, meta), _, stamp = read_single_message(path)
    assert meta["storage_identifier"] == "sqlite3" and meta["version"] == 8
    assert meta["message_count"] == 1
    assert conn.topic == "/fuzzy_elevation_map" and conn.msgtype == GRID_MAP_MSGTYPE
    assert stamp == 1_500_000_000_123
    (qos,) = conn.ext.offered_qos_profiles
    assert qos.durability == QosDurability.TRANSIENT_LOCAL and qos.depth == 1


def test_write_gridmap_bag__stamp_and_frame_id_default_to_the_frames(tmp_path: Path) -> None:
    """The map frame's name and stamp (a bag message's) by default; given values win, 0 too
    (catches ``stamp_ns or frame.stamp_ns``)."""
    import dataclasses

    from fuzzyterrain.mapping.frame import MapFrame

    frame = MapFrame(convention="rep103", frame_id="os_sensor", stamp_ns=7 * 10**9 + 5)
    grid = dataclasses.replace(crafted_grid(), frame=frame)
    for name, options, want in [
        ("default", {}, ("os_sensor", 7, 5, 7 * 10**9 + 5)),
        ("given", {"frame_id": "odom", "stamp_ns": 0}, ("odom", 0, 0, 0)),
    ]:
        _, msg, record_ns = read_single_message(write_gridmap_bag(tmp_path / name, grid, **options))
        header = msg.header
        assert (header.frame_id, header.stamp.sec, header.stamp.nanosec, record_ns) == want
    _, msg, record_ns = read_single_message(write_gridmap_bag(tmp_path / "none", crafted_grid()))
    assert (msg.header.frame_id, msg.header.stamp.sec, record_ns) == ("map", 0, 0)


def test_write_gridmap_bag__info_header_and_layout(tmp_path: Path) -> None:
    grid = crafted_grid()
    path = write_gridmap_bag(
        tmp_path / "bag", grid, frame_id="base_link", stamp_ns=12_000_000_345, topic="/a/b"
    )
    (conn, _), msg, _ = read_single_message(path)
    assert conn.topic == "/a/b"
    assert msg.header.frame_id == "base_link"
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345)
    assert msg.info.resolution == 0.5
    # rows along grid_map x = our Y (n_y = 4), columns along grid_map y = -our X (n_x = 5)
    assert (msg.info.length_x, msg.info.length_y) == (2.0, 2.5)
    centre = msg.info.pose.position
    assert (centre.x, centre.y, centre.z) == (2.75, 0.0, 0.0)  # (mean Y, -mean X)
    q = msg.info.pose.orientation
    assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 1.0)
    assert list(msg.layers) == ["elevation", "reliability", "masked_elevation"]
    assert list(msg.basic_layers) == ["masked_elevation"]
    assert (msg.outer_start_index, msg.inner_start_index) == (0, 0)
    for layer in msg.data:
        dims = layer.layout.dim
        assert [(d.label, d.size, d.stride) for d in dims] == [
            ("column_index", 5, 20),
            ("row_index", 4, 4),
        ]
        assert layer.layout.data_offset == 0 and layer.data.dtype == np.float32
        assert layer.data.size == 20


def test_write_gridmap_bag__cells_follow_grid_map_indexing(tmp_path: Path) -> None:
    grid = crafted_grid()
    _, msg, _ = read_single_message(write_gridmap_bag(tmp_path / "bag", grid))
    info = msg.info
    rows, cols = round(info.length_x / info.resolution), round(info.length_y / info.resolution)
    layers = dict(zip(msg.layers, msg.data, strict=True))
    ours = {
        "elevation": grid.elevation_m,
        "reliability": grid.reliability,
        "masked_elevation": grid.masked_elevation_m,
    }
    for ix, x in enumerate(grid.x_m):
        for iy, y in enumerate(grid.y_m):
            gx, gy = y, -x  # REP-103: x forward = our Y, y left = -our X
            # grid_map: index (0, 0) at the max-x/max-y corner, index grows towards -x / -y
            r = round((info.pose.position.x + info.length_x / 2 - gx) / info.resolution - 0.5)
            c = round((info.pose.position.y + info.length_y / 2 - gy) / info.resolution - 0.5)
            assert 0 <= r < rows and 0 <= c < cols
            for name, values in ours.items():
                got = layers[name].data[c * rows + r]  # column-major storage
                np.testing.assert_array_equal(got, np.float32(values[ix, iy]))
    # the first stored element is the corner of largest Y and smallest X (max x, max y of grid_map)
    assert layers["elevation"].data[0] == grid.elevation_m[0, -1]
    assert np.isnan(layers["masked_elevation"].data[3])  # (r, c) = (3, 0): node (0, 0), unreliable


def test_gridmap_typestore__hash_matches_the_stored_definition(tmp_path: Path) -> None:
    (conn, _), _, _ = read_single_message(write_gridmap_bag(tmp_path / "bag", crafted_grid()))
    assert conn.digest == gridmap_typestore().hash_rihs01(GRID_MAP_MSGTYPE)
    assert conn.digest.startswith("RIHS01_")


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"path": "map.bag"}, ValueError, "a ROS 2 bag is a folder"),
        ({"path": "map.mcap"}, ValueError, "a ROS 2 bag is a folder"),
        ({"path": "missing/bag"}, FileNotFoundError, "does not exist"),
        ({"grid": "grid.npz"}, TypeError, "grid must be a MapGrid"),
        ({"frame_id": ""}, ValueError, "frame_id must be a non-empty frame name"),
        ({"frame_id": "/map"}, ValueError, "must not start with '/'"),
        ({"frame_id": "my map"}, ValueError, "whitespace"),
        ({"stamp_ns": -1}, ValueError, r"stamp_ns must be in \[0"),
        ({"stamp_ns": 2**31 * 10**9}, ValueError, r"stamp_ns must be in \[0"),
        ({"stamp_ns": 1.5}, TypeError, "stamp_ns must be an int"),
        ({"stamp_ns": True}, TypeError, "stamp_ns must be an int"),
        ({"topic": "fuzzy_map"}, ValueError, "absolute ROS 2 topic name"),
        ({"topic": "/1map"}, ValueError, "absolute ROS 2 topic name"),
        ({"topic": "/a__b"}, ValueError, "absolute ROS 2 topic name"),
        ({"topic": "/map/"}, ValueError, "absolute ROS 2 topic name"),
    ],
)
def test_write_gridmap_bag__rejects_bad_arguments(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, kwargs: dict[str, Any], error: type, match: str
) -> None:
    monkeypatch.chdir(tmp_path)
    args: dict[str, Any] = {"path": "bag", "grid": crafted_grid()}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        write_gridmap_bag(**args)
    assert list(tmp_path.iterdir()) == []


def test_write_gridmap_bag__refuses_an_existing_path(tmp_path: Path) -> None:
    (tmp_path / "bag").mkdir()
    with pytest.raises(OutputExistsError, match="already exists"):
        write_gridmap_bag(tmp_path / "bag", crafted_grid())
    assert list((tmp_path / "bag").iterdir()) == []


def test_write_gridmap_bag__failure_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from rosbags.rosbag2 import Writer

    def failing_write(self: Writer, *args: object) -> None:
        raise OSError("simulated disk full")

    monkeypatch.setattr(Writer, "write", failing_write)
    with pytest.raises(OSError, match="simulated disk full"):
        write_gridmap_bag(tmp_path / "bag", crafted_grid())
    assert list(tmp_path.iterdir()) == []


def test_write_gridmap_bag__missing_rosbags_gives_install_hint(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name in [m for m in sys.modules if m == "rosbags" or m.startswith("rosbags.")]:
        monkeypatch.setitem(sys.modules, name, None)
    gridmap_typestore.cache_clear()
    try:
        assert not gridmap_available()
        with pytest.raises(FuzzyTerrainError, match=r"pip install 'fuzzyterrain\[export\]'"):
            write_gridmap_bag(tmp_path / "bag", crafted_grid())
    finally:
        gridmap_typestore.cache_clear()
    assert list(tmp_path.iterdir()) == []
