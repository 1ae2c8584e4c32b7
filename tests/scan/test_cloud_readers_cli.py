"""Point-cloud files through the CLI: damaged ones give one clear error line, exit 1, no output
left; a bag is read in REP-103 unless told."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from fuzzyterrain.cli.main import main

GRID = (4, 6)


def _text(writers: ModuleType, path: Path) -> bytes:
    data = writers.write_text(path, writers.sample_xyz()).read_bytes()
    return data[: data.rstrip().rfind(b" ")]  # the last line loses its z


def _npy(writers: ModuleType, path: Path) -> bytes:
    np.save(path, writers.sample_xyz())
    return path.read_bytes()[:-8]


def _half(write: Callable[[ModuleType, Path], Path]) -> Callable[[ModuleType, Path], bytes]:
    def truncated(writers: ModuleType, path: Path) -> bytes:
        data = write(writers, path).read_bytes()
        return data[: len(data) // 2]

    return truncated


TRUNCATED: dict[str, Callable[[ModuleType, Path], bytes]] = {
    "pcd": _half(lambda w, p: w.write_pcd(p, w.sample_xyz(organized=True), grid=GRID)),
    "ply": _half(lambda w, p: w.write_ply(p, w.sample_xyz())),
    "las": _half(lambda w, p: w.write_las(p, w.sample_xyz())),
    "laz": _half(lambda w, p: w.write_las(p, w.sample_xyz())),
    "e57": _half(lambda w, p: w.write_e57(p, w.sample_xyz(), grid=None)),
    "xyz": _text,
    "npy": _npy,
    "bag": _half(lambda w, p: w.write_bag(p, [w.sample_xyz()], ros1=True)),
}


@pytest.mark.parametrize("suffix", sorted(TRUNCATED))
def test_map__truncated_file_is_one_error_line_and_no_output(
    tmp_path: Path, writers: ModuleType, capsys: pytest.CaptureFixture[str], suffix: str
) -> None:
    good = tmp_path / "good" / f"scan.{suffix}"
    good.parent.mkdir()
    bad = tmp_path / f"broken.{suffix}"
    bad.write_bytes(TRUNCATED[suffix](writers, good))
    assert 0 < bad.stat().st_size < good.stat().st_size
    out = tmp_path / "out"
    capsys.readouterr()
    assert main(["map", str(bad), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("fuzzyterrain: error:"), err
    assert bad.name in err
    assert "Traceback" not in err
    assert not out.exists()
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_map__a_bag_is_rep103_unless_told(
    tmp_path: Path, writers: ModuleType, capsys: pytest.CaptureFixture[str]
) -> None:
    """A forward-looking lidar in a bag (REP-103: x forward, y left): mapped with no options its
    returns lie ahead (+Y) and get the front universe; ``--frame paper`` keeps the file's axes."""
    from fuzzyterrain import load_map

    rng = np.random.default_rng(3)
    x, y = rng.uniform(2.0, 12.0, 6000), rng.uniform(-5.0, 5.0, 6000)
    xyz = np.column_stack([x, y, -1.0 + 0.05 * x]).astype(np.float32).astype(np.float64)
    bag = writers.write_bag(tmp_path / "fwd.bag", [xyz], ros1=True)
    said = {  # the map's axes are the paper's either way: the text says how the input was turned
        "rep103": "; frame rep103 (input x forward, y left; the map's X right = -y, Y forward = x)"
        ", origin at the scanner, ROS frame_id 'sensor'\n",  # the message's frame: the map is in it
        "paper": "; frame paper, origin at the scanner\n",
    }
    for options, convention, universe in [
        ([], "rep103", "front"),
        (["--frame", "paper"], "paper", "extent"),  # returns along +X: no view ahead
    ]:
        out = tmp_path / f"out{convention}"
        capsys.readouterr()
        assert main(["map", str(bag), "--out", str(out), "--format", "json", *options]) == 0
        assert said[convention] in capsys.readouterr().out
        summary = json.loads((out / "summary.json").read_text())
        assert summary["frame"]["convention"] == convention
        assert summary["universe"].startswith(universe)
        fmap = load_map(out / "map.json")
        assert fmap.frame.convention == convention
    # the default map is the plane turned: H(X, Y) = -1 + 0.05 Y at X = -y, Y = x
    fmap = load_map(tmp_path / "outrep103" / "map.json")
    probe_x, probe_y = np.array([-3.0, 0.0, 3.0, 1.0]), np.array([4.0, 6.0, 8.0, 10.0])
    np.testing.assert_allclose(fmap.elevation(probe_x, probe_y), -1.0 + 0.05 * probe_y, atol=2e-3)


