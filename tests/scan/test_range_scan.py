from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan import RangeScan, beam_points, points_in_box


def _scan(**kw: object) -> RangeScan:
    args: dict[str, object] = {
        "range_m": np.full((3, 4), 2.0, dtype=np.float32),
        "phi_rad": np.linspace(-0.5, 0.5, 4),
        "psi_rad": np.linspace(-0.3, 0.1, 3),
    }
    args.update(kw)
    return RangeScan(**args)  # type: ignore[arg-type]


def test_range_scan__beam_direction_follows_the_pitching_geometry() -> None:
    phi = np.deg2rad([0.0, 30.0, 90.0])
    psi = np.deg2rad([-90.0, 0.0, 20.0])
    scan = RangeScan(range_m=np.full((3, 3), 2.0, np.float32), phi_rad=phi, psi_rad=psi)
    pts = beam_points(scan, np.array([1, 1, 0, 2]), np.array([0, 2, 0, 1]))
    np.testing.assert_allclose(pts[0], [0.0, 2.0, 0.0], atol=1e-12)  # forward
    np.testing.assert_allclose(pts[1], [2.0, 0.0, 0.0], atol=1e-7)  # phi = 90°: +X
    np.testing.assert_allclose(pts[2], [0.0, 0.0, -2.0], atol=1e-7)  # psi = -90°: down
    p, s = np.deg2rad(30.0), np.deg2rad(20.0)
    expected = 2 * np.array([np.sin(p), np.cos(p) * np.cos(s), np.cos(p) * np.sin(s)])
    np.testing.assert_allclose(pts[3], expected, atol=1e-6)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.inf, -np.inf, 0.05, 31.0])
def test_range_scan__invalid_ranges_become_no_returns(bad: float) -> None:
    rng = np.full((3, 4), 2.0, dtype=np.float32)
    rng[1, 2] = bad
    scan = _scan(range_m=rng)
    assert np.isnan(scan.range_m[1, 2])
    assert scan.n_returns == 11
    assert scan.points().shape == (11, 3)


def test_range_scan__range_limits_are_configurable() -> None:
    rng = np.full((3, 4), 2.0, dtype=np.float32)
    rng[0, 0] = 50.0
    assert _scan(range_m=rng, max_range_m=60.0).n_returns == 12
    assert _scan(range_m=rng, min_range_m=3.0, max_range_m=60.0).n_returns == 1


def test_range_scan__is_immutable_and_copies_input() -> None:
    rng = np.full((3, 4), 2.0, dtype=np.float32)
    scan = _scan(range_m=rng)
    rng[0, 0] = 5.0
    assert scan.range_m[0, 0] == 2.0
    with pytest.raises(ValueError, match="read-only"):
        scan.range_m[0, 0] = 1.0


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        (
            {"range_m": np.ones((4, 3), np.float32)},
            r"shape \(n_psi, n_phi\) = \(3, 4\), got \(4, 3\)",
        ),
        ({"range_m": np.ones(12, np.float32)}, "must be 2-D"),
        ({"range_m": np.ones((3, 4), np.int32)}, "floating point"),
        ({"phi_rad": np.array([0.0, 0.2, 0.1, 0.3])}, "strictly monotonic"),
        ({"phi_rad": np.array([0.0, np.nan, 0.2, 0.3])}, "finite"),
        ({"phi_rad": np.array([0.0, 10.0, 20.0, 30.0])}, "radians"),
        ({"psi_rad": np.zeros((3, 1))}, "1-D"),
        ({"min_range_m": 5.0, "max_range_m": 1.0}, "min_range_m < max_range_m"),
    ],
)
def test_range_scan__rejects_malformed_input(kw: dict[str, object], match: str) -> None:
    with pytest.raises(ScanFormatError, match=match):
        _scan(**kw)


def test_range_scan__decreasing_angles_are_accepted() -> None:
    scan = _scan(phi_rad=np.linspace(0.5, -0.5, 4))
    assert scan.points()[0, 0] > 0  # first column is phi = +0.5 → +X


