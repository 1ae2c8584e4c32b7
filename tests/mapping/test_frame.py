"""The map's frame: recorded from the reader's pose, validated, written to map.json version 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.cli.main import main
from fuzzyterrain.errors import InputWarning
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.frame import MapFrame, frame_of, moved_origin_m
from fuzzyterrain.mapping.pipeline import build_map
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers import read_point_cloud

_SHIFT = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.25], [0.0, 0.0, 0.0, 1.0]]


def _cloud_file(tmp_path: Path, dx: float = 0.0, dy: float = 0.0) -> Path:
    """A plane z = -1 m, 0.25 m apart, in front of a scanner at (dx, dy, 0) in the file."""
    x, y = np.meshgrid(np.arange(-5, 5.01, 0.25), np.arange(0.5, 8.01, 0.25), indexing="ij")
    pts = np.column_stack([x.ravel() + dx, y.ravel() + dy, np.full(x.size, -1.0)])
    p = tmp_path / "cloud.xyz"
    np.savetxt(p, pts)
    return p


def test_frame_of__without_transform_the_origin_is_the_scanner(tmp_path: Path) -> None:
    cloud = read_point_cloud(_cloud_file(tmp_path, 100.0, 200.0), origin_m=(100.0, 200.0, 0.0))
    frame = frame_of(cloud, universe="front")
    assert (frame.origin, frame.convention) == ("scanner", "paper")
    expected = np.eye(4)
    expected[:3, 3] = (-100.0, -200.0, 0.0)
    np.testing.assert_array_equal(frame.map_from_input, expected)
    np.testing.assert_array_equal(frame.scanner_origin_input_m, [100.0, 200.0, 0.0])
    assert frame.description.endswith("origin at the scanner's optical centre; metres")


def test_frame_of__a_transform_sets_the_origin_and_is_recorded(tmp_path: Path) -> None:
    """The case map.json version 1 got wrong: it said "origin at the scanner" after a transform."""
    cloud = read_point_cloud(_cloud_file(tmp_path), transform=_SHIFT, frame="rep103")
    result = build_map(cloud, MapConfig.paper(k=2, p=None))
    frame = result.map.frame
    assert (frame.origin, frame.convention) == ("transform", "rep103")
    # REP-103 -> paper: X = -y, Y = x; the scanner (file origin) lands at (0, 0, 1.25).
    np.testing.assert_array_equal(frame.scanner_origin_m, [0.0, 0.0, 1.25])
    np.testing.assert_array_equal(
        frame.map_from_input[:3], [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 1.25]]
    )
    assert "REP-103" in frame.description and "X, Y, Z = 0, 0, 1.25 m" in frame.description
    assert frame.universe == (
        "front: fixed, x in [-u_max_m, u_max_m], y in [0, u_max_m], u_max_m = 10 m; cell 0.1 m"
    )


def test_build_map__a_far_origin_given_is_the_maps_origin(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An origin too far from the points to be a scanner's: the map uses all points, about that
    origin (the reader moved them by -origin). Was: "origin at the origin of the input's
    coordinates" in map.json and "the input's coordinates" in the CLI, with the universe at
    x = -505 ... -495 m."""
    path = _cloud_file(tmp_path)
    with pytest.warns(
        InputWarning,
        match=r"no scanner position: a map uses all points, on their "
        r"extent, about that origin\.",
    ):
        cloud = read_point_cloud(path, origin_m=(500.0, 0.0, 0.0))
    frame = build_map(cloud).map.frame
    assert frame.origin == "input"
    np.testing.assert_array_equal(frame.map_from_input[:3, 3], [-500.0, 0.0, 0.0])
    assert "origin at the input's point X, Y, Z = 500, 0, 0 m" in frame.description
    for origin, words in [
        ("500,0,0", "the input's coordinates about their point X, Y, Z = 500, 0, 0 m"),
        ("0,0,0", "origin at the scanner"),
    ]:
        out = tmp_path / origin
        args = ["map", str(path), "--origin", origin, "--out", str(out), "--format", "json"]
        assert main(args) == 0
        assert f"frame paper, {words}\n" in capsys.readouterr().out
    description = json.loads((tmp_path / "500,0,0" / "map.json").read_text())["frame"][
        "description"
    ]
    assert "origin at the input's point X, Y, Z = 500, 0, 0 m" in description


