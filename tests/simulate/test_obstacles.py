from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fuzzyterrain.simulate import (
    Person,
    Rock,
    TreeTrunk,
    obstacle_from_dict,
    obstacle_to_dict,
    place_obstacle,
)
from fuzzyterrain.simulate._solids import Ellipsoid, EllipticCylinder, intersect_solids
from fuzzyterrain.simulate.obstacles import footprint_mask

ORIGIN = np.zeros(3)


def _flat(x: object, y: object) -> np.ndarray:
    return np.full(np.broadcast(np.asarray(x), np.asarray(y)).shape, -1.0)


def test_solids__cylinder_side_and_cap_hits_are_exact() -> None:
    cyl = EllipticCylinder(cx_m=0.0, cy_m=5.0, a_m=0.5, b_m=0.25, yaw_rad=0.0, z0_m=-1.0, z1_m=-0.5)
    d = np.array([[0.0, 1.0, -0.1], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t = cyl.intersect(np.array([0.0, 0.0, 0.0]), d)
    # side: y = 4.75 along the first ray (z = -0.475 would be above the top cap, so check)
    z_side = 4.75 * d[0, 2] / d[0, 1]
    assert z_side > -0.5  # passes above the side, hits the top cap instead
    t_cap = -0.5 / d[0, 2]
    assert t[0] == pytest.approx(t_cap)
    assert math.isinf(t[1]) and math.isinf(t[2])
    side = cyl.intersect(np.array([0.0, 0.0, -0.75]), np.array([[0.0, 1.0, 0.0]]))
    assert side[0] == pytest.approx(4.75)


def test_solids__ellipsoid_hit_and_miss() -> None:
    ell = Ellipsoid(cx_m=2.0, cy_m=0.0, cz_m=0.0, a_m=0.5, b_m=0.3, c_m=0.2, yaw_rad=math.pi / 2)
    t = ell.intersect(ORIGIN, np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]))
    assert t[0] == pytest.approx(2.0 - 0.3)  # yawed by 90 deg: the b axis lies along X
    assert math.isinf(t[1])


def test_solids__first_of_several_wins() -> None:
    near = Ellipsoid(cx_m=0.0, cy_m=2.0, cz_m=0.0, a_m=0.2, b_m=0.2, c_m=0.2, yaw_rad=0.0)
    far = EllipticCylinder(cx_m=0.0, cy_m=4.0, a_m=1.0, b_m=1.0, yaw_rad=0.0, z0_m=-2, z1_m=2)
    t, which = intersect_solids((far, near), ORIGIN, np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]))
    assert t[0] == pytest.approx(1.8) and which[0] == 1
    assert math.isinf(t[1]) and which[1] == -1


def test_person__proportions() -> None:
    person = place_obstacle(Person(x_m=0.0, y_m=3.0), _flat)
    assert person.base_z_m == -1.0 and person.yaw_rad == pytest.approx(math.pi)
    solids = person.solids()
    assert len(solids) == 4  # two legs, torso, head
    top = max(s.cz_m + s.c_m if isinstance(s, Ellipsoid) else s.z1_m for s in solids)
    assert top - -1.0 == pytest.approx(1.75)
    x = np.linspace(-0.5, 0.5, 2001)
    inside = footprint_mask((person,), x, np.full_like(x, 3.0))
    assert x[inside].max() - x[inside].min() == pytest.approx(0.45, abs=0.002)


def test_person__legs_torso_head_block_rays_and_the_leg_gap_does_not() -> None:
    person = place_obstacle(Person(x_m=0.0, y_m=3.0), _flat)
    # ray targets at the person's distance: both legs, torso, head, over the head, leg gap
    targets = [(-0.1, -0.5), (0.1, -0.5), (0.0, 0.2), (0.0, 0.6), (0.0, 0.9), (0.0, -0.5)]
    d = np.array([[x, 3.0, z] for x, z in targets])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t, which = intersect_solids(person.solids(), ORIGIN, d)
    assert sorted(which[:2]) == [0, 1] and list(which[2:]) == [2, 3, -1, -1]
    assert np.all(np.isfinite(t[:4])) and np.all(np.isinf(t[4:]))


def test_obstacles__place_keeps_given_base_and_rejects_outside() -> None:
    rock = Rock(x_m=1.0, y_m=2.0, base_z_m=-0.8)
    assert place_obstacle(rock, _flat) == rock
    with pytest.raises(ValueError, match=r"tree-trunk at XY \(50, 0\) m lies outside"):
        place_obstacle(TreeTrunk(x_m=50.0, y_m=0.0), lambda x, y: np.array(np.nan))
    with pytest.raises(ValueError, match="place it on the terrain first"):
        Rock(x_m=1.0, y_m=2.0).solids()


@pytest.mark.parametrize(
    "obstacle",
    [
        Person(x_m=0.05, y_m=2.94, yaw_rad=0.1, base_z_m=-0.9),
        Rock(x_m=1.0, y_m=2.0, radius_m=0.4, height_m=0.2, radius_y_m=0.3, yaw_rad=1.0),
        TreeTrunk(x_m=-3.0, y_m=6.0, radius_m=0.2, height_m=5.0, base_z_m=-0.7),
    ],
)
def test_obstacles__dict_round_trip(obstacle: Person | Rock | TreeTrunk) -> None:
    data = json.loads(json.dumps(obstacle_to_dict(obstacle)))
    assert obstacle_from_dict(data) == obstacle


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"x_m": 0.0}, "with a 'kind' key"),
        ({"kind": "dog", "x_m": 0.0, "y_m": 1.0}, r"unknown obstacle kind 'dog'. Must be one of"),
        ({"kind": "rock", "x_m": 0.0, "y_m": 1.0, "colour": "grey"}, r"unknown field\(s\)"),
        ({"kind": "rock", "x_m": 0.0}, "bad fields for obstacle kind 'rock'"),
        ({"kind": "person", "x_m": "a", "y_m": 1.0}, "Person.x_m must be a finite number"),
        (
            {"kind": "person", "x_m": 0.0, "y_m": 1.0, "height_m": 5.0},
            "height_m must be a finite number > 0.5",
        ),
    ],
)
def test_obstacles__bad_dicts_are_rejected(data: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        obstacle_from_dict(data)


def test_obstacles__invalid_values() -> None:
    with pytest.raises(ValueError, match=r"Rock\.radius_m must be a finite number > 0"):
        Rock(x_m=0.0, y_m=1.0, radius_m=-0.1)
    with pytest.raises(ValueError, match=r"TreeTrunk\.y_m must be a finite number"):
        TreeTrunk(x_m=0.0, y_m=math.inf)
    with pytest.raises(ValueError, match="EllipticCylinder needs"):
        EllipticCylinder(cx_m=0, cy_m=0, a_m=1, b_m=1, yaw_rad=0, z0_m=1, z1_m=0)
    with pytest.raises(ValueError, match="Ellipsoid needs positive semi-axes"):
        Ellipsoid(cx_m=0, cy_m=0, cz_m=0, a_m=1, b_m=0, c_m=1, yaw_rad=0)
