from __future__ import annotations

import io
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyterrain.cli.main import main
from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.evaluation.scenes import load_scan_scene
from fuzzyterrain.scan import RangeScan, read_scan, scan_from_arrays, write_scan
from fuzzyterrain.simulate.truth import read_ground_truth


def _arrays() -> dict[str, np.ndarray]:
    rng = np.full((3, 4), 2.0, dtype=np.float32)
    rng[0, 0] = np.nan
    return {
        "range_m": rng,
        "phi_rad": np.linspace(-0.5, 0.5, 4),
        "psi_rad": np.linspace(-0.3, 0.1, 3),
        "sensor_height_m": np.array(1.0),
    }


def test_write_read__round_trip_is_exact(tmp_path: Path) -> None:
    a = _arrays()
    scan = RangeScan(
        range_m=a["range_m"], phi_rad=a["phi_rad"], psi_rad=a["psi_rad"], sensor_height_m=1.25
    )
    path = write_scan(tmp_path / "s.npz", scan, extra={"scene": np.array("demo")})
    back = read_scan(path)
    np.testing.assert_array_equal(back.range_m, scan.range_m)
    np.testing.assert_array_equal(back.phi_rad, scan.phi_rad)
    np.testing.assert_array_equal(back.psi_rad, scan.psi_rad)
    assert back.sensor_height_m == 1.25
    with np.load(path) as data:
        assert data["range_m"].dtype == np.float32
        assert data["phi_rad"].dtype == np.float64
        assert str(data["scene"]) == "demo"


def test_write__equal_scans_give_identical_bytes(tmp_path: Path) -> None:
    a = _arrays()
    scan = RangeScan(range_m=a["range_m"], phi_rad=a["phi_rad"], psi_rad=a["psi_rad"])
    one = write_scan(tmp_path / "a.npz", scan).read_bytes()
    two = write_scan(tmp_path / "b.npz", scan).read_bytes()
    assert one == two


def test_write__rejects_other_suffix_and_key_collisions(tmp_path: Path) -> None:
    a = _arrays()
    scan = RangeScan(range_m=a["range_m"], phi_rad=a["phi_rad"], psi_rad=a["psi_rad"])
    with pytest.raises(ValueError, match=r"end in '\.npz'"):
        write_scan(tmp_path / "s.bin", scan)
    with pytest.raises(ValueError, match="collides"):
        write_scan(tmp_path / "s.npz", scan, extra={"range_m": np.zeros(1)})
    assert not list(tmp_path.iterdir())


def test_read__real_pitching_sick_scan() -> None:
    path = (
        Path(__file__).resolve().parents[2].parent / "shared/data/pitching-sick-indoor/scan000.npz"
    )
    if not path.exists():
        pytest.skip(f"shared data not present at {path}")
    scan = read_scan(path, max_range_m=80.0)
    assert scan.shape == (226, 360)
    assert np.isnan(scan.sensor_height_m)
    assert 0 < scan.n_returns < 226 * 360


def _write(path: Path, arrays: dict[str, np.ndarray]) -> Path:
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda a: a.pop("phi_rad"), r"missing key\(s\) \['phi_rad'\]"),
        (lambda a: a.update(range_m=np.ones((3, 5), np.float32)), r"got \(3, 5\)"),
        (lambda a: a.update(range_m=np.ones((3, 4), np.int16)), "floating-point array"),
        (lambda a: a.update(psi_rad=np.array([0.1, 0.1, 0.2])), "strictly monotonic"),
        (lambda a: a.update(psi_rad=np.array([0.1, np.inf, 0.2])), "finite"),
        (lambda a: a.update(range_m=np.full((3, 4), np.nan, np.float32)), "no valid return"),
        (lambda a: a.update(sensor_height_m=np.array("high")), "numeric scalar"),
    ],
)
def test_read__rejects_malformed_files_naming_file_and_problem(
    tmp_path: Path, change: object, match: str
) -> None:
    a = _arrays()
    change(a)  # type: ignore[operator]
    path = _write(tmp_path / "bad.npz", a)
    with pytest.raises(ScanFormatError, match=match) as info:
        read_scan(path)
    assert "bad.npz" in str(info.value)


