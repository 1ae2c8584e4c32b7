from __future__ import annotations

import dataclasses
import json
import re
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyterrain.errors import MapFormatError
from fuzzyterrain.export.grid import sample_grid, write_grid
from fuzzyterrain.export.map_json import load_map, map_to_dict, save_map
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.mapping.elevation_map import FuzzyElevationMap
from fuzzyterrain.mapping.frame import MapFrame
from fuzzyterrain.mapping.layers import SurfaceLayer

DATA = Path(__file__).parent / "data"
_TURN = [[0.0, -1.0, 0.0, 1.5], [1.0, 0.0, 0.0, -2.0], [0.0, 0.0, 1.0, 0.25], [0.0, 0.0, 0.0, 1.0]]
_FRAME = MapFrame(
    convention="rep103",
    frame_id="base_link",
    origin="transform",
    scanner_origin_m=[0.5, 1.0, 0.75],
    map_from_input=_TURN,
    universe="fixed: u_max_m = 10 m",
    stamp_ns=1_700_000_001_250_000_001,  # beyond float64's 2**53: kept as a JSON integer
)


def _map() -> FuzzyElevationMap:
    part = UnevenPartition.geometric()
    rng = np.random.default_rng(0)
    h = SugenoSurface(part, rng.normal(-1, 0.1, part.shape))
    v = SugenoSurface(part, rng.uniform(0, 1, part.shape))
    m = FuzzyElevationMap(
        h, v, v_min=0.2, training_points=123, cell_m=0.1, elevation_limits_m=(-1.5, -0.5)
    )
    rough = SugenoSurface(part, rng.uniform(0, 0.1, part.shape))
    return m.with_layer("roughness_m", rough, unit="m", description="a test layer").with_frame(
        _FRAME
    )


def test_save_load__round_trip_is_exact(tmp_path: Path) -> None:
    m = _map()
    back = load_map(save_map(tmp_path / "map.json", m))
    np.testing.assert_array_equal(
        back.elevation_surface.consequents, m.elevation_surface.consequents
    )
    np.testing.assert_array_equal(
        back.reliability_surface.consequents, m.reliability_surface.consequents
    )
    np.testing.assert_array_equal(back.partition.x.peaks_m, m.partition.x.peaks_m)
    assert back.v_min == 0.2 and back.training_points == 123
    assert back.elevation_limits_m == (-1.5, -0.5)
    assert back.frame.same_as(_FRAME) and list(back.layers) == list(m.layers)
    layer, original = back.layers["roughness_m"], m.layers["roughness_m"]
    assert isinstance(layer, SurfaceLayer) and isinstance(original, SurfaceLayer)
    assert (layer.unit, layer.description) == ("m", "a test layer")
    np.testing.assert_array_equal(layer.surface.consequents, original.surface.consequents)


