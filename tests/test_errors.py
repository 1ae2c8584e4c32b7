"""The error hierarchy: one module defines every exception and warning class of the library."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import fuzzyterrain
from fuzzyterrain import errors

SRC = Path(__file__).resolve().parents[1] / "src" / "fuzzyterrain"
#: The CLI's own classes: the usage error (exit code 2) and the signal exception.
CLI_ONLY = {"cli/usage.py": {"UsageError"}, "cli/main.py": {"Terminated"}}


def exception_classes(tree: ast.Module) -> set[str]:
    return {
        node.name
        for node in ast.walk(tree)
        if isinstance(node, ast.ClassDef)
        and any(
            isinstance(base, ast.Name) and base.id.endswith(("Error", "Exception", "Warning"))
            for base in node.bases
        )
    }


def test_errors__every_exception_class_is_defined_in_errors_py() -> None:
    found = {}
    for file in sorted(SRC.rglob("*.py")):
        rel = file.relative_to(SRC).as_posix()
        names = exception_classes(ast.parse(file.read_text())) - CLI_ONLY.get(rel, set())
        if names and rel != "errors.py":
            found[rel] = sorted(names)
    assert not found, f"define these in fuzzyterrain/errors.py: {found}"


def test_exception_classes__sees_a_subclass_of_a_project_error() -> None:
    tree = ast.parse("class A(ScanFormatError, FileNotFoundError): ...\nclass B(Base): ...")
    assert exception_classes(tree) == {"A"}


@pytest.mark.parametrize("name", errors.__all__)
def test_errors__every_class_is_exported_at_top_level(name: str) -> None:
    assert getattr(fuzzyterrain, name) is getattr(errors, name)


@pytest.mark.parametrize("name", errors.__all__)
def test_errors__every_error_derives_from_the_root(name: str) -> None:
    cls = getattr(errors, name)
    root = errors.FuzzyTerrainWarning if name.endswith("Warning") else errors.FuzzyTerrainError
    assert issubclass(cls, root)


_OPTION = re.compile(r"(?<![\w-])--[a-z][a-z-]*")


def option_names(tree: ast.Module) -> list[str]:
    """CLI option names (``--force``) in the string literals of a module, docstrings and the
    declared flag and help of a config field (``constraint(..., cli="--k", help=...)``) aside."""
    bare = {id(node.value) for node in ast.walk(tree) if isinstance(node, ast.Expr)}
    bare |= {  # command-line metadata of a config field: its flag and help text
        id(kw.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Name)
        and node.func.id == "constraint"
        for kw in node.keywords
        if kw.arg in ("cli", "help")
    }
    return [
        match
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in bare
        for match in _OPTION.findall(node.value)
    ]


def test_library_messages__name_parameters_not_cli_options() -> None:
    found = {}
    for file in sorted(SRC.rglob("*.py")):
        rel = file.relative_to(SRC).as_posix()
        if rel.startswith("cli/"):
            continue
        names = option_names(ast.parse(file.read_text()))
        if names:
            found[rel] = names
    assert not found, f"library messages name CLI options (the CLI adds those): {found}"


def test_option_names__finds_a_flag_in_an_f_string_but_not_in_a_docstring() -> None:
    tree = ast.parse(
        '"""Use ``--force``."""\nmsg = f"{p!r} exists; use --force."\nx = "a--b ---"\n'
        'k: int = field(metadata=constraint(Integer(), cli="--k"))'
    )
    assert option_names(tree) == ["--force"]