def test_frame_of__an_array_cloud_is_in_its_own_coordinates() -> None:
    cloud = PointCloud(np.array([[0.0, 1.0, -1.0], [1.0, 2.0, -1.0]]), origin_m=[0.0, 0.0, 0.5])
    frame = frame_of(cloud, universe="front")
    assert frame.origin == "input" and frame.scanner_origin_m.tolist() == [0.0, 0.0, 0.5]
    assert frame_of(PointCloud(np.ones((1, 3))), universe="front").origin == "scanner"


_STAMP_NS = 1_700_000_000_500_000_001


@pytest.mark.parametrize(
    ("message_frame", "options", "frame_id"),
    [
        ("os_sensor", {}, "os_sensor"),  # REP-103, no transform: the GridMap is in that frame
        ("/velodyne", {}, "velodyne"),  # a ROS 1 name, as tf2 spells it
        ("", {}, "map"),  # no name
        ("os_sensor", {"frame": "paper"}, "map"),  # axes not REP-103: the GridMap is turned
        ("os_sensor", {"origin_m": [0.0, 0.0, 1.0]}, "map"),  # moved off the frame's origin
        ("os_sensor", {"transform": np.eye(4)}, "map"),  # the frame of the transform, unnamed
    ],
)
def test_frame_of__names_the_map_after_the_message_frame_it_is_in(
    tmp_path: Path, message_frame: str, options: dict[str, object], frame_id: str
) -> None:
    """Catches a frame_id taken from the message whatever the axes or origin (a GridMap then
    drawn turned or shifted in ROS tools), and a stamp lost on the way."""
    from fuzzyterrain.scan.header import MessageHeader

    xyz = np.array([[2.0, 1.0, -1.0], [3.0, -1.0, -1.0], [4.0, 0.0, -1.0]])
    raw = PointCloud(xyz, header=MessageHeader(message_frame, _STAMP_NS))
    cloud = _as_read(
        tmp_path,
        raw,
        frame=options.get("frame", "rep103"),
        **{k: v for k, v in options.items() if k != "frame"},
    )
    frame = frame_of(cloud, universe="front")
    assert (frame.frame_id, frame.stamp_ns) == (frame_id, _STAMP_NS)
    assert frame_of(PointCloud(xyz), universe="front").stamp_ns is None


_RAISED = np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.5], [0, 0, 0, 1]])


@pytest.mark.parametrize(
    ("options", "kept"),
    [
        ({"frame": "paper"}, True),  # the map is in the file's coordinates
        ({"frame": "rep103"}, False),  # turned
        ({"frame": "paper", "origin_m": [1.0, 0.0, 0.0]}, False),  # moved
        ({"frame": "paper", "transform": np.eye(4)}, True),  # an identity moves nothing
        ({"frame": "paper", "transform": _RAISED}, False),  # the robot frame's
    ],
)
def test_frame_of__keeps_the_files_crs_only_in_its_coordinates(
    tmp_path: Path, options: dict[str, object], kept: bool
) -> None:
    """Catches a CRS carried into a turned or moved frame (a GeoTIFF then misplaced on the
    Earth)."""
    xyz = np.array([[5e5, 4e6, 1.0], [5e5 + 5, 4e6, 1.0], [5e5, 4e6 + 5, 1.0]])
    raw = PointCloud(xyz, crs="EPSG:32614")
    with pytest.warns(InputWarning):  # far from the scanner origin (0, 0, 0)
        cloud = _as_read(tmp_path, raw, **options)
    assert frame_of(cloud, universe="extent").crs == ("EPSG:32614" if kept else None)
    with pytest.raises(ValueError, match="crs applies to a map in the input's coordinates"):
        MapFrame(crs="EPSG:32614", map_from_input=np.diag([-1.0, -1.0, 1.0, 1.0]))
    with pytest.raises(TypeError, match="crs must be a str or None, got int"):
        MapFrame(crs=32614)  # type: ignore[arg-type]


