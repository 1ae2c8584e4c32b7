from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.errors import ScanFormatError, TransformNotFoundError
from fuzzyterrain.scan.pose import (
    PAPER_FROM_REP103,
    axis_vector,
    default_frame,
    map_from_input,
    read_transform,
    rotation_from_quaternion,
    validate_transform,
)

HUSKY = "0.707 -0.707 0 -0.01\n0.707 0.707 0 -0.01\n0 0 1 0.542\n0 0 0 1\n"


def test_read_transform__rounded_rotation_is_made_orthonormal(tmp_path: Path) -> None:
    path = tmp_path / "t.txt"
    path.write_text("# base_link from sensor\n" + HUSKY)
    m = read_transform(path)
    np.testing.assert_allclose(m[:3, :3].T @ m[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(m[:3, :3], np.loadtxt(HUSKY.splitlines())[:3, :3], atol=3e-4)
    np.testing.assert_array_equal(m[:3, 3], [-0.01, -0.01, 0.542])


def test_read_transform__commas_and_trailing_comments(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    path.write_text("1, 0, 0, 1  # x\n0, 1, 0, 2\n0, 0, 1, 3\n0, 0, 0, 1\n")
    np.testing.assert_array_equal(read_transform(path)[:3, 3], [1.0, 2.0, 3.0])


def test_read_transform__missing_file_is_both_errors(tmp_path: Path) -> None:
    with pytest.raises(TransformNotFoundError, match=r"nope\.txt' does not exist") as info:
        read_transform(tmp_path / "nope.txt")
    assert isinstance(info.value, ScanFormatError) and isinstance(info.value, FileNotFoundError)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("1 0 0 0\n0 1 0 0\n0 0 1 0\n", r"4 x 4 matrix \(4 lines of 4 numbers\), got 3 line"),
        ("1 0 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", r"got 4 line\(s\) of \[4, 5\]"),
        ("1 0 0 a\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "expected numbers"),
        ("1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "finite 4 x 4"),
        ("1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n", "last row 0 0 0 1"),
        ("2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n", r"expected a rotation .* got \|R\^T R - I\| = 3"),
        ("-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", r"det = -1"),
        ("", "got 0 line"),
    ],
)
def test_read_transform__rejects_bad_files(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(ScanFormatError, match=rf"bad\.txt: .*{match}"):
        read_transform(path)


def test_read_transform__binary_file(tmp_path: Path) -> None:
    path = tmp_path / "bin.txt"
    path.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(
        ScanFormatError, match=r"^Transform file '.*bin\.txt' is not a readable text file \("
    ):
        read_transform(path)


def test_validate_transform__shape_and_type() -> None:
    with pytest.raises(ScanFormatError, match=r"<matrix>: expected a real 4 x 4 .* \(3, 3\)"):
        validate_transform(np.eye(3))
    with pytest.raises(ScanFormatError, match="expected a real 4 x 4"):
        validate_transform(np.array([["a"] * 4] * 4))


def test_map_from_input__rep103_is_x_forward_y_left() -> None:
    m = map_from_input(None, frame="rep103")
    np.testing.assert_array_equal(m, PAPER_FROM_REP103)
    forward, left, up = np.eye(3)
    np.testing.assert_array_equal(m[:3, :3] @ forward, [0.0, 1.0, 0.0])  # Y forward
    np.testing.assert_array_equal(m[:3, :3] @ left, [-1.0, 0.0, 0.0])  # left = -X
    np.testing.assert_array_equal(m[:3, :3] @ up, [0.0, 0.0, 1.0])


def test_map_from_input__composes_the_robot_transform(tmp_path: Path) -> None:
    path = tmp_path / "t.txt"
    path.write_text("1 0 0 2\n0 1 0 0\n0 0 1 0.5\n0 0 0 1\n")
    m = map_from_input(path, frame="rep103")
    np.testing.assert_allclose(m @ [0.0, 0.0, 0.0, 1.0], [0.0, 2.0, 0.5, 1.0])  # 2 m forward
    np.testing.assert_array_equal(map_from_input(np.eye(4)), np.eye(4))
    np.testing.assert_array_equal(map_from_input(), np.eye(4))


def test_map_from_input__unknown_frame_lists_the_choices() -> None:
    with pytest.raises(ValueError, match=r"frame must be one of \['paper', 'rep103'\], got 'ned'"):
        map_from_input(None, frame="ned")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("spec", "expected"),
    [("x", (1, 0, 0)), (" Y ", (0, 1, 0)), ("z", (0, 0, 1)), ("0,0,-2", (0, 0, -1))],
)
def test_axis_vector__names_and_vectors(spec: str, expected: tuple[float, ...]) -> None:
    np.testing.assert_array_equal(axis_vector(spec), expected)
    np.testing.assert_allclose(axis_vector((3.0, 4.0, 0.0)), [0.6, 0.8, 0.0])


@pytest.mark.parametrize(
    "spec",
    ["w", "1,2", "a,b,c", (0.0, 0.0, 0.0), (1.0, np.nan, 0.0), np.array([True, False, False]),
     [1 + 0j, 0, 0], ["1", "0", "0"]],
)  # fmt: skip
def test_axis_vector__rejects(spec: object) -> None:
    with pytest.raises(ValueError, match="rotation_axis must be"):
        axis_vector(spec)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("q", "angle", "axis"),
    [
        ((1.0, 0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 1.0)),
        ((np.cos(0.3), np.sin(0.3), 0.0, 0.0), 0.6, (1.0, 0.0, 0.0)),
        ((np.cos(0.4), 0.0, np.sin(0.4), 0.0), 0.8, (0.0, 1.0, 0.0)),
        ((np.cos(1.0), 0.0, 0.0, -np.sin(1.0)), -2.0, (0.0, 0.0, 1.0)),
    ],
)
def test_rotation_from_quaternion__is_the_rotation_about_its_axis(
    q: tuple[float, ...], angle: float, axis: tuple[float, ...]
) -> None:
    c, s = np.cos(angle), np.sin(angle)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    expected = np.eye(3) + s * k + (1 - c) * k @ k  # Rodrigues
    np.testing.assert_allclose(rotation_from_quaternion(q), expected, atol=1e-12)
    np.testing.assert_allclose(rotation_from_quaternion(-np.asarray(q)), expected, atol=1e-12)


def test_rotation_from_quaternion__normalises_rounded_values() -> None:
    r = rotation_from_quaternion((0.7071, 0.7071, 0.0, 0.0))
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(r @ [0.0, 0.0, 1.0], [0.0, -1.0, 0.0], atol=1e-12)


@pytest.mark.parametrize(
    "q", [(0, 0, 0, 0), (2, 0, 0, 0), (1, 0, 0), (np.nan, 0, 0, 1), ("a",) * 4]
)
def test_rotation_from_quaternion__rejects_non_unit(q: tuple[object, ...]) -> None:
    with pytest.raises(ScanFormatError, match=r"src: expected a unit quaternion w x y z"):
        rotation_from_quaternion(q, source="src")  # type: ignore[arg-type]


def test_axis_vector__huge_finite_components_normalise_without_overflow() -> None:
    np.testing.assert_allclose(axis_vector("1e308,1e308,0"), [2**-0.5, 2**-0.5, 0.0], rtol=1e-15)
    with pytest.raises(ValueError, match="rotation_axis must be a finite non-zero 3-vector"):
        axis_vector("1e308,inf,0")


@pytest.mark.parametrize(
    ("name", "frame"),
    [("a.bag", "rep103"), ("a.DB3", "rep103"), ("a.mcap", "rep103"), ("a.pcd", "paper"),
     ("a.las", "paper"), ("a.npz", "paper"), ("bag.txt", "paper")],
)  # fmt: skip
def test_default_frame__rep103_for_bags_only(name: str, frame: str) -> None:
    assert default_frame(name) == frame


def test_default_frame__a_folder_is_a_ros2_bag(tmp_path: Path) -> None:
    assert default_frame(tmp_path) == "rep103"
