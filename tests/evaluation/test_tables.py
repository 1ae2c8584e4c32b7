from __future__ import annotations

import math
from typing import Any

import pytest

from fuzzyterrain.evaluation.experiments import ExperimentConfig, run_experiments
from fuzzyterrain.evaluation.results import ExperimentResults
from fuzzyterrain.evaluation.scenes import SimulatedScene
from fuzzyterrain.evaluation.tables import (
    TABLE_COLUMNS,
    parse_csv,
    table1_rows,
    table2_rows,
    table_csv,
    table_markdown,
)


@pytest.mark.parametrize("rows_of", [table1_rows, table2_rows])
def test_table_csv__parses_back_to_the_same_rows(
    coarse_results: ExperimentResults, rows_of: object
) -> None:
    rows = rows_of(coarse_results)  # type: ignore[operator]
    back = parse_csv(table_csv(rows))
    assert back == rows
    assert all(set(r) == {name for name, _ in TABLE_COLUMNS} for r in back)


def test_table1_rows__paper_order_with_paper_numbers(coarse_results: ExperimentResults) -> None:
    rows = table1_rows(coarse_results)
    assert len(rows) == 22  # 10 cells of the paper and the default, per scene
    first = rows[:11]
    assert [r["scene"] for r in first] == ["close-front"] * 11
    default = first[10]  # last: the default map, which the paper does not have
    assert (default["method"], default["key"], default["p"]) == ("default", "default p=0.5", 0.5)
    assert default["paper_rmse_m"] is None and default["paper_training_points"] is None
    assert [(r["p"], r["rule_grid"]) for r in first[:4]] == [
        (None, "15x8"),
        (None, "7x4"),
        (1.0, "15x8"),
        (1.0, "7x4"),
    ]
    p05 = next(r for r in first if r["p"] == 0.5 and r["rule_grid"] == "15x8")
    assert (p05["paper_training_points"], p05["paper_rmse_m"], p05["paper_time_s"]) == (
        29554,
        0.0872,
        23.05,
    )
    assert p05["parameters"] == 143 and p05["rules"] == 120


def test_table2_rows__models_and_parameters(coarse_results: ExperimentResults) -> None:
    rows = [r for r in table2_rows(coarse_results) if r["scene"] == "none"]
    assert [r["key"] for r in rows] == [
        "15x8 p=0.5",
        "default p=0.5",
        "7x4 p=0.1",
        "27x14 p=0.5",
        "15x8 [23]",
        "qslim 1000",
        "qslim 100",
    ]
    assert [r["paper_parameters"] for r in rows] == [143, None, 39, None, 406, 4590, 483]
    assert [r["parameters"] for r in rows[:5]] == [143, 143, 39, 419, 406]


def test_table_markdown__renders_ours_beside_the_paper(coarse_results: ExperimentResults) -> None:
    t1 = table_markdown(table1_rows(coarse_results), 1)
    t2 = table_markdown(table2_rows(coarse_results), 2)
    assert t1.count("\n") == 24 and "| close-front | paper | 0.5 | 15 × 8 | " in t1
    assert "| close-front | default | 0.5 | 15 × 8 | " in t1
    assert "| 29554 | " in t1 and "| 0.0872 | " in t1
    assert "| none | ANFIS [23] | 15 × 8 | – | " in t2 and "| 4590 |" in t2
    assert "| none | proposed, [23]'s parameters | 27 × 14 p = 0.5 | – | " in t2
    assert all(line.count("|") == 14 for line in t2.splitlines())
    with pytest.raises(ValueError, match="table must be 1 or 2"):
        table_markdown([], 3)


def test_table1__counts_wild_consequents_per_map(coarse_results: ExperimentResults) -> None:
    rows = table1_rows(coarse_results)
    assert all(isinstance(r["wild_consequents"], int) for r in rows)
    assert any(r["wild_consequents"] > 0 for r in rows)  # coarse scans: rules with few points
    t1 = table_markdown(rows, 1)
    assert "| Wild consequents |" in t1.splitlines()[0]
    assert all(line.count("|") == 14 for line in t1.splitlines())
    r = rows[0]
    assert f"| {r['truth_rmse_m']:.4f} | {r['wild_consequents']} | {r['time_s']:.3f} |" in t1


def test_table2__every_qslim_row_records_its_quadric_z_scale(
    coarse_results: ExperimentResults,
) -> None:
    pytest.importorskip("pymeshlab")
    rows = table2_rows(coarse_results)
    qslim = [r for r in rows if r["method"] == "qslim"]
    assert len(qslim) == 4 and all(r["quadric_z_scale"] == 0.1 for r in qslim)
    assert all(r["quadric_z_scale"] is None for r in rows if r["method"] != "qslim")
    assert all("quadric z scale 0.1" in r["note"] for r in qslim)
    t2 = table_markdown(rows, 2)
    assert "| Quadric z scale |" in t2.splitlines()[0]
    assert "| none | QSlim | 1000 faces | 0.1 | " in t2
    assert [r["quadric_z_scale"] for r in parse_csv(table_csv(rows))] == [
        r["quadric_z_scale"] for r in rows
    ]


def test_table2__qslim_rows_say_why_they_are_missing() -> None:
    scene = SimulatedScene(scene="none", dpsi_deg=4.24)
    results = run_experiments([scene], ExperimentConfig(qslim=False), figure_scene=None)
    rows = [r for r in table2_rows(results) if r["method"] == "qslim"]
    assert [r["status"] for r in rows] == ["not run (QSlim disabled)"] * 2
    assert all(r["rmse_m"] is None for r in rows)
    assert "n/a (not run (QSlim disabled))" in table_markdown(rows, 2)
    assert parse_csv(table_csv(rows)) == rows


def test_parse_csv__rejects_bad_header_and_rows(coarse_results: ExperimentResults) -> None:
    with pytest.raises(ValueError, match="CSV header must be"):
        parse_csv("scene,p\nx,1\n")
    text = table_csv(table1_rows(coarse_results)[:1])
    with pytest.raises(ValueError, match="line 2 has 3 cells"):
        parse_csv(text.splitlines()[0] + "\na,b,c\n")
    cells = text.splitlines()[1].split(",")
    cells[[name for name, _ in TABLE_COLUMNS].index("training_points")] = "many"  # an int
    with pytest.raises(ValueError, match="invalid literal"):
        parse_csv(text.splitlines()[0] + "\n" + ",".join(cells) + "\n")


def test_table_csv__floats_round_trip_exactly() -> None:
    row: dict[str, Any] = {name: None for name, _ in TABLE_COLUMNS}
    row.update(scene="s", method="fuzzy", key="k", rmse_m=0.1 + 0.2, p=1 / 3, status="ok")
    (back,) = parse_csv(table_csv([row]))
    assert back["rmse_m"] == 0.1 + 0.2 and back["p"] == 1 / 3
    assert not math.isnan(back["rmse_m"])