def _as_read(tmp_path: Path, cloud: PointCloud, **options: object) -> PointCloud:
    """``cloud`` as :func:`read_point_cloud` returns a file holding it (with ``options``)."""
    from unittest import mock

    path = tmp_path / "scan.bag"  # its reader replaced: a bag's header, any file's pose
    path.write_bytes(b"")
    with mock.patch("fuzzyterrain.scan.readers.dispatch._read_input", return_value=cloud):
        return read_point_cloud(path, **options)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"convention": "enu"}, ValueError, r"convention must be one of \['paper', 'rep103'\]"),
        ({"origin": "robot"}, ValueError, r"origin must be one of \['scanner', 'transform'"),
        ({"frame_id": 3}, TypeError, "frame_id must be a str, got int"),
        ({"frame_id": ""}, ValueError, "frame_id must be a non-empty frame name"),
        ({"scanner_origin_m": [1.0, 0, 0]}, ValueError, "must be 0 when origin is 'scanner'"),
        ({"scanner_origin_m": [np.nan, 0, 0]}, ValueError, "scanner_origin_m must be finite"),
        ({"map_from_input": np.eye(3)}, ValueError, r"map_from_input must be a real \(4, 4\)"),
        ({"map_from_input": 2 * np.eye(4)}, ValueError, "map_from_input must be a rigid"),
        ({"stamp_ns": 1e18}, TypeError, r"stamp_ns must be an int \(nanoseconds since the epoch"),
        ({"stamp_ns": -5}, ValueError, r"stamp_ns must be in \[0, 2\*\*31 · 1e9\) ns, got -5"),
    ],
)
def test_map_frame__bad_values_are_refused(
    kwargs: dict[str, object], error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        MapFrame(**kwargs)  # type: ignore[arg-type]


def test_map_cmd__frame_id_and_transform_end_up_in_map_json(tmp_path: Path) -> None:
    cloud = _cloud_file(tmp_path)
    tf = tmp_path / "tf.txt"
    tf.write_text("\n".join(" ".join(map(str, row)) for row in _SHIFT) + "\n")
    argv = ["map", str(cloud), "--out", str(tmp_path / "out"), "--format", "json", "--quiet"]
    argv += ["--transform", str(tf), "--frame-id", "odom", "--p", "none", "--k", "2"]
    assert main(argv) == 0
    data = json.loads((tmp_path / "out" / "map.json").read_text())
    assert data["version"] == 2
    assert data["frame"]["frame_id"] == "odom" and data["frame"]["origin"] == "transform"
    assert data["frame"]["scanner_origin_input_m"] == [0.0, 0.0, 0.0]
    assert data["frame"]["scanner_origin_m"] == [0.0, 0.0, 1.25]
    assert data["frame"]["map_from_input"] == _SHIFT


def test_map__a_far_pcd_viewpoint_is_named_as_the_files_own_origin(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Without --origin the reader moves the points by the file's VIEWPOINT; the CLI line names
    the point, not --origin (was: "about the origin given (--origin)")."""
    pts = np.loadtxt(_cloud_file(tmp_path))
    header = (
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        f"WIDTH {len(pts)}\nHEIGHT 1\nVIEWPOINT 500 0 0 1 0 0 0\nPOINTS {len(pts)}\nDATA ascii\n"
    )
    pcd = tmp_path / "far.pcd"
    pcd.write_text(header + "\n".join(" ".join(f"{v:g}" for v in p) for p in pts) + "\n")
    assert main(["map", str(pcd), "--out", str(tmp_path / "o"), "--format", "json"]) == 0
    out, err = capsys.readouterr()
    assert "a map uses all points, on their extent, about that origin." in err
    assert "frame paper, the input's coordinates about their point X, Y, Z = 500, 0, 0 m\n" in out
    assert "--origin" not in out


def test_moved_origin_m__is_the_input_point_mapped_to_zero() -> None:
    c, s = np.cos(0.5), np.sin(0.5)
    matrix = np.array([[c, -s, 0, 1.0], [s, c, 0, 2.0], [0, 0, 1, 3.0], [0, 0, 0, 1]])
    at = moved_origin_m(matrix)
    assert at is not None
    np.testing.assert_allclose(matrix[:3, :3] @ at + matrix[:3, 3], 0.0, atol=1e-15)
    assert moved_origin_m(np.eye(4)) is None
