"""The documentation's generated parts: CLI reference, API coverage, layer table, results pages."""

from __future__ import annotations

import ast
import importlib.util
import json
import pkgutil
import re
from pathlib import Path
from types import ModuleType

import pytest

import fuzzyterrain
from fuzzyterrain.cli.main import build_parser

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SRC = ROOT / "src" / "fuzzyterrain"


def load(path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


hooks = load(DOCS / "hooks.py")
docs_results = load(ROOT / "tools" / "docs_results.py")


def subparsers() -> dict[str, object]:
    return {name: sub for name, sub, _ in hooks._subcommands(build_parser())}


def test_cli_reference__lists_every_option_of_every_command() -> None:
    page = hooks.cli_reference()
    commands = subparsers()
    assert set(commands) == {"map", "simulate", "reproduce"}
    for name, sub in commands.items():
        assert f"## `fuzzyterrain {name}`" in page
        for action in sub._actions:  # type: ignore[attr-defined]
            for option in action.option_strings:
                row = rf"^\| `([^`]*, )?{re.escape(option)}[ ,`]"  # a row of an options table
                assert re.search(row, page, flags=re.MULTILINE), (name, option)


def test_cli_reference__help_text_is_escaped() -> None:
    page = hooks.cli_reference()
    assert "sensor\\_msgs/PointCloud2" in page  # no emphasis from underscores
    assert "expansion ratio &gt; 1" in page  # no raw HTML


def test_render__replaces_markers_and_rejects_unknown_ones() -> None:
    assert hooks.render("a\n<!-- generated: cli -->\nb").startswith("a\n## `fuzzyterrain`")
    with pytest.raises(ValueError, match="unknown generated block 'nope'"):
        hooks.render("<!-- generated: nope -->")


def test_exports_table__links_every_top_level_name() -> None:
    table = hooks.exports_table()
    for name, module in fuzzyterrain._EXPORTS.items():
        assert f"| [`ft.{name}`][{module}.{name}] | `{module}` |" in table


def public_modules() -> list[str]:
    return sorted(
        info.name
        for info in pkgutil.walk_packages([str(SRC)], prefix="fuzzyterrain.")
        if not any(part.startswith("_") for part in info.name.split("."))
        and not info.name.startswith("fuzzyterrain.cli")
    )


def test_api_pages__document_every_public_module() -> None:
    listed = set()
    for page in (DOCS / "api").glob("*.md"):
        listed |= set(re.findall(r"^::: ([\w.]+)$", page.read_text(), flags=re.MULTILINE))
    for name in listed:
        assert importlib.util.find_spec(name) is not None, f"docs/api lists missing {name}"
    missing = [
        m for m in public_modules() if not any(m == p or m.startswith(p + ".") for p in listed)
    ]
    assert not missing, f"add these modules to a page under docs/api/: {missing}"


def layer_table() -> dict[str, int]:
    """Module path (relative to src/fuzzyterrain) -> layer, from docs/architecture.md."""
    text = (DOCS / "architecture.md").read_text().split("## Where new features go")[0]
    layers = {}
    for level, cells in re.findall(r"^\| (\d+) \| (.*?) \|", text, flags=re.MULTILINE):
        for path in re.findall(r"`([\w/.]+)`", cells):
            layers[path.rstrip("/")] = int(level)
    return layers


def layer_of(module_file: Path, layers: dict[str, int]) -> int:
    rel = module_file.relative_to(SRC).as_posix()
    for path, level in layers.items():
        if rel == path or rel.startswith(path + "/"):
            return level
    raise AssertionError(f"{rel} is in no layer of docs/architecture.md")


def module_file(name: str) -> Path:
    parts = name.split(".")[1:]
    package = SRC.joinpath(*parts) / "__init__.py"
    return package if package.is_file() else SRC.joinpath(*parts).with_suffix(".py")


def test_architecture__layer_table_names_existing_modules() -> None:
    for path in layer_table():
        assert (SRC / path).exists(), f"docs/architecture.md lists {path}, which does not exist"


def test_architecture__imports_follow_the_layers() -> None:
    layers = layer_table()
    wrong = []
    for file in sorted(SRC.rglob("*.py")):
        if file == SRC / "__init__.py":  # the lazy facade stands outside the layers
            continue
        own = layer_of(file, layers)
        for node in ast.walk(ast.parse(file.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            else:
                continue
            for name in names:
                if name.startswith("fuzzyterrain.") and layer_of(module_file(name), layers) > own:
                    wrong.append(f"{file.relative_to(SRC)} imports {name}")
    assert not wrong, wrong


def test_layer_of__finds_an_upward_import() -> None:
    layers = layer_table()
    assert layer_of(SRC / "mapping" / "pipeline.py", layers) > layer_of(
        SRC / "fuzzy" / "sugeno.py", layers
    )
    assert layer_of(module_file("fuzzyterrain.cli.main"), layers) == max(layers.values())


def imported_modules(source: str) -> set[str]:
    """Modules of the package a module's source imports anywhere (top level, in functions, under
    ``TYPE_CHECKING``), as dotted names of existing modules."""
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        for name in names:
            while name.startswith("fuzzyterrain.") and not module_file(name).is_file():
                name = name.rpartition(".")[0]
            if name.startswith("fuzzyterrain."):
                found.add(name)
    return found


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph.get(v, set()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while (w := stack.pop()) != v:
                component.append(w)
            if component:
                cycles.append(sorted([v, *component]))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return cycles


def test_architecture__no_import_cycles() -> None:
    graph = {}
    for file in sorted(SRC.rglob("*.py")):
        parts = file.relative_to(SRC.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        graph[name] = imported_modules(file.read_text()) - {name}
    cycles = import_cycles(graph)
    assert not cycles, f"import cycles (make the dependency one-way): {cycles}"


def test_import_cycles__finds_a_cycle_through_a_type_checking_import() -> None:
    source = (
        "if TYPE_CHECKING:\n    from fuzzyterrain.evaluation.experiments import ExperimentConfig"
    )
    graph = {
        "fuzzyterrain.evaluation.results": imported_modules(source),
        "fuzzyterrain.evaluation.experiments": {"fuzzyterrain.evaluation.results"},
        "fuzzyterrain.evaluation.config": set(),
    }
    assert import_cycles(graph) == [
        ["fuzzyterrain.evaluation.experiments", "fuzzyterrain.evaluation.results"]
    ]


def fake_results(folder: Path) -> Path:
    (folder / "reproduce").mkdir(parents=True)
    (folder / "demo").mkdir()
    info = {"date": "2030-01-02 03:04 UTC", "cpu": "Test CPU", "cores": 2, "memory_gib": 24.0}
    info |= {"load_1min": 0.5, "platform": "Linux-test", "python": "3.11.9"}
    info |= {"numpy": "2.0.0", "scipy": "1.14.0", "commit": "abc123"}
    (folder / "machine.json").write_text(json.dumps(info))
    (folder / "reproduce" / "table1.md").write_text("# Table 1 — x\n\n| a |\n|---|\n| 1 |\n")
    (folder / "reproduce" / "table2.md").write_text("# Table 2 — y\n")
    (folder / "reproduce" / "findings.md").write_text("# Findings\n\n## (a) rule — **agrees**\n")
    (folder / "reproduce" / "pareto.md").write_text("# Pareto — z\n")
    for name in docs_results.FIGURES:
        (folder / "reproduce" / name).write_bytes(b"png " + name.encode())
    (folder / "demo" / "map.png").write_bytes(b"demo png")
    (folder / "reproduce.log").write_text("$ fuzzyterrain reproduce --out reproduce\nok\n")
    (folder / "benchmarks.log").write_text("$ python benchmarks/run_all.py\nfast\n")
    return folder


def test_docs_results_render__dated_pages_with_command_and_machine(tmp_path: Path) -> None:
    results = fake_results(tmp_path / "results")
    out = tmp_path / "generated"
    out.mkdir()
    docs_results.render(results, out)
    page = (out / "reproduce.md").read_text()
    header = "by `python tools/docs_results.py run RESULTS` on 2030-01-02 03:04 UTC, on Test CPU"
    assert header in page
    assert "(2 cores, 24.0 GiB, load average 0.5 at the start)" in page
    assert "commit `abc123`" in page
    assert "### Table 1 — x" in page and "#### (a) rule — **agrees**" in page
    assert "### Pareto — z" in page
    assert "$ fuzzyterrain reproduce --out reproduce\nok\n" in page
    for name in docs_results.FIGURES:
        assert f"![{name}](generated/reproduce/{name})" in page
        assert (out / "reproduce" / name).read_bytes() == b"png " + name.encode()
    assert "Busy machine" not in page
    bench = (out / "benchmarks.md").read_text()
    assert header in bench and "$ python benchmarks/run_all.py\nfast\n" in bench
    assert (out / "demo_map.png").read_bytes() == b"demo png"


def test_generated_pages__are_committed_and_dated() -> None:
    for name in ("reproduce.md", "benchmarks.md"):
        text = (DOCS / "generated" / name).read_text()
        assert text.startswith("<!-- Generated by tools/docs_results.py")
        assert re.search(r"on \d{4}-\d\d-\d\d \d\d:\d\d UTC, on ", text)
    for name in docs_results.FIGURES:
        assert (DOCS / "generated" / "reproduce" / name).is_file()


def test_readme__small_with_the_ci_test_command() -> None:
    readme = (ROOT / "README.md").read_text()
    assert len(readme.encode()) <= 6 * 1024
    ci_last = (ROOT / ".ci" / "run").read_text().strip().splitlines()[-1]
    assert f"```bash\n{ci_last}\n```" in readme
    assert "mkdocs build --strict" in readme
    for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", readme):
        if not target.startswith("http"):
            assert (ROOT / target).exists(), target


def test_docs_results_render__warns_about_a_busy_machine(tmp_path: Path) -> None:
    results = fake_results(tmp_path / "results")
    info = json.loads((results / "machine.json").read_text())
    (results / "machine.json").write_text(json.dumps(info | {"load_1min": 3.5}))
    out = tmp_path / "generated"
    out.mkdir()
    docs_results.render(results, out)
    for name in ("reproduce.md", "benchmarks.md"):
        assert "The load average was 3.5 on 2 cores" in (out / name).read_text()