def test_read__rejects_non_npz_and_truncated_files(tmp_path: Path) -> None:
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip at all")
    with pytest.raises(ScanFormatError, match=r"junk\.npz: not a readable NPZ"):
        read_scan(junk)
    good = _write(tmp_path / "good.npz", _arrays()).read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(good[: len(good) // 2])
    with pytest.raises(ScanFormatError, match=r"cut\.npz"):
        read_scan(cut)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_scan(tmp_path / "missing.npz")
    assert zipfile.is_zipfile(tmp_path / "good.npz")


def test_read__object_arrays_are_refused_without_unpickling(tmp_path: Path) -> None:
    a = _arrays()
    a["range_m"] = np.array([[object()] * 4] * 3, dtype=object)
    path = tmp_path / "pickle.npz"
    np.savez(path, **a)
    with pytest.raises(ScanFormatError, match=r"pickle\.npz"):
        read_scan(path)


def test_write_read__range_limits_travel_with_the_file(tmp_path: Path) -> None:
    rng = np.full((3, 4), 2.0, dtype=np.float32)
    rng[0, :3] = [45.0, 60.0, 0.3]
    scan = RangeScan(
        range_m=rng,
        phi_rad=np.linspace(-0.5, 0.5, 4),
        psi_rad=np.linspace(-0.3, 0.1, 3),
        min_range_m=0.5,
        max_range_m=80.0,
    )
    back = read_scan(write_scan(tmp_path / "far.npz", scan))
    assert back.n_returns == scan.n_returns == 11
    assert (back.min_range_m, back.max_range_m) == (0.5, 80.0)
    assert read_scan(tmp_path / "far.npz", max_range_m=50.0).n_returns == 10  # explicit wins


def test_read__bad_stored_range_limits_name_the_file(tmp_path: Path) -> None:
    a = _arrays()
    a["min_range_m"] = np.array(np.nan)
    path = _write(tmp_path / "limits.npz", a)
    with pytest.raises(
        ScanFormatError, match=r"limits\.npz: stored min_range_m must be a finite number"
    ):
        read_scan(path)


def test_read__stored_max_range_above_the_bound_names_the_file(tmp_path: Path) -> None:
    a = _arrays()
    a["max_range_m"] = np.array(1e300)
    path = _write(tmp_path / "limits.npz", a)
    with pytest.raises(
        ScanFormatError, match=r"limits\.npz: stored max_range_m must be a finite number >= 0 and"
    ):
        read_scan(path)


def test_write_read__upper_case_suffix(tmp_path: Path) -> None:
    scan = read_scan(_write(tmp_path / "a.npz", _arrays()))
    back = read_scan(write_scan(tmp_path / "S.NPZ", scan))
    np.testing.assert_array_equal(back.range_m, scan.range_m)


def _scan() -> RangeScan:
    a = _arrays()
    return RangeScan(range_m=a["range_m"], phi_rad=a["phi_rad"], psi_rad=a["psi_rad"])


def _npy_named_npz(tmp_path: Path) -> Path:
    np.save(tmp_path / "scan.npy", np.zeros((3, 4), dtype=np.float32))
    return (tmp_path / "scan.npy").rename(tmp_path / "scan.npz")


@pytest.mark.parametrize(
    "reader",
    [read_scan, read_ground_truth, load_scan_scene],
    ids=["read_scan", "read_ground_truth", "load_scan_scene"],
)
def test_read__npy_renamed_npz_says_so(tmp_path: Path, reader: Callable[[Path], object]) -> None:
    path = _npy_named_npz(tmp_path)
    with pytest.raises(
        ScanFormatError, match=r"scan\.npz: not an NPZ archive \(it is a single \.npy array\)\."
    ):
        reader(path)


@pytest.mark.parametrize("command", ["map", "reproduce"])
def test_cli__npy_renamed_npz_is_one_error_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    path = _npy_named_npz(tmp_path)
    assert main([command, str(path), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert err == f"fuzzyterrain: error: {path}: not an NPZ archive (it is a single .npy array).\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scan.npz"]


def test_read__unused_keys_are_never_decoded(tmp_path: Path) -> None:
    a = _arrays()
    a["metadata"] = np.array([{"robot": "husky"}], dtype=object)  # needs unpickling to read
    path = tmp_path / "extra.npz"
    np.savez(path, **a)
    scan = read_scan(path)
    np.testing.assert_array_equal(scan.range_m, a["range_m"])
    assert scan.sensor_height_m == 1.0


def test_read__member_claiming_a_huge_array_is_a_format_error(tmp_path: Path) -> None:
    header = io.BytesIO()
    huge = {"descr": "<f4", "fortran_order": False, "shape": (200_000, 1_000_000)}  # 745 GiB
    np.lib.format.write_array_header_1_0(header, huge)
    path = tmp_path / "huge.npz"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("range_m.npy", header.getvalue() + bytes(16))
    with pytest.raises(ScanFormatError, match=r"huge\.npz: "):
        read_scan(path)


@settings(max_examples=200, deadline=None, derandomize=True, database=None)
@given(data=st.data())
def test_read__damaged_files_give_only_format_errors(data: st.DataObject) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = write_scan(Path(tmp) / "s.npz", _scan())
        raw = bytearray(path.read_bytes())
        for _ in range(data.draw(st.integers(1, 4))):
            raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
        path.write_bytes(bytes(raw[: data.draw(st.integers(0, len(raw)))]))
        try:
            read_scan(path)
        except ScanFormatError as exc:
            message = str(exc)
        else:  # the damage missed everything that is checked
            message = str(path)
        assert str(path) in message


def test_read__path_of_wrong_type_is_a_type_error() -> None:
    with pytest.raises(
        TypeError, match=r"path must be a path \(str or os\.PathLike\), got NoneType"
    ):
        read_scan(None)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"scan": None}, TypeError, "scan must be a RangeScan, got NoneType"),
        ({"scan": _arrays()}, TypeError, "scan must be a RangeScan, got dict"),
        ({"path": None}, TypeError, r"path must be a path \(str or os\.PathLike\), got NoneType"),
        ({"extra": [1, 2]}, TypeError, "extra must be None or a mapping of str to array, got list"),
        ({"extra": {3: np.zeros(1)}}, TypeError, "extra keys must be str, got int 3"),
        (
            {"extra": {"meta": np.array([{}], dtype=object)}},
            ValueError,
            r"extra\['meta'\] must be a numeric or string array, got dtype object",
        ),
    ],
)
def test_write__rejects_wrong_types_and_leaves_no_file(
    tmp_path: Path, kwargs: dict[str, object], error: type[Exception], match: str
) -> None:
    args: dict[str, object] = {"path": tmp_path / "s.npz", "scan": _scan(), "extra": None}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        write_scan(args["path"], args["scan"], extra=args["extra"])  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