def test_save__a_folder_is_named_as_one(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Was: "could not write '.': Device or resource busy." (and "Is a directory" for another
    folder), after the temporary file was written beside it."""
    from fuzzyterrain.errors import OutputWriteError

    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()
    for folder in (".", "out"):
        with pytest.raises(OutputWriteError, match=rf"^could not write '{folder}': it is a folder"):
            save_map(folder, _map())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"] and not any(
        (tmp_path / "out").iterdir()
    )


def test_save_load__a_map_in_utm_coordinates_round_trips(tmp_path: Path) -> None:
    """Was: a map of a UTM cloud (northings 4.9e6 m, an "extent" universe) was written but not
    read back (peaks were limited to 1e6 m)."""
    base = UnevenPartition.geometric()
    x0, y0 = 515_386.0, 4_918_362.0
    part = UnevenPartition.from_peaks(base.x.peaks_m + x0, base.y.peaks_m + y0)
    m = FuzzyElevationMap(
        SugenoSurface(part, np.full(part.shape, 2325.0)),
        SugenoSurface(part, np.ones(part.shape)),
        training_points=10,
    )
    back = load_map(save_map(tmp_path / "map.json", m))
    np.testing.assert_array_equal(back.partition.y.peaks_m, part.y.peaks_m)
    assert back.elevation(x0 + 1.0, y0 + 2.0) == pytest.approx(2325.0, abs=1e-9)


def test_save__schema_is_the_documented_contract(tmp_path: Path) -> None:
    data = json.loads(save_map(tmp_path / "map.json", _map()).read_text())
    assert data["format"] == "fuzzyterrain.map" and data["version"] == 2
    assert data["sugeno_order"] == 0 and data["u_max_m"] == 10.0
    assert len(data["x_peaks_m"]) == 15 and len(data["y_peaks_m"]) == 8
    a = np.array(data["elevation_consequents_m"])
    assert a.shape == (15, 8)  # row i = x-MF i, column j = y-MF j
    assert np.array(data["reliability_consequents"]).shape == (15, 8)
    assert data["rules"] == 120 and data["parameters"] == 143
    assert data["frame"] == {
        "description": "X right, Y forward, Z up; origin at the origin of the REP-103 (x forward, "
        "y left, z up) frame of the transform (the scanner at X, Y, Z = 0.5, 1, 0.75 m); metres",
        "axes": "X right, Y forward, Z up",
        "convention": "rep103",
        "frame_id": "base_link",
        "origin": "transform",
        "scanner_origin_m": [0.5, 1.0, 0.75],
        "scanner_origin_input_m": [3.0, 1.0, 0.5],  # R^T (o - t), by hand
        "map_from_input": _TURN,
        "stamp": {"sec": 1_700_000_001, "nanosec": 250_000_001},
    }
    assert data["universe_m"] == {
        "x": [-10.0, 10.0],
        "y": [0.0, 10.0],
        "chosen": "fixed: u_max_m = 10 m",
    }
    assert list(data["layers"]) == ["roughness_m"]
    entry = data["layers"]["roughness_m"]
    assert (entry["unit"], entry["description"]) == ("m", "a test layer")
    assert np.array(entry["consequents"]).shape == (15, 8)


def test_load__version_1_golden_file_loads_in_the_default_frame() -> None:
    """``data/map_v1.json``: ``save_map`` of version 1 (main at 851a3e8) applied to ``_SMALL``."""
    back = load_map(DATA / "map_v1.json")
    assert _same_map(back, _SMALL)
    assert back.frame.same_as(MapFrame()) and back.extra_layers == ()


def test_load__version_1_frame_must_be_its_string(tmp_path: Path) -> None:
    data = json.loads((DATA / "map_v1.json").read_text())
    data["frame"] = "Z down"
    p = tmp_path / "map.json"
    p.write_text(json.dumps(data))
    match = (
        r"'frame' must be \"X right, .*\" \(the frame of fuzzyterrain\.map version 1\), got a "
        r"string 'Z down'\."
    )
    with pytest.raises(MapFormatError, match=rf"^{re.escape(str(p))}: {match}"):
        load_map(p)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("{not json", "not valid JSON"),
        ('{"format": "other"}', "not a fuzzyterrain.map file"),
        (
            '{"format": "fuzzyterrain.map", "version": 3, "sugeno_order": 0}',
            r"unsupported version \('version' is 3\); expected 1 or 2\.",
        ),
        (
            '{"format": "fuzzyterrain.map", "version": 1, "sugeno_order": 0}',
            "missing key 'x_peaks_m'",
        ),
    ],
)
def test_load__rejects_malformed_files(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "bad.json"
    p.write_text(text)
    with pytest.raises(MapFormatError, match=match):
        load_map(p)


def test_load__rejects_inconsistent_arrays(tmp_path: Path) -> None:
    p = save_map(tmp_path / "map.json", _map())
    data = json.loads(p.read_text())
    data["elevation_consequents_m"] = data["elevation_consequents_m"][:-1]
    p.write_text(json.dumps(data))
    with pytest.raises(
        MapFormatError,
        match=r"map\.json: 'elevation_consequents_m' must be a list of 15 rows .*length 14\.",
    ):
        load_map(p)
    with pytest.raises(FileNotFoundError):
        load_map(tmp_path / "nope.json")


def test_sample_grid__values_and_file(tmp_path: Path) -> None:
    m = _map()
    grid = sample_grid(m, step_m=0.5)
    assert grid.x_m.size == 41 and grid.y_m.size == 21
    assert grid.elevation_m.shape == (41, 21)
    np.testing.assert_allclose(grid.elevation_m[7, 3], m.elevation(grid.x_m[7], grid.y_m[3]))
    masked = grid.reliability < m.v_min
    assert np.all(np.isnan(grid.masked_elevation_m[masked]))
    np.testing.assert_array_equal(grid.masked_elevation_m[~masked], grid.elevation_m[~masked])
    with np.load(write_grid(tmp_path / "grid.npz", grid)) as data:
        assert set(data.files) >= {"x_m", "y_m", "elevation_m", "reliability", "masked_elevation_m"}
    with pytest.raises(ValueError, match="step_m"):
        sample_grid(m, step_m=0.0)


def test_fuzzy_elevation_map__metadata_is_validated_and_normalised() -> None:
    m = _map()
    h, v = m.elevation_surface, m.reliability_surface
    ok = FuzzyElevationMap(
        h, v, v_min=np.float32(0.25), training_points=np.int64(7), cell_m=np.float32(0.1)
    )
    assert type(ok.training_points) is int and type(ok.cell_m) is float
    with pytest.raises(TypeError, match="training_points must be an integer"):
        FuzzyElevationMap(h, v, training_points="many")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="cell_m must be a finite number > 0"):
        FuzzyElevationMap(h, v, cell_m=-1.0)


def test_sample_grid__nodes_never_leave_the_universe() -> None:
    part = UnevenPartition.geometric(k=3, u_max_m=12.1)
    m = FuzzyElevationMap(
        SugenoSurface(part, np.zeros(part.shape)), SugenoSurface(part, np.ones(part.shape))
    )
    grid = sample_grid(m, step_m=0.1)
    assert grid.x_m[-1] <= 12.1 and grid.y_m[-1] <= 12.1
    assert np.all(np.isfinite(grid.elevation_m))
    with pytest.raises(ValueError, match="grid nodes; at most"):
        sample_grid(m, step_m=1e-3)


@pytest.mark.parametrize("limits", [["0", "1"], [True, 2], [1.0], "wide"])
def test_load__rejects_malformed_elevation_limits(tmp_path: Path, limits: object) -> None:
    p = save_map(tmp_path / "map.json", _map())
    data = json.loads(p.read_text())
    data["elevation_limits_m"] = limits
    p.write_text(json.dumps(data))
    with pytest.raises(MapFormatError, match="elevation_limits_m"):
        load_map(p)


def test_load__older_files_without_limits_load_without_limits(tmp_path: Path) -> None:
    p = save_map(tmp_path / "map.json", _map())
    data = json.loads(p.read_text())
    del data["elevation_limits_m"]
    p.write_text(json.dumps(data))
    assert load_map(p).elevation_limits_m is None


def _doc(tmp_path: Path) -> tuple[Path, dict[str, Any]]:
    p = save_map(tmp_path / "map.json", _map())
    return p, json.loads(p.read_text())


def _set(data: dict[str, Any], path: tuple[str | int, ...], value: object) -> None:
    target: Any = data
    for step in path[:-1]:
        target = target[step]
    target[path[-1]] = value


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        (("v_min",), "0.1", r"'v_min' must be a number, got a string '0\.1'\."),
        (("v_min",), True, r"'v_min' must be a number, got the boolean true\."),
        (("v_min",), None, r"'v_min' must be a number, got null\."),
        (("v_min",), [0.1], r"'v_min' must be a number, got a list of length 1\."),
        (("v_min",), 10**400, r"'v_min' must be a finite number, got 1000.*000\."),
        (("v_min",), 1.5, r"v_min must be a finite number >= 0 and <= 1, got 1\.5\."),
        (("cell_m",), "0.1", r"'cell_m' must be a number, got a string"),
        (("cell_m",), 0, r"cell_m must be a finite number > 0, got 0"),
        (("training_points",), 3.5, r"'training_points' must be an integer, got 3\.5\."),
        (("training_points",), 3.0, r"'training_points' must be an integer, got 3\.0\."),
        (("training_points",), False, r"'training_points' must be an integer, got the boolean"),
        (("training_points",), -1, r"training_points must be an integer >= 0, got -1\."),
        (("version",), True, r"unsupported version \('version' is the boolean true\); expected 1"),
        (("version",), 2.0, r"unsupported version \('version' is 2\.0\); expected 1 or 2"),
        (("sugeno_order",), False, r"unsupported sugeno_order \('sugeno_order' is the boolean"),
        (("elevation_consequents_m", 2, 3), "1.0", r"'elevation_consequents_m'\[2\]\[3\] must be"),
        (("elevation_consequents_m", 2, 3), True, r"'elevation_consequents_m'\[2\]\[3\] must be"),
        (
            ("elevation_consequents_m", 2, 3),
            10**400,
            r"'elevation_consequents_m'\[2\]\[3\] must be a finite number, got 10.*0\.",
        ),
        (
            ("elevation_consequents_m", 2, 3),
            1e308,
            r"'elevation_consequents_m': consequents must be finite with \|a_ij\| <= 1e\+300\.",
        ),
        (("elevation_consequents_m", 2), [1.0] * 7, r"'elevation_consequents_m'\[2\] must be a "),
        (("elevation_consequents_m", 2), 1.0, r"'elevation_consequents_m'\[2\] must be a list"),
        (("reliability_consequents", 0, 0), 1.5, r"reliability consequents must lie in \[0, 1\]"),
        (("reliability_consequents", 0, 0), None, r"'reliability_consequents'\[0\]\[0\] must be"),
        (("x_peaks_m", 3), "0.5", r"'x_peaks_m'\[3\] must be a number, got a string"),
        (
            ("x_peaks_m", 3),
            -20.0,
            r"'x_peaks_m' must be strictly increasing .* got -20.0 after -\d",
        ),
        (("x_peaks_m", 3), [0.5], r"'x_peaks_m'\[3\] must be a number, got a list"),
        (("x_peaks_m",), [0.0], r"'x_peaks_m' must hold at least 2 peaks, got 1\."),
        (("x_peaks_m",), "-10..10", r"'x_peaks_m' must be a list of numbers, got a string"),
        (("y_peaks_m", 0), -2e9, r"'y_peaks_m' must lie within ±1e\+09 m"),
        (("y_peaks_m", 1), 1e-12, r"'y_peaks_m' must be strictly increasing in steps of at least"),
        (("elevation_limits_m",), [1.0, 0.0], r"elevation_limits_m\[1\] \(> 1\) must be"),
        (("elevation_limits_m",), ["0", "1"], r"'elevation_limits_m'\[0\] must be a number"),
        (("elevation_limits_m",), 2.0, r"'elevation_limits_m' must be a list of numbers"),
        (("rules",), 99, r"'rules' must be 120 \(it follows from the peaks\), got 99\."),
        (
            ("training_points",),
            10**400,
            r"'training_points' must be an integer of at most 2\*\*53 .* about 10\*\*400",
        ),
        (("rules",), 120.0, r"'rules' must be 120 \(it follows from the peaks\), got 120\.0\."),
        (("parameters",), "143", r"'parameters' must be 143 .* got a string '143'\."),
        (("u_max_m",), 12.0, r"'u_max_m' must be 10\.0 .* got 12\.0\."),
        (("frame",), "Z down", r"'frame' must be an object, got a string 'Z down'\."),
        (("frame", "frame_id"), 3, r"'frame'\['frame_id'\] must be a string, got 3\."),
        (("frame", "frame_id"), "", r"'frame': frame_id must be a non-empty frame name"),
        (("frame", "origin"), "robot", r"'frame': origin must be one of \['scanner', "),
        (("frame", "convention"), None, r"'frame'\['convention'\] must be a string, got null"),
        (("frame", "map_from_input", 0, 0), 2.0, r"'frame': map_from_input must be a rigid"),
        (("frame", "map_from_input", 3), [0, 0, 0], r"'frame'\['map_from_input'\]\[3\] must be"),
        (("frame", "scanner_origin_m"), [0.0, 1.0], r"'frame'\['scanner_origin_m'\] must be a "),
        (
            ("frame", "scanner_origin_input_m"),
            [3.0, 1.0, 0.51],
            r"'frame'\['scanner_origin_input_m'\] must be \[3\.0, 1\.0, 0\.5\] \(it follows",
        ),
        (("frame", "description"), "Z down", r"'frame'\['description'\] must be 'X right, "),
        (("frame", "axes"), "Z down", r"'frame'\['axes'\] must be 'X right, Y forward, Z up'"),
        (("frame", "crs"), 32614, r"'frame'\['crs'\] must be a string, got 32614\."),
        (("frame", "crs"), "EPSG:32614", r"'frame': crs applies to a map in the input's"),
        (("frame", "stamp"), 1.7e18, r"'frame'\['stamp'\] must be an object, got 1\.7e\+18\."),
        (("frame", "stamp", "sec"), "1", r"'frame'\['stamp'\]\['sec'\] must be an integer"),
        (
            ("frame", "stamp", "nanosec"),
            10**9,
            r"'frame'\['stamp'\] must have sec in \[0, 2\*\*31\)",
        ),
        (("frame", "stamp", "sec"), -1, r"'frame'\['stamp'\] must have sec in \[0, 2\*\*31\) and"),
        (("frame", "stamp", "sec"), 2**31, r"'frame'\['stamp'\] must have sec in \[0, 2\*\*31\)"),
        (("universe_m",), [], r"'universe_m' must be an object, got a list of length 0\."),
        (("universe_m", "chosen"), 10, r"'universe_m'\['chosen'\] must be a string, got 10\."),
        (("universe_m", "x"), [-10.0, 9.0], r"'universe_m'\['x'\] must be \[-10\.0, 10\.0\]"),
        (("layers",), ["roughness_m"], r"'layers' must be an object, got a list of length 1\."),
        (("layers", "roughness_m", "unit"), None, r"'layers'\['roughness_m'\]\['unit'\] must be"),
        (  # was: a raw ValueError without the key (since units are one line of ASCII)
            ("layers", "roughness_m", "unit"),
            "m\nend_header",
            r"'layers'\['roughness_m'\]: unit must be one line of printable ASCII",
        ),
        (
            ("layers", "roughness_m", "consequents", 14),
            [0.0],
            r"'layers'\['roughness_m'\]\['consequents'\]\[14\] must be a list of 8 numbers",
        ),
        (
            ("layers", "roughness_m", "consequents", 0, 0),
            1e308,
            r"'layers'\['roughness_m'\]: consequents must be finite",
        ),
        (("layers", "Rough"), {}, r"'layers': layer name must be 1 to 64 lower-case"),
        (("layers", "x_m"), {}, r"'layers': layer name 'x_m' is reserved"),
        (("format",), ["fuzzyterrain.map"], r"not a fuzzyterrain\.map file \('format' is a list"),
    ],
)
def test_load__every_key_is_type_and_value_checked(
    tmp_path: Path, path: tuple[str | int, ...], value: object, match: str
) -> None:
    p, data = _doc(tmp_path)
    _set(data, path, value)
    p.write_text(json.dumps(data))
    with pytest.raises(MapFormatError, match=rf"^{re.escape(str(p))}: {match}"):
        load_map(p)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (
            lambda t: t.replace('"v_min": 0.2', '"v_min": NaN'),
            r"not valid JSON \(NaN is not allowed",
        ),
        (
            lambda t: t.replace('"v_min": 0.2', '"v_min": -Infinity'),
            r"not valid JSON \(-Infinity is not allowed: numbers must be finite\)\.",
        ),
        (lambda t: t.replace('"v_min": 0.2', '"v_min": 1e400'), r"'v_min' must be a finite number"),
        (
            lambda t: t.replace('"v_min": 0.2', '"v_min": 0.2, "v_min": 0.9'),
            r"not valid JSON \(duplicate key 'v_min'\)\.",
        ),
        (
            lambda t: t[:-1] + ', "x": ' + "[" * 100_000 + "]" * 100_000 + "}",
            r"not valid JSON \(nested too deeply\)\.",
        ),
        (lambda t: "[" + t + "]", r"not a fuzzyterrain\.map file \(the top level is a list"),
        (
            lambda t: t.replace('"format": "fuzzyterrain.map", ', ""),
            r"not a fuzzyterrain\.map file \(no 'format'\)\.",
        ),
        (lambda t: t.replace('"v_min": 0.2', '"v_min": 1' + "0" * 5000), r"not valid JSON \("),
    ],
)
def test_load__json_level_problems_are_format_errors(
    tmp_path: Path, edit: Callable[[str], str], match: str
) -> None:
    p, data = _doc(tmp_path)
    text = json.dumps(data)
    p.write_text(edit(text))
    assert p.read_text() != text
    with pytest.raises(MapFormatError, match=rf"^{re.escape(str(p))}: {match}"):
        load_map(p)


def test_load__undecodable_bytes_are_a_format_error(tmp_path: Path) -> None:
    p = tmp_path / "map.json"
    p.write_bytes(b'{"format": "\xff"}')
    with pytest.raises(MapFormatError, match=r"map\.json: not valid JSON \('utf-8' codec"):
        load_map(p)


def test_load__integers_for_floats_and_absent_descriptive_keys_are_accepted(
    tmp_path: Path,
) -> None:
    """Other writers (JavaScript: ``JSON.stringify(10.0) == "10"``) may drop the ``.0``."""
    p, data = _doc(tmp_path)
    data["u_max_m"] = 10
    data["x_peaks_m"][0] = -10
    data["elevation_consequents_m"][0][0] = -1
    for key in ("frame", "rules", "parameters"):
        del data[key]
    p.write_text(json.dumps(data))
    back = load_map(p)
    assert back.partition.x.peaks_m[0] == -10.0 and back.elevation_surface.consequents[0, 0] == -1.0


def test_map_json__wrong_argument_types_name_the_parameter(tmp_path: Path) -> None:
    with pytest.raises(
        TypeError, match=r"path must be a path \(str or os\.PathLike\), got NoneType"
    ):
        load_map(None)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"path must be a path \(str or os\.PathLike\), got int"):
        save_map(3, _map())  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="fuzzy_map must be a FuzzyElevationMap, got NoneType"):
        save_map(tmp_path / "map.json", None)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="fuzzy_map must be a FuzzyElevationMap, got str"):
        map_to_dict("map.json")  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


def test_fuzzy_elevation_map__elevation_limits_must_be_a_pair() -> None:
    m = _map()
    with pytest.raises(ValueError, match=r"elevation_limits_m must be \(low, high\), got 1\.0"):
        FuzzyElevationMap(m.elevation_surface, m.reliability_surface, elevation_limits_m=1.0)  # type: ignore[arg-type]


_P1 = UnevenPartition.geometric(k=1, u_max_m=10.0)  # x peaks -10, 0, 10; y peaks 0, 10
_SMALL = FuzzyElevationMap(
    SugenoSurface(_P1, np.array([[-1.0, -0.5], [0.25, 0.0], [1.0, 2.0]])),
    SugenoSurface(_P1, np.array([[0.0, 0.5], [1.0, 0.25], [0.75, 1.0]])),
    v_min=0.2,
    training_points=7,
    cell_m=0.25,
    elevation_limits_m=(-1.0, 2.0),
)
_SMALL_V2 = _SMALL.with_layer(
    "roughness_m", SugenoSurface(_P1, np.array([[0.0, 0.5], [0.25, 0.125], [1.0, 3.0]])), unit="m"
).with_frame(_FRAME)
_BASES = {1: json.loads((DATA / "map_v1.json").read_text()), 2: map_to_dict(_SMALL_V2)}
_MAPS = {1: _SMALL, 2: _SMALL_V2}
_REQUIRED = {"format", "version", "sugeno_order", "x_peaks_m", "y_peaks_m", "v_min"}
_REQUIRED |= {"elevation_consequents_m", "reliability_consequents"}
_DEFAULTS = {"cell_m": 0.1, "training_points": 0, "elevation_limits_m": None}
_V2_DEFAULTS: dict[str, tuple[str, object]] = {  # deleted key -> (changed field, its value)
    "layers": ("extra_layers", ()),
    "frame": ("frame", MapFrame(universe=_FRAME.universe)),
    "universe_m": ("frame", dataclasses.replace(_FRAME, universe="not recorded")),
}
_INFORMATIVE = {("frame", "description"), ("frame", "axes"), ("frame", "scanner_origin_input_m")}


def _paths(value: object, path: tuple[str | int, ...]) -> list[tuple[str | int, ...]]:
    inner: list[tuple[str | int, object]] = []
    if isinstance(value, dict):
        inner = list(value.items())
    elif isinstance(value, list):
        inner = list(enumerate(value))
    return [path, *[p for i, v in inner for p in _paths(v, (*path, i))]]


_PATHS = {v: [p for k, value in b.items() for p in _paths(value, (k,))] for v, b in _BASES.items()}


def _get(data: Any, path: tuple[str | int, ...]) -> Any:
    for step in path:
        data = data[step]
    return data


def _wrong_type(original: object) -> st.SearchStrategy[object]:
    """JSON values that can never stand in for ``original`` (a number, str or list)."""
    kinds: list[st.SearchStrategy[object]] = [
        st.none(),
        st.booleans(),
        st.sampled_from([float("nan"), float("inf"), -float("inf")]),  # NaN / Infinity tokens
    ]
    if not isinstance(original, dict):  # {} is a valid "layers"
        kinds.append(st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))
    if isinstance(original, float):
        kinds.append(st.just(10**400))  # an integer beyond the float range
    if not isinstance(original, str):
        kinds.append(st.text(max_size=6))
    if not isinstance(original, list):
        kinds.append(st.lists(st.floats(-1, 1), max_size=3))
    if isinstance(original, int):  # version, sugeno_order, training_points, rules, parameters
        kinds.append(st.floats(allow_nan=False, allow_infinity=False))
    return st.one_of(kinds)


def _deleted(version: int, path: tuple[str | int, ...]) -> dict[str, object] | None:
    """The expected changes of the map when the key at ``path`` is deleted (None: an error)."""
    top = str(path[0])
    if path == ("layers", "roughness_m"):
        return {"extra_layers": ()}
    if path == ("frame", "stamp"):  # optional: files written before stamps were recorded
        return {"frame": dataclasses.replace(_FRAME, stamp_ns=None)}
    if path in _INFORMATIVE:
        return {}
    if len(path) > 1 or top in _REQUIRED:
        return None
    if version == 2 and top in _V2_DEFAULTS:
        field, value = _V2_DEFAULTS[top]
        return {field: value}
    return {top: _DEFAULTS[top]} if top in _DEFAULTS else {}


@st.composite
def _mutations(
    draw: st.DrawFn,
) -> tuple[int, object, dict[str, object] | None, str | None]:
    """The version, a mutated document, the expected changes of the loaded map (None: an error)
    and the key the error message must name."""
    version = draw(st.sampled_from(sorted(_BASES)))
    base = _BASES[version]
    data = json.loads(json.dumps(base))
    kind = draw(st.sampled_from(["delete", "swap", "int_for_float", "nest", "add", "wrap"]))
    if kind == "wrap":
        return version, [data], None, None
    if kind == "add":
        key = draw(st.text(min_size=1, max_size=8).filter(lambda k: k not in base))
        data[key] = draw(st.one_of(st.none(), st.integers(), st.text(), st.lists(st.booleans())))
        return version, data, {}, None
    if kind == "delete":
        keys = [p for p in _PATHS[version] if isinstance(_get(base, p[:-1]), dict)]
        path = draw(st.sampled_from(keys))
        del _get(data, path[:-1])[path[-1]]
        changes = _deleted(version, path)
        return version, data, changes, None if changes is not None else str(path[0])
    path = draw(st.sampled_from(_PATHS[version]))
    original = _get(data, path)
    if kind == "int_for_float":
        if not (isinstance(original, float) and original.is_integer()):
            return version, data, {}, None  # nothing to change: still the same map
        _set(data, path, int(original))
        return version, data, {}, None
    new = [original] if kind == "nest" else draw(_wrong_type(original))
    _set(data, path, new)
    if path == ("elevation_limits_m",) and new is None:
        return version, data, {"elevation_limits_m": None}, None
    named = not (isinstance(new, float) and not np.isfinite(new))  # NaN: rejected by the parser
    return version, data, None, str(path[0]) if named else None


def _same_map(a: FuzzyElevationMap, b: FuzzyElevationMap) -> bool:
    arrays = [
        (a.elevation_surface.consequents, b.elevation_surface.consequents),
        (a.reliability_surface.consequents, b.reliability_surface.consequents),
        (a.partition.x.peaks_m, b.partition.x.peaks_m),
        (a.partition.y.peaks_m, b.partition.y.peaks_m),
    ]
    meta = ("v_min", "cell_m", "training_points", "elevation_limits_m")
    if len(a.extra_layers) != len(b.extra_layers) or not a.frame.same_as(b.frame):
        return False
    for la, lb in zip(a.extra_layers, b.extra_layers, strict=True):
        assert isinstance(la, SurfaceLayer) and isinstance(lb, SurfaceLayer)
        same = (la.name, la.unit, la.description) == (lb.name, lb.unit, lb.description)
        if not (same and np.array_equal(la.surface.consequents, lb.surface.consequents)):
            return False
    return all(np.array_equal(x, y) for x, y in arrays) and all(
        getattr(a, k) == getattr(b, k) for k in meta
    )


@settings(max_examples=400, deadline=None, derandomize=True, database=None)
@given(mutation=_mutations())
def test_load__mutated_files_load_the_same_map_or_raise_map_format_error(
    mutation: tuple[int, object, dict[str, object] | None, str | None],
) -> None:
    version, doc, changes, key = mutation
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "map.json"
        p.write_text(json.dumps(doc))
        if changes is None:
            with pytest.raises(MapFormatError) as info:
                load_map(p)
            message = str(info.value)
            assert message.startswith(f"{p}: ")
            assert key is None or key in message
            return
        loaded = load_map(p)
    expected = dataclasses.replace(_MAPS[version], **changes)  # type: ignore[arg-type]
    assert _same_map(loaded, expected)


def test_save_load__a_tiny_universe_with_its_narrowest_peaks(tmp_path: Path) -> None:
    """The reader applies the partition's own gap rule (a share of the span): a map on the
    smallest universe (1 mm) at r = 2 has gaps of 9.5e-10 m (4.8e-7 of its span), and was
    refused ("steps of at least 1e-09 m") though the partition built it."""
    part = UnevenPartition.geometric(k=20, u_max_m=1e-3, r=2.0)
    assert np.diff(part.x.peaks_m).min() < 1e-9
    fmap = FuzzyElevationMap(
        SugenoSurface(part, np.full(part.shape, -0.5)), SugenoSurface(part, np.ones(part.shape))
    )
    save_map(tmp_path / "map.json", fmap)
    back = load_map(tmp_path / "map.json")
    np.testing.assert_array_equal(back.partition.x.peaks_m, part.x.peaks_m)
    np.testing.assert_array_equal(
        back.elevation_surface.consequents, fmap.elevation_surface.consequents
    )
