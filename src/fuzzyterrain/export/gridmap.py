"""A ROS 2 bag holding the sampled map as one ``grid_map_msgs/msg/GridMap`` message (via rosbags).

Bag
---
rosbag2 folder (``metadata.yaml`` + ``<name>.db3``), storage **sqlite3** — the storage every ROS 2
distribution reads without an extra plugin (MCAP is the default only from Iron on) — metadata
version 8 (the older of the two rosbags writes; QoS profiles in the integer form). One topic
(default ``/fuzzy_elevation_map``) with one message; its offered QoS is reliable, transient-local,
keep-last 1, like a latched map publisher, so late subscribers (RViz) receive it on replay.

Frames
------
grid_map uses REP-103 axes (x forward, y left, z up); our map frame has X right, Y forward, Z up
(origin as the map's frame records it: the scanner, or the transform's target). The message is
expressed in ``frame_id`` (default: the grid's ``frame.frame_id``) = the REP-103 frame with the
same origin: grid_map ``x = Y``, ``y = -X``, ``z = Z`` (a rotation by +90° about Z). A map of a
bag message read in REP-103 without a transform is that message's frame (its ``frame.frame_id``
is the message's, see :func:`~fuzzyterrain.mapping.frame.frame_of`). ``header.stamp`` is the
frame's ``stamp_ns`` (the message's stamp), or 0 when it has none.

Message (grid_map's conventions)
--------------------------------
- ``info.resolution`` = grid step; cells are centred on the grid nodes, so ``info.length_x`` =
  ``n_y · step`` (rows, along grid_map x = our Y) and ``info.length_y`` = ``n_x · step`` (columns,
  along grid_map y = −X); ``info.pose`` = the centre of the node rectangle, identity orientation.
- ``layers`` = ``elevation``, ``reliability``, ``masked_elevation``, then every extra layer of the
  grid under its own name (float32, NaN = no data); ``basic_layers`` = ``masked_elevation``, so
  grid_map's ``isValid(index)`` means "reliable".
- ``data[k]`` is a ``std_msgs/Float32MultiArray`` in column-major order (Eigen's default):
  ``layout.dim[0]`` = (``column_index``, size ``cols``, stride ``rows · cols``), ``layout.dim[1]`` =
  (``row_index``, size ``rows``, stride ``rows``), element ``(r, c)`` at ``c · rows + r``.
- Index ``(0, 0)`` is the max-x/max-y corner of the grid_map frame (our largest ``y`` and smallest
  ``X``): row ``r`` ↔ node ``iy = n_y − 1 − r``, column ``c`` ↔ node ``ix = c``;
  ``outer_start_index`` = ``inner_start_index`` = 0 (no circular-buffer shift).
"""

from __future__ import annotations

import functools
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Final, Literal

import numpy as np
from numpy.typing import NDArray

from fuzzyterrain._files import write_error
from fuzzyterrain.export._common import atomic_dir, check_path, missing_library
from fuzzyterrain.export.grid import MapGrid, check_grid
from fuzzyterrain.scan.header import check_stamp_ns, is_tf2_frame_name

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

__all__ = [
    "BAG_STORAGE",
    "BAG_VERSION",
    "BASIC_LAYERS",
    "GRID_MAP_INFO_MSG",
    "GRID_MAP_MSG",
    "GRID_MAP_MSGTYPE",
    "LAYERS",
    "bag_files",
    "check_frame_id",
    "gridmap_available",
    "gridmap_typestore",
    "layer_names",
    "write_gridmap_bag",
]

GRID_MAP_MSGTYPE = "grid_map_msgs/msg/GridMap"
LAYERS = ("elevation", "reliability", "masked_elevation")
BASIC_LAYERS = ("masked_elevation",)
BAG_STORAGE = "sqlite3"
BAG_VERSION: Final[Literal[8]] = 8

GRID_MAP_INFO_MSG = """\
float64 resolution
float64 length_x
float64 length_y
geometry_msgs/Pose pose
"""
"""``grid_map_msgs/msg/GridMapInfo`` of grid_map's ROS 2 branch (comments left out)."""

GRID_MAP_MSG = """\
std_msgs/Header header
GridMapInfo info
string[] layers
string[] basic_layers
std_msgs/Float32MultiArray[] data
uint16 outer_start_index
uint16 inner_start_index
"""
"""``grid_map_msgs/msg/GridMap`` of grid_map's ROS 2 branch (comments left out)."""

