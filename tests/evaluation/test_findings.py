from __future__ import annotations

from dataclasses import replace
from typing import Any

import pytest

from fuzzyterrain.evaluation.findings import (
    Check,
    Finding,
    FindingRules,
    SceneNumbers,
    check_a,
    check_b,
    check_c,
    check_d,
    check_e,
    evaluate_findings,
    numbers_from_paper,
    numbers_from_results,
)
from fuzzyterrain.evaluation.results import ExperimentResults

RULES = FindingRules()


def scene(name: str = "s", *, obstacle_m: float | None = 3.0) -> SceneNumbers:
    """A scene whose numbers satisfy every rule."""
    values = {
        **{f"15x8 p={p}": 0.050 for p in ("all", "1", "0.75", "0.5")},
        **{f"7x4 p={p}": 0.080 for p in ("all", "1", "0.75", "0.5")},
        "15x8 p=0.1": 0.200,
        "7x4 p=0.1": 0.085,
        "15x8 [23]": 0.070,
        "qslim 1000": 0.060,
    }
    return SceneNumbers(
        scene=name,
        rmse_m=values,
        parameters={"15x8 p=0.5": 143, "qslim 1000": 4545},
        obstacle_m=obstacle_m,
        obstacle_share={"raw": 0.02, "spherical": 0.025, "grid_max": 0.001},
    )


def with_rmse(s: SceneNumbers, **updates: float) -> SceneNumbers:
    """``s`` with some RMSEs replaced (short names for the model keys)."""
    keys = {
        "a05": "15x8 p=0.5",
        "b05": "7x4 p=0.5",
        "a1": "15x8 p=1",
        "a01": "15x8 p=0.1",
        "b01": "7x4 p=0.1",
        "ref23": "15x8 [23]",
        "q1000": "qslim 1000",
    }
    return replace(s, rmse_m={**s.rmse_m, **{keys[k]: v for k, v in updates.items()}})


def test_rules__confirm_the_paper_on_its_own_numbers() -> None:
    paper = numbers_from_paper()
    assert [s.scene for s in paper] == ["none", "far", "close-side", "close-front"]
    for check in (check_a, check_b, check_c, check_d):
        assert check(paper, RULES).holds is True, check.__name__
    assert "143 vs 4569" in check_d(paper, RULES).detail


def test_check_a__agrees_and_disagrees() -> None:
    good = scene()
    assert check_a([good], RULES).holds is True
    bad = with_rmse(good, b05=0.049)  # 7x4 better at p = 0.5
    c = check_a([good, replace(bad, scene="t")], RULES)
    assert c.holds is False and "not at p=0.5" in c.detail
    assert check_a([with_rmse(good, a01=0.5)], RULES).holds is True  # p = 0.1 is exempt
    assert check_a([SceneNumbers(scene="x", rmse_m={}, parameters={})], RULES).holds is None


@pytest.mark.parametrize(
    ("updates", "holds"),
    [
        ({}, True),
        ({"a1": 0.06}, False),  # 20 % spread over p >= 0.5
        ({"a01": 0.055}, False),  # no over-fit at p = 0.1
        ({"a01": 0.2, "b01": 0.25}, False),  # 7x4 at p = 0.1 degrades too much / beats nothing
        ({"b01": 0.099}, True),  # 7x4 at p = 0.1 within 1.25x
    ],
)
def test_check_b__stability_and_overfit(updates: dict[str, float], holds: bool) -> None:
    assert check_b([with_rmse(scene(), **updates)], RULES).holds is holds


def test_check_b__not_testable_without_all_p() -> None:
    s = scene()
    partial = replace(s, rmse_m={k: v for k, v in s.rmse_m.items() if k != "7x4 p=0.1"})
    assert check_b([partial], RULES).holds is None


def test_check_c__every_scene_must_win() -> None:
    assert check_c([scene()], RULES).holds is True
    c = check_c([scene(), with_rmse(scene("t"), ref23=0.04)], RULES)
    assert c.holds is False and "t: 0.0500 vs [23] 0.0400 m" in c.detail