def test_points_in_box__equals_filtered_points(make_ground_scan: Callable[..., RangeScan]) -> None:
    scan = make_ground_scan(dpsi_deg=1.0, noise_m=0.01)
    pts = scan.points()
    keep = (np.abs(pts[:, 0]) <= 5) & (pts[:, 1] >= 0) & (pts[:, 1] <= 8)
    box = points_in_box(scan, (-5.0, 5.0, 0.0, 8.0))
    np.testing.assert_array_equal(box, pts[keep])  # the same float64 coordinates, exactly


def test_points_in_box__keeps_a_point_on_the_box_drawn_through_it() -> None:
    """Was: the box test ran on float32 coordinates, the universe from the float64 ones; a return
    whose y is the universe's lower bound (y = 1.4858946... < 1.4858947...) fell outside, and a
    one-return scan failed with "no return inside the universe"."""
    rng = np.full((4, 5), np.nan, dtype=np.float32)
    rng[2, 2] = 2.0
    scan = RangeScan(range_m=rng, phi_rad=np.linspace(-1, 1, 5), psi_rad=np.linspace(-1.2, -0.5, 4))
    ((x, y, _),) = scan.points()
    for box in [(x, x + 1.0, y, y + 1.0), (x - 1.0, x, y - 1.0, y)]:
        np.testing.assert_array_equal(points_in_box(scan, box), scan.points())


def test_drop_above__removes_high_returns(make_ground_scan: Callable[..., RangeScan]) -> None:
    from fuzzyterrain.scan.range_scan import drop_above

    scan = make_ground_scan(dpsi_deg=2.0, slope=(0.0, 0.1))  # ground rises 0.1 m per metre ahead
    low = drop_above(scan, -0.5)
    z = low.points()[:, 2]
    assert z.max() <= -0.5 and 0 < low.n_returns < scan.n_returns
    with pytest.raises(ValueError, match="finite"):
        drop_above(scan, float("nan"))


def test_points_in_box__is_exact_at_the_edge() -> None:
    # a return at x = float32(9.3) = 9.30000019 lies outside x <= 9.3 (the universe edge)
    scan = RangeScan(
        range_m=np.array([[9.3, 9.2]], dtype=np.float32),
        phi_rad=np.array([np.pi / 2 - 1e-9, np.pi / 2]),
        psi_rad=np.array([0.0]),
    )
    box = points_in_box(scan, (-9.3, 9.3, -1.0, 9.3))
    assert box.shape == (1, 3)
    assert np.all(box[:, 0] <= 9.3)


def test_range_scan__angles_must_span_at_most_a_turn() -> None:
    with pytest.raises(ScanFormatError, match="must span at most 2 pi"):
        _scan(phi_rad=np.array([-6.0, -2.0, 2.0, 6.0]))
    with pytest.raises(
        TypeError, match=r"min_range_m must be a finite number >= 0, got 'x' \(str\)"
    ):
        _scan(min_range_m="x")


@pytest.mark.parametrize("dtype", [np.float64, np.longdouble])
def test_range_scan__ranges_beyond_float32_are_no_returns_without_overflow(dtype: type) -> None:
    rng = np.full((3, 4), 2.0, dtype=dtype)
    rng[1, 2] = 1e300  # cast to float32 first, this overflowed with a RuntimeWarning
    scan = _scan(range_m=rng)
    assert scan.range_m.dtype == np.float32 and scan.n_returns == 11
    assert np.isnan(scan.range_m[1, 2])


def test_range_scan__max_range_is_bounded() -> None:
    rng = np.full((3, 4), 2.0, dtype=np.float32)
    assert _scan(range_m=rng, max_range_m=1e6).max_range_m == 1e6
    with pytest.raises(ValueError, match=r"max_range_m must be a finite number >= 0 and <= 1e\+06"):
        _scan(range_m=rng, max_range_m=1e300)
