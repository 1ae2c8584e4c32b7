from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan import RangeScan
from fuzzyterrain.scan.npz import write_npz
from fuzzyterrain.simulate import (
    GroundTruth,
    read_ground_truth,
    truth_path_for,
    write_ground_truth,
)
from fuzzyterrain.simulate.truth import _payload

Sim = tuple[RangeScan, GroundTruth]


def test_truth__ground_z_and_obstacle_mask(small_close_front: Sim) -> None:
    _, truth = small_close_front
    assert float(truth.ground_z_m(0.0, 0.0)) == pytest.approx(-1.0, abs=1e-7)
    z = truth.ground_z_m(np.array([0.0, 50.0]), np.array([5.0, 0.0]))
    assert np.isfinite(z[0]) and np.isnan(z[1])
    person = truth.obstacles[0]
    assert person.base_z_m == pytest.approx(float(truth.ground_z_m(person.x_m, person.y_m)))
    mask = truth.obstacle_mask([0.05, 0.05, 0.3], [2.94, 3.5, 2.94])
    assert mask.tolist() == [True, False, False]
    assert truth.obstacle_mask(0.3, 2.94, margin_m=0.1)
    assert truth.sensor_height_m == 1.0
    with pytest.raises(ValueError, match="margin_m must be finite and >= 0"):
        truth.obstacle_mask(0.0, 0.0, margin_m=-1.0)


def test_truth__write_read_round_trip(tmp_path: Path, small_close_front: Sim) -> None:
    _, truth = small_close_front
    path = write_ground_truth(tmp_path / "t.npz", truth)
    back = read_ground_truth(path)
    np.testing.assert_array_equal(back.terrain.z_m, truth.terrain.z_m)
    assert (back.terrain.x0_m, back.terrain.cell_m) == (truth.terrain.x0_m, truth.terrain.cell_m)
    np.testing.assert_array_equal(back.surface_id, truth.surface_id)
    assert back.obstacles == truth.obstacles and back.info == truth.info
    x = np.linspace(-11, 11, 101)
    np.testing.assert_array_equal(back.ground_z_m(x, x[::-1]), truth.ground_z_m(x, x[::-1]))
    assert write_ground_truth(tmp_path / "u.npz", back).read_bytes() == path.read_bytes()


def test_truth_path_for__puts_truth_beside_the_scan() -> None:
    assert truth_path_for("out/scan.npz") == Path("out/scan.truth.npz")
    with pytest.raises(ValueError, match=r"scan files must end in '\.npz'"):
        truth_path_for("scan.txt")
    with pytest.raises(ValueError, match=r"ground-truth files must end in '\.npz'"):
        write_ground_truth("t.txt", None)  # type: ignore[arg-type]


def _corrupt(tmp_path: Path, truth: GroundTruth, **changes: object) -> Path:
    payload = _payload(truth)
    for key, value in changes.items():
        if value is None:
            del payload[key]
        else:
            payload[key] = np.asarray(value)
    path = tmp_path / "bad.npz"
    with path.open("wb") as fh:
        write_npz(fh, payload)
    return path


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"ground_z_m": None}, r"missing key\(s\) \['ground_z_m'\]"),
        ({"format": "something/2"}, "format must be 'fuzzyterrain.ground_truth/1'"),
        ({"format": 3}, "format must be a 0-d string"),
        ({"ground_z_m": np.zeros(4, np.float32)}, "ground_z_m must be a 2-D float32 array"),
        ({"grid_cell_m": -1.0}, r"invalid ground truth \(cell_m must be finite, > 0"),
        ({"grid_x0_m": np.array([1.0, 2.0])}, "grid_x0_m must be a finite float scalar"),
        ({"surface_id": np.zeros((2, 2), np.float32)}, "surface_id must be an integer array"),
        (
            {"surface_id": np.zeros((2, 2), np.int16)},
            r"surface_id must be an integer array of shape",
        ),
        ({"obstacles_json": "{not json"}, "invalid ground truth"),
        ({"obstacles_json": json.dumps({"kind": "rock"})}, "must hold a JSON list"),
        ({"obstacles_json": json.dumps([{"kind": "dog"}])}, "unknown obstacle kind 'dog'"),
        ({"obstacles_json": json.dumps([{"kind": "rock", "x_m": 1, "y_m": 2}])}, "must be placed"),
        ({"info_json": json.dumps({"scene": "x"})}, r"invalid ground truth \('seed'\)"),
    ],
)
def test_read_ground_truth__bad_files(
    tmp_path: Path, small_close_front: Sim, changes: dict[str, object], match: str
) -> None:
    path = _corrupt(tmp_path, small_close_front[1], **changes)
    with pytest.raises(ScanFormatError, match=match):
        read_ground_truth(path)


def test_read_ground_truth__missing_and_unreadable_files(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_ground_truth(tmp_path / "nope.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"this is not a zip archive")
    with pytest.raises(ScanFormatError, match="not a readable NPZ archive"):
        read_ground_truth(junk)
    with zipfile.ZipFile(tmp_path / "empty.npz", "w"):
        pass
    with pytest.raises(ScanFormatError, match="missing key"):
        read_ground_truth(tmp_path / "empty.npz")


def test_read_ground_truth__unused_keys_are_never_decoded(
    tmp_path: Path, small_close_front: Sim
) -> None:
    truth = small_close_front[1]
    path = tmp_path / "extra.npz"
    np.savez(path, **_payload(truth), notes=np.array([{"by": "hand"}], dtype=object))
    back = read_ground_truth(path)
    np.testing.assert_array_equal(back.terrain.z_m, truth.terrain.z_m)
    assert back.obstacles == truth.obstacles


def test_simulation_info__numpy_integer_seed_is_an_int(
    tmp_path: Path, small_close_front: Sim
) -> None:
    """A seed from numpy (``rng.integers``) was refused; it is now stored as a Python int, so
    the truth file's JSON takes it."""
    from dataclasses import replace

    from fuzzyterrain.simulate.truth import SimulationInfo

    _, truth = small_close_front
    info = replace(truth.info, seed=np.int64(7))
    assert type(info.seed) is int and info.seed == 7
    back = read_ground_truth(write_ground_truth(tmp_path / "t.npz", replace(truth, info=info)))
    assert back.info.seed == 7
    for bad in (True, -1, 1.0, np.float64(2.0)):
        with pytest.raises(ValueError, match=r"SimulationInfo\.seed must be an int >= 0"):
            SimulationInfo(
                scene=info.scene, seed=bad, scan_time_s=info.scan_time_s, scanner=info.scanner
            )