_TOPIC_RE = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")
_BAG_FILE_SUFFIXES = (".bag", ".db3", ".mcap", ".yaml")
_MAX_CELLS_PER_AXIS = 2**16 - 1  # start indices are uint16


def layer_names(grid: MapGrid) -> tuple[str, ...]:
    """The message's layer names: :data:`LAYERS`, then the grid's extra layers by name."""
    return (*LAYERS, *(g.name for g in grid.extra))


def bag_files(name: str) -> tuple[str, str]:
    """The files :func:`write_gridmap_bag` writes into a bag folder named ``name``."""
    return ("metadata.yaml", f"{name}.db3")


def gridmap_available() -> bool:
    """Whether rosbags can be imported (``pip install 'fuzzyterrain[export]'``)."""
    try:
        import rosbags  # noqa: F401
    except ImportError:
        return False
    return True


@functools.cache
def gridmap_typestore() -> Typestore:
    """A rosbags typestore of ROS 2 Humble with the two grid_map message types registered.

    Cached and shared: read it, do not register more types in it.
    """
    try:
        from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    except ImportError as exc:
        raise missing_library("rosbags", "GridMap bag export", exc) from exc
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(GRID_MAP_INFO_MSG, "grid_map_msgs/msg/GridMapInfo"))
    store.register(get_types_from_msg(GRID_MAP_MSG, GRID_MAP_MSGTYPE))
    return store


def check_frame_id(frame_id: object) -> str:
    """``frame_id`` if tf2 accepts it as a frame name: a non-empty str, no leading '/', no
    whitespace; else ``ValueError``."""
    if not isinstance(frame_id, str) or not frame_id:
        msg = f"frame_id must be a non-empty frame name (a str), got {frame_id!r}."
        raise ValueError(msg)
    if not is_tf2_frame_name(frame_id):
        msg = f"frame_id must not start with '/' nor contain whitespace (tf2), got {frame_id!r}."
        raise ValueError(msg)
    return frame_id


def _check_options(frame_id: object, stamp_ns: object, topic: object) -> None:
    check_frame_id(frame_id)
    check_stamp_ns(stamp_ns)
    if not isinstance(topic, str) or not _TOPIC_RE.fullmatch(topic) or "__" in topic:
        msg = (
            "topic must be an absolute ROS 2 topic name like '/fuzzy_elevation_map' (tokens of "
            f"letters, digits and '_', not starting with a digit, no '__'), got {topic!r}."
        )
        raise ValueError(msg)


def _column_major(layer: NDArray[np.float64]) -> NDArray[np.float32]:
    """``(n_x, n_y)`` layer → grid_map data: element ``(r, c)`` at ``c·rows + r`` with row ``r`` =
    ``iy = n_y - 1 - r`` and column ``c`` = ``ix``, i.e. ``layer[:, ::-1]`` flattened C-order."""
    return np.ascontiguousarray(np.asarray(layer, dtype=np.float32)[:, ::-1]).ravel()


def _message(grid: MapGrid, frame_id: str, stamp_ns: int, store: Typestore) -> object:
    t = store.types
    n_x, n_y = grid.x_m.size, grid.y_m.size
    rows, cols = n_y, n_x
    step = float(grid.step_m)
    layout = t["std_msgs/msg/MultiArrayLayout"](
        dim=[
            t["std_msgs/msg/MultiArrayDimension"](
                label="column_index", size=cols, stride=rows * cols
            ),
            t["std_msgs/msg/MultiArrayDimension"](label="row_index", size=rows, stride=rows),
        ],
        data_offset=0,
    )
    names = layer_names(grid)
    data = [
        t["std_msgs/msg/Float32MultiArray"](layout=layout, data=_column_major(g.values))
        for g in grid.layers.values()
    ]
    pose = t["geometry_msgs/msg/Pose"](
        position=t["geometry_msgs/msg/Point"](
            x=(float(grid.y_m[0]) + float(grid.y_m[-1])) / 2,  # grid_map x = our Y
            y=-(float(grid.x_m[0]) + float(grid.x_m[-1])) / 2,  # grid_map y = -our X
            z=0.0,
        ),
        orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
    )
    sec, nanosec = divmod(int(stamp_ns), 10**9)
    header = t["std_msgs/msg/Header"](
        stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id=frame_id
    )
    info = t["grid_map_msgs/msg/GridMapInfo"](
        resolution=step, length_x=rows * step, length_y=cols * step, pose=pose
    )
    return t[GRID_MAP_MSGTYPE](
        header=header,
        info=info,
        layers=list(names),
        basic_layers=list(BASIC_LAYERS),
        data=data,
        outer_start_index=0,
        inner_start_index=0,
    )


