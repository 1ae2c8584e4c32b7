"""MATLAB anfis step-size rules on scripted error sequences."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.fuzzy.step_rule import (
    StepState,
    TrainingHistory,
    check_step_rates,
    step_schedule,
    update_step,
)


def test_step_schedule__four_reductions_increase_the_step_after_the_fifth_epoch() -> None:
    steps = step_schedule([5.0, 4.0, 3.0, 2.0, 1.0, 0.5])
    np.testing.assert_allclose(steps, [0.01] * 5 + [0.011])


def test_step_schedule__steady_decrease_raises_every_four_epochs() -> None:
    steps = step_schedule(np.linspace(1.0, 0.1, 13))
    expected = [0.01] * 5 + [0.011] * 4 + [0.0121] * 4
    np.testing.assert_allclose(steps, expected)


def test_step_schedule__two_up_down_oscillations_decrease_the_step() -> None:
    steps = step_schedule([1.0, 2.0, 1.0, 2.0, 1.0, 2.0, 1.0])
    np.testing.assert_allclose(steps, [0.01] * 5 + [0.009] * 2)


def test_step_schedule__a_rule_waits_four_epochs_after_it_fired() -> None:
    errors = [1.0, 2.0, 1.0, 2.0, 1.0, 2.0, 1.0, 2.0, 1.0, 2.0]
    steps = step_schedule(errors)  # decreases after epochs 4 and 8 only
    np.testing.assert_allclose(steps, [0.01] * 5 + [0.009] * 4 + [0.0081])


def test_step_schedule__down_up_pattern_and_ties_change_nothing() -> None:
    assert np.all(step_schedule([2.0, 1.0, 2.0, 1.0, 2.0, 2.0]) == 0.01)  # down-up, not up-down
    assert np.all(step_schedule([1.0, 1.0, 1.0, 1.0, 1.0, 1.0]) == 0.01)
    assert np.all(step_schedule([5.0, 4.0, 4.0, 3.0, 2.0, 1.0]) == 0.01)


def test_step_schedule__rate_one_disables_its_rule() -> None:
    down = np.linspace(1.0, 0.1, 8)
    assert np.all(step_schedule(down, increase_rate=1.0) == 0.01)
    osc = [1.0, 2.0, 1.0, 2.0, 1.0, 2.0]
    assert np.all(step_schedule(osc, decrease_rate=1.0) == 0.01)


def test_update_step__is_pure_and_records_the_epoch() -> None:
    state = StepState(0.5)
    errors = [5.0, 4.0, 3.0, 2.0, 1.0]
    new = update_step(errors, state)
    assert new == StepState(0.55, last_increase=4, last_decrease=0)
    assert state == StepState(0.5)
    assert update_step(errors[:4], state) is state


def test_training_history__best_and_validation() -> None:
    h = TrainingHistory(
        rmse_m=np.array([3.0, 1.0, 2.0]), step=np.full(3, 0.1), best_epoch=1, fit_time_s=0.5
    )
    assert h.n_epochs == 3
    assert h.best_rmse_m == 1.0
    with pytest.raises(ValueError, match="assignment destination is read-only"):
        h.rmse_m[0] = 0.0
    with pytest.raises(ValueError, match=r"same length >= 1, got shapes \(2,\) and \(1,\)"):
        TrainingHistory(rmse_m=np.ones(2), step=np.ones(1), best_epoch=0, fit_time_s=0.0)
    with pytest.raises(ValueError, match=r"best_epoch must be in \[0, 2\), got 2"):
        TrainingHistory(rmse_m=np.ones(2), step=np.ones(2), best_epoch=2, fit_time_s=0.0)


@pytest.mark.parametrize(
    ("args", "error", "match"),
    [
        ((0.0, 1.1, 0.9), ValueError, "initial_step must be a finite number > 0, got 0.0"),
        ((np.inf, 1.1, 0.9), ValueError, "initial_step must be a finite number > 0"),
        ((0.01, 0.9, 0.9), ValueError, "increase_rate must be a finite number >= 1, got 0.9"),
        (
            (0.01, 1.1, 1.5),
            ValueError,
            "decrease_rate must be a finite number > 0 and <= 1, got 1.5",
        ),
        ((0.01, 1.1, 0.0), ValueError, "decrease_rate must be a finite number > 0 and <= 1"),
        ((0.01, True, 0.9), TypeError, "increase_rate must be a finite number >= 1, got True"),
        (("0.01", 1.1, 0.9), TypeError, "initial_step must be"),
    ],
)
def test_check_step_rates__rejects_bad_values(
    args: tuple[float, float, float], error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        check_step_rates(*args)


def test_step_schedule__rejects_non_1d_errors() -> None:
    with pytest.raises(
        ValueError, match=r"errors must be 1-D \(one per epoch\), got shape \(2, 2\)"
    ):
        step_schedule(np.ones((2, 2)))
