from __future__ import annotations

import pytest

from fuzzyterrain.evaluation.paper import (
    PAPER_OBSTACLE_DISTANCE_M,
    PAPER_P_VALUES,
    PAPER_SCENES,
    PAPER_TABLE1,
    PAPER_TABLE2,
    paper_table1_row,
    paper_table2_row,
)


def test_paper_table1__every_scene_p_and_structure_once() -> None:
    assert len(PAPER_TABLE1) == 40
    keys = {(r.scene, r.p, r.rule_grid) for r in PAPER_TABLE1}
    assert keys == {
        (s, p, g) for s in PAPER_SCENES for p in PAPER_P_VALUES for g in ("15x8", "7x4")
    }


@pytest.mark.parametrize("scene", PAPER_SCENES)
def test_paper_table1__training_points_shared_and_falling_with_p(scene: str) -> None:
    counts = []
    for p in PAPER_P_VALUES:
        big, small = paper_table1_row(scene, p, "15x8"), paper_table1_row(scene, p, "7x4")
        assert big is not None and small is not None
        assert big.training_points == small.training_points
        counts.append(big.training_points)
    assert counts == sorted(counts, reverse=True)
    assert 185_000 < counts[0] < 190_000 and 1100 < counts[-1] < 1250  # "around 1200 points"
    assert counts[-1] / counts[0] == pytest.approx(0.006, abs=0.001)  # "about 0.6 %"


def test_paper_table1__known_cells() -> None:
    row = paper_table1_row("close-front", 0.5, "15x8")
    assert row is not None and (row.training_points, row.rmse_m, row.time_s) == (
        29554,
        0.0872,
        23.05,
    )
    row = paper_table1_row("far", 0.1, "15x8")
    assert row is not None and row.rmse_m == 0.4484
    assert paper_table1_row("close-front", 0.3, "15x8") is None
    assert paper_table1_row("somewhere", 0.5, "15x8") is None


def test_paper_table2__parameters_143_39_406_and_qslim_counts() -> None:
    assert len(PAPER_TABLE2) == 20
    by_key: dict[str, set[int]] = {}
    for r in PAPER_TABLE2:
        by_key.setdefault(r.key, set()).add(r.parameters)
    assert by_key["15x8 p=0.5"] == {15 * 8 + 15 + 8} == {143}
    assert by_key["7x4 p=0.1"] == {7 * 4 + 7 + 4} == {39}
    assert by_key["15x8 [23]"] == {3 * 120 + 2 * (15 + 8)} == {406}
    for r in PAPER_TABLE2:
        if r.method == "qslim":
            faces = int(r.key.split()[1])
            vertices, rest = divmod(r.parameters - 3 * faces, 3)  # 3 per vertex + 3 per face
            assert rest == 0 and faces / 2 < vertices < faces  # a planar mesh: V ≈ F / 2 + hull


@pytest.mark.parametrize("scene", PAPER_SCENES)
def test_paper_table2__proposed_rows_repeat_table1(scene: str) -> None:
    for key, grid, p in (("15x8 p=0.5", "15x8", 0.5), ("7x4 p=0.1", "7x4", 0.1)):
        t2, t1 = paper_table2_row(scene, key), paper_table1_row(scene, p, grid)
        assert t2 is not None and t1 is not None
        assert (t2.rmse_m, t2.time_s) == (t1.rmse_m, t1.time_s)
    assert paper_table2_row(scene, "qslim 5") is None


def test_paper_obstacle_distances__from_section_3_1() -> None:
    assert PAPER_OBSTACLE_DISTANCE_M == {
        "none": None,
        "far": 7.26,
        "close-side": 3.94,
        "close-front": 2.94,
    }