def write_gridmap_bag(
    path: str | os.PathLike[str],
    grid: MapGrid,
    *,
    frame_id: str | None = None,
    stamp_ns: int | None = None,
    topic: str = "/fuzzy_elevation_map",
) -> Path:
    """Write a ROS 2 bag with the sampled map as one ``grid_map_msgs/msg/GridMap`` message.

    The bag (a folder) is written inside a hidden staging folder beside ``path`` and renamed into
    place, so a failed call leaves nothing behind. Conventions: see the module docstring.

    Parameters
    ----------
    path : path-like
        The bag folder to create (e.g. ``out/map_gridmap``); it must not exist, its parent must.
    grid : MapGrid
        The sampled map; arrays ``(n_x, n_y)``, stored as ``rows × cols = n_y × n_x`` float32.
    frame_id : str, optional
        ``header.frame_id``: the REP-103 frame (x forward, y left, z up) at the map's origin;
        default ``grid.frame.frame_id``.
    stamp_ns : int, optional
        ``header.stamp`` and the bag's record time, nanoseconds since the epoch; default
        ``grid.frame.stamp_ns`` (a bag message's stamp), or 0 when the frame has none.
    topic : str
        Absolute topic name.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    TypeError
        If ``grid`` is not a :class:`MapGrid`, or ``stamp_ns`` not an int.
    ValueError
        If ``path`` names a bag file (``.bag``, ``.db3``, ``.mcap``, ``.yaml``), not a folder, the
        grid is irregular or too large for grid_map's uint16 indices, or an option is invalid.
    FileExistsError
        If ``path`` exists.
    FileNotFoundError
        If the parent folder does not exist.
    FuzzyTerrainError
        If rosbags is not installed.
    OutputWriteError
        If the disk is full or another I/O error stops the write (nothing is left behind).
    """
    p = check_path(path, (), "GridMap bag")
    if p.suffix.lower() in _BAG_FILE_SUFFIXES:
        msg = (
            f"a ROS 2 bag is a folder: pass a folder name without {list(_BAG_FILE_SUFFIXES)}, "
            f"got {str(p)!r}."
        )
        raise ValueError(msg)
    check_grid(grid)
    frame_id = grid.frame.frame_id if frame_id is None else frame_id
    if stamp_ns is None:
        stamp_ns = 0 if grid.frame.stamp_ns is None else grid.frame.stamp_ns
    if max(grid.x_m.size, grid.y_m.size) > _MAX_CELLS_PER_AXIS:
        msg = f"grid_map holds at most {_MAX_CELLS_PER_AXIS} cells per axis; use a larger step."
        raise ValueError(msg)
    _check_options(frame_id, stamp_ns, topic)
    import sqlite3  # here: a run that writes no GridMap does not load it

    store = gridmap_typestore()
    try:
        from rosbags.interfaces import (
            Qos,
            QosDurability,
            QosHistory,
            QosLiveliness,
            QosReliability,
            QosTime,
        )
        from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
    except ImportError as exc:  # pragma: no cover - gridmap_typestore imported rosbags already
        raise missing_library("rosbags", "GridMap bag export", exc) from exc

    unset = QosTime(sec=0, nsec=0)  # 0 = the middleware default (infinite)
    latched = Qos(
        history=QosHistory.KEEP_LAST,
        depth=1,
        reliability=QosReliability.RELIABLE,
        durability=QosDurability.TRANSIENT_LOCAL,
        deadline=unset,
        lifespan=unset,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=unset,
        avoid_ros_namespace_conventions=False,
    )
    raw = store.serialize_cdr(_message(grid, frame_id, int(stamp_ns), store), GRID_MAP_MSGTYPE)
    with atomic_dir(p) as inner:
        try:
            with Writer(inner, version=BAG_VERSION, storage_plugin=StoragePlugin.SQLITE3) as writer:
                conn = writer.add_connection(
                    topic, GRID_MAP_MSGTYPE, typestore=store, offered_qos_profiles=[latched]
                )
                writer.write(conn, int(stamp_ns), raw)
        except (sqlite3.Error, WriterError) as exc:  # a full disk surfaces as sqlite3's error
            raise write_error(p, exc) from exc
    return p