def test_check_c__the_matched_27x14_must_also_beat_23_where_it_is_run() -> None:
    """Catches a (c) that ignores the matched zero-order model (order vs parameter count), or
    that requires it where it is missing (the paper's numbers have no 27 × 14)."""
    s = replace(
        scene(),
        rmse_m={**scene().rmse_m, "27x14 p=0.5": 0.060},
        parameters={"15x8 p=0.5": 143, "27x14 p=0.5": 419, "15x8 [23]": 406},
    )
    ok = check_c([s], RULES)
    assert ok.holds is True
    assert "27×14 0.0600 (419 parameters) vs [23] 0.0700 m (406 parameters)" in ok.detail
    worse = replace(s, rmse_m={**s.rmse_m, "27x14 p=0.5": 0.075})
    assert check_c([worse], RULES).holds is False


def test_check_d__close_obstacles_only_same_points_and_parameters() -> None:
    assert check_d([scene()], RULES).holds is True
    far_loss = with_rmse(scene("far", obstacle_m=7.0), q1000=0.01)
    assert check_d([scene(), far_loss], RULES).holds is True  # far scenes do not count
    assert check_d([far_loss], RULES).holds is None
    assert check_d([with_rmse(scene(), q1000=0.049)], RULES).holds is False
    # the like-for-like RMSE over QSlim's points decides when it is known
    assert check_d([replace(scene(), qslim_reference_rmse_m=0.061)], RULES).holds is False
    few = replace(scene(), parameters={"15x8 p=0.5": 143, "qslim 1000": 1430})
    c = check_d([few], RULES)
    assert c.holds is False and "10.0× fewer" in c.detail
    no_qslim = replace(
        scene(), rmse_m={k: v for k, v in scene().rmse_m.items() if "qslim" not in k}
    )
    assert check_d([no_qslim], RULES).holds is None


def test_check_d__names_the_quadric_z_scale_of_qslim() -> None:
    assert "quadric" not in check_d([scene()], RULES).detail  # unknown, as for the paper
    c = check_d([replace(scene(), qslim_z_scale=0.1)], RULES)
    assert "QSlim-1000 (quadric z scale 0.1) 0.0600 m" in c.detail


@pytest.mark.parametrize(
    ("share", "holds"),
    [
        ({"raw": 0.02, "spherical": 0.025, "grid_max": 0.001}, True),
        ({"raw": 0.02, "spherical": 0.009, "grid_max": 0.001}, False),  # lost over half
        ({"raw": 0.02, "spherical": 0.015, "grid_max": 0.016}, False),  # grid-max keeps more
    ],
)
def test_check_e__share_kept(share: dict[str, float], holds: bool) -> None:
    assert check_e([replace(scene(), obstacle_share=share)], RULES).holds is holds


def test_check_e__not_testable_without_obstacle_points() -> None:
    none = replace(scene(), obstacle_share={"raw": 0.0, "spherical": 0.0, "grid_max": 0.0})
    assert check_e([none, replace(scene(), obstacle_share=None)], RULES).holds is None


def test_rules__tolerances_are_settings() -> None:
    s = with_rmse(scene(), a1=0.0515)  # 3 % spread
    assert check_b([s], RULES).holds is True
    assert check_b([s], FindingRules(stable_spread=0.02)).holds is False


@pytest.mark.parametrize(
    ("holds", "verdict"), [(True, "agrees"), (False, "disagrees"), (None, "not testable")]
)
def test_finding_verdict(holds: bool | None, verdict: str) -> None:
    f = Finding(
        key="a",
        claim="c",
        rule="r",
        paper=Check(holds=True, detail=""),
        ours=Check(holds=holds, detail=""),
    )
    assert f.verdict == verdict


def test_evaluate_findings__on_a_run(coarse_results: ExperimentResults) -> None:
    findings = evaluate_findings(coarse_results)
    assert [f.key for f in findings] == ["a", "b", "c", "d", "e"]
    assert all(f.paper.holds is True for f in findings[:4])
    assert findings[4].paper.holds is None
    numbers = {s.scene: s for s in numbers_from_results(coarse_results.scenes)}
    assert numbers["none"].obstacle_m is None and numbers[
        "close-front"
    ].obstacle_m == pytest.approx(2.94, abs=0.01)
    share: Any = numbers["close-front"].obstacle_share
    assert share["raw"] > 0 and findings[4].ours.holds is not None


def test_evaluate_findings__qslim_finding_names_the_z_scale(
    coarse_results: ExperimentResults,
) -> None:
    pytest.importorskip("pymeshlab")
    numbers = {s.scene: s for s in numbers_from_results(coarse_results.scenes)}
    assert numbers["close-front"].qslim_z_scale == 0.1
    detail = evaluate_findings(coarse_results)[3].ours.detail
    assert "QSlim-1000 (quadric z scale 0.1) " in detail