def _gridmap_header(folder: Path) -> tuple[str, int, int]:
    """``(header.frame_id, header.stamp in ns, record time in ns)`` of a written GridMap bag."""
    from rosbags.rosbag2 import Reader

    from fuzzyterrain.export.gridmap import GRID_MAP_MSGTYPE, gridmap_typestore

    with Reader(folder) as reader:
        ((_, record_ns, raw),) = list(reader.messages())
    header = gridmap_typestore().deserialize_cdr(raw, GRID_MAP_MSGTYPE).header
    return header.frame_id, header.stamp.sec * 10**9 + header.stamp.nanosec, record_ns


def test_map__a_bag_maps_in_its_message_frame_and_stamp(
    tmp_path: Path, writers: ModuleType
) -> None:
    """Was: every GridMap in frame ``map`` at stamp 0. Mapped with no options, a bag's map is its
    message's frame turned to the paper's axes, and the GridMap (REP-103 axes) is that frame
    exactly: it carries the message's frame_id and stamp. With a transform the frame is the
    transform's, unnamed (``map``); ``--frame-id`` names it."""
    pytest.importorskip("rosbags")
    rng = np.random.default_rng(4)
    x, y = rng.uniform(2.0, 12.0, 4000), rng.uniform(-5.0, 5.0, 4000)
    xyz = np.column_stack([x, y, -1.0 + 0.05 * x])
    bag = writers.write_bag(tmp_path / "b.bag", [xyz, xyz], ros1=True, frame_id="/lidar")
    stamp_ns = 101 * 10**9 + 250_000_007  # message 1's header.stamp (recorded at 2 s)
    shift = tmp_path / "tf.txt"
    shift.write_text("1 0 0 0\n0 1 0 0\n0 0 1 0.5\n0 0 0 1\n")
    for options, frame_id in [
        ([], "lidar"),
        (["--transform", str(shift)], "map"),
        (["--frame-id", "odom"], "odom"),
    ]:
        out = tmp_path / f"out_{frame_id}"
        args = ["map", str(bag), "--index", "1", "--format", "json,gridmap", *options]
        assert main([*args, "--out", str(out), "--quiet"]) == 0
        for name in ("map.json", "summary.json"):  # was (in review): summary.json kept "lidar"
            frame = json.loads((out / name).read_text())["frame"]
            assert frame["frame_id"] == frame_id
            assert frame["stamp"] == {"sec": 101, "nanosec": 250_000_007}
        assert _gridmap_header(out / "map_gridmap") == (frame_id, stamp_ns, stamp_ns)
    out = tmp_path / "out_ply"  # not a bag: no stamp, frame map
    ply = writers.write_ply(tmp_path / "c.ply", xyz)
    assert main(["map", str(ply), "--format", "json,gridmap", "--out", str(out), "--quiet"]) == 0
    assert json.loads((out / "map.json").read_text())["frame"]["stamp"] is None
    assert _gridmap_header(out / "map_gridmap") == ("map", 0, 0)


def test_load_scan_scene__a_bag_is_rep103_unless_told(tmp_path: Path, writers: ModuleType) -> None:
    """What ``reproduce`` reads: the same default as ``map``."""
    from fuzzyterrain.evaluation.scenes import load_scan_scene

    xyz = writers.sample_xyz()
    folder = writers.write_bag(tmp_path / "b2", [xyz], ros1=False, mcap=True)
    for path in (folder, next(folder.glob("*.mcap"))):  # the ROS 2 bag and its storage file
        scan = load_scan_scene(path).scan
        assert scan.pose is not None and scan.pose.convention == "rep103"
        np.testing.assert_allclose(
            scan.xyz_m[:, :2], np.column_stack([-xyz[:, 1], xyz[:, 0]]), atol=1e-6
        )
    assert load_scan_scene(folder, frame="paper").scan.pose.convention == "paper"
