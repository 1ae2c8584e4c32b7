"""Every field of every config dataclass declares a constraint, and each constraint rejects the
values that violate it (generated from the constraint) with the field's name in the message."""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

import pytest

from fuzzyterrain._checks import field_option
from fuzzyterrain._constraints import (
    Auto,
    Constraint,
    InstanceOf,
    Integer,
    OneOf,
    Optional,
    Real,
    Seed,
    TupleOf,
)
from fuzzyterrain.evaluation.config import ExperimentConfig
from fuzzyterrain.fuzzy.robust import RobustSettings
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, TerrainConfig
from fuzzyterrain.simulate.obstacles import Person, Rock, TreeTrunk

_AT = {"x_m": 0.0, "y_m": 3.0}
CONFIGS: list[tuple[type, dict[str, Any]]] = [
    (MapConfig, {}),
    (ExperimentConfig, {}),
    (SimulationConfig, {}),
    (TerrainConfig, {}),
    (ScannerConfig, {}),
    (RobustSettings, {}),
    (Person, _AT),
    (Rock, _AT),
    (TreeTrunk, _AT),
]


def _beyond(bound: float, *, up: bool) -> float:
    step = 1e-3 * max(1.0, abs(bound))
    return bound + step if up else bound - step


def invalid_values(c: Constraint) -> list[tuple[object, type[Exception]]]:
    """Values that violate ``c``, with the exception each must raise."""
    if isinstance(c, Real):
        bad: list[tuple[object, type[Exception]]] = [
            ("1", TypeError),
            (True, TypeError),
            (math.nan, ValueError),
            (math.inf, ValueError),
        ]
        if c.lo is not None:
            bad.append((c.lo if c.lo_open else _beyond(c.lo, up=False), ValueError))
        if c.hi is not None:
            bad.append((c.hi if c.hi_open else _beyond(c.hi, up=True), ValueError))
        return bad
    if isinstance(c, Integer):
        bad = [(1.5, TypeError), (True, TypeError), ("3", TypeError)]
        if c.lo is not None:
            bad.append((c.lo - 1, ValueError))
        if c.hi is not None:
            bad.append((c.hi + 1, ValueError))
        return bad
    if isinstance(c, OneOf):
        if all(isinstance(v, str) for v in c.choices):
            return [("no-such-choice", ValueError), (1, TypeError)]
        return [(sum(c.choices) + 1.0, ValueError), (True, TypeError), ("0.5", TypeError)]
    if isinstance(c, Optional):
        return invalid_values(c.inner)
    if isinstance(c, Auto):
        return [*invalid_values(c.inner), ("automatic", TypeError)]
    if isinstance(c, InstanceOf):
        return [(object(), TypeError)]
    if isinstance(c, TupleOf):
        bad = [(5, TypeError), ("ab", TypeError)]
        n = 1 if c.length is None else c.length
        bad += [((value,) * n, exc) for value, exc in invalid_values(c.item)]
        if c.length is not None:
            bad.append(((), ValueError))
        return bad
    if isinstance(c, Seed):
        return [(-1, ValueError), (2**63, ValueError), (1.5, TypeError), (True, TypeError)]
    raise AssertionError(f"no invalid values for {c!r}")


def _cases() -> list[Any]:
    cases = []
    for cls, base in CONFIGS:
        for f in fields(cls):
            option = field_option(f)
            assert option is not None, f"{cls.__name__}.{f.name} declares no constraint"
            for value, exc in invalid_values(option.constraint):
                cases.append(
                    pytest.param(
                        cls, base, f.name, value, exc, id=f"{cls.__name__}.{f.name}={value!r}"
                    )
                )
    return cases


@pytest.mark.parametrize(("cls", "base"), CONFIGS, ids=[c.__name__ for c, _ in CONFIGS])
def test_config__every_field_declares_a_constraint_and_the_defaults_pass(
    cls: type, base: dict[str, Any]
) -> None:
    assert all(field_option(f) is not None for f in fields(cls))
    cls(**base)


@pytest.mark.parametrize(("cls", "base", "name", "value", "exc"), _cases())
def test_config__each_field_rejects_what_its_constraint_forbids(
    cls: type, base: dict[str, Any], name: str, value: object, exc: type[Exception]
) -> None:
    with pytest.raises(exc) as info:
        cls(**{**base, name: value})
    assert type(info.value) is exc
    assert f"{cls.__name__}.{name}" in str(info.value) and " must be " in str(info.value)


def _cli_fields() -> list[Any]:
    return [f for f in fields(MapConfig) if (o := field_option(f)) is not None and o.cli]


@pytest.mark.parametrize("f", _cli_fields(), ids=lambda f: f.name)
def test_map_cli__options_come_from_the_config_fields(f: Any) -> None:
    from fuzzyterrain.cli.main import build_parser

    option = field_option(f)
    assert option is not None and option.cli is not None
    sub = build_parser()._subparsers._group_actions[0].choices["map"]  # type: ignore[union-attr]
    action = next(a for a in sub._actions if option.cli in a.option_strings)
    assert action.dest == f.name
    default = (
        "none"
        if f.default is None
        else f"{f.default:g}"
        if isinstance(f.default, float)
        else f.default
    )
    assert action.help == f"{option.help} (default {default})"


@pytest.mark.parametrize(
    ("flag", "value"),
    [
        (field_option(f).cli, str(value))  # type: ignore[union-attr]
        for f in _cli_fields()
        for value, _ in invalid_values(field_option(f).constraint)  # type: ignore[union-attr]
        if isinstance(value, int | float) and not isinstance(value, bool)
    ],
)
def test_map_cli__invalid_values_are_usage_errors_naming_the_flag(
    tmp_path: Any, capsys: pytest.CaptureFixture[str], flag: str, value: str
) -> None:
    from fuzzyterrain.cli.main import main

    missing = tmp_path / "missing.npz"  # the option check comes before any read
    argv = ["map", str(missing), "--out", str(tmp_path / "o"), "--train", "hybrid", flag, value]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse: a value it cannot read as the field's type
        code = exc.code  # type: ignore[assignment]
    assert code == 2
    err = capsys.readouterr().err
    assert flag in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_map_cli__p_none_trains_on_all_points_and_unset_options_keep_the_defaults() -> None:
    from fuzzyterrain.cli.main import build_parser
    from fuzzyterrain.cli.options import config_options

    args = build_parser().parse_args(["map", "--out", "o", "--p", "None", "--k", "3"])
    assert config_options(args, MapConfig) == {"p": None, "k": 3}
    assert MapConfig(**config_options(args, MapConfig)) == MapConfig(p=None, k=3)