def test_scan_from_arrays__converts_array_likes_and_checks_types() -> None:
    a = {key: value.tolist() for key, value in _arrays().items()}
    scan = scan_from_arrays(a)
    np.testing.assert_array_equal(scan.range_m, _arrays()["range_m"])
    assert scan.sensor_height_m == 1.0
    with pytest.raises(TypeError, match="arrays must be a mapping of str to array, got NoneType"):
        scan_from_arrays(None)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="source must be a str, got int"):
        scan_from_arrays(_arrays(), source=3)  # type: ignore[arg-type]


def test_read_scan__a_truth_file_says_what_it_is(tmp_path: Path) -> None:
    """A new user's trial mapped ``scan.truth.npz``: the missing keys now say the file is a
    simulated scan's ground truth (a scan named so is refused by ``simulate``)."""
    from fuzzyterrain.simulate import (
        ScannerConfig,
        SimulationConfig,
        simulate_scan,
        write_simulation,
    )

    scan, truth = simulate_scan(SimulationConfig(scene="none", scanner=ScannerConfig(dpsi_deg=4.0)))
    _, truth_path = write_simulation(tmp_path / "s.npz", scan, truth)
    with pytest.raises(ScanFormatError, match=r"s\.truth\.npz: missing key\(s\) .*\(this name is a "
                       r"simulated scan's ground truth: map the scan beside it\)\.$"):  # fmt: skip
        read_scan(truth_path)
    other = _write(tmp_path / "other.npz", {"x": np.zeros(3)})
    with pytest.raises(ScanFormatError, match=r"needs \['range_m', 'phi_rad', 'psi_rad'\]\.$"):
        read_scan(other)
