"""Properties of the whole CLI under random option values and damaged inputs of every format.

Whatever the arguments, ``fuzzyterrain`` exits with 0, 1 or 2, lets no exception escape, prints no
traceback and no warning, ends a failure with one ``fuzzyterrain: error: ...`` line, leaves no new
file or folder behind when it fails (hidden staging folders included) and never changes a file
that was in the working folder before. Each example runs in a fresh folder holding the input, a
pose file, an earlier output folder and a bystander file. Examples are derandomised (reproducible
in CI); the command line of a falsifying example is printed with it.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import traceback
import warnings
from collections.abc import Callable, Iterator
from importlib.util import module_from_spec, spec_from_file_location
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pytest
from hypothesis import given, note, settings
from hypothesis import strategies as st

from fuzzyterrain.cli.main import main

PREFIX = "fuzzyterrain: error: "
NASTY = ("0", "-0", "-1", "1e-300", "5e-324", "1e30", "1e45", "1e308", "-1e308", "2e308", "nan",
         "inf", "-inf", "", " ", "abc", "1,2", "1_0", "\u0663", "9" * 30)  # fmt: skip
NASTY_INT = (*NASTY, "2.5", "1e3", "35", "1000", str(2**63), "9" * 5000)
NASTY_TRIPLE = ("1e30,0,0", "0,0,1e308", "nan,0,0", "inf,0,0", "-1e308,1e308,0", "0,0",
                "0,0,0,0", "", "a,b,c", "5e-324,0,0")  # fmt: skip
SUFFIXES = (".npz", ".npy", ".pcd", ".ply", ".las", ".laz", ".e57", ".xyz", ".csv", ".txt",
            ".asc", ".bag", ".db3", ".mcap", ".NPZ", ".Pcd", "", ".unknown")  # fmt: skip
TRANSFORMS: dict[str, str] = {
    "identity": "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n",
    "turned": "0 -1 0 1\n1 0 0 2\n0 0 1 0.5\n0 0 0 1\n",
    "nan": "1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n",
    "huge": "1 0 0 1e308\n0 1 0 0\n0 0 1 0\n0 0 0 1\n",
    "scaled": "2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n",
    "3x3": "1 0 0\n0 1 0\n0 0 1\n",
    "garbage": "hello\n",
    "empty": "",
}
MEMORY_HEADROOM = 4 << 30
SETTINGS = settings(max_examples=150, deadline=None, derandomize=True, database=None)


class Damage(NamedTuple):
    """How the input file of one example is made from a valid file."""

    source: str  # key of the ``valid`` fixture
    kind: str  # intact, truncate, flip, number, array, empty, missing, folder
    detail: Any = None
    suffix: str | None = None  # rename to this suffix


# --------------------------------------------------------------------------- valid input files


def _writers() -> Any:
    path = Path(__file__).parents[1] / "scan" / "cloud_writers.py"
    spec = spec_from_file_location("cloud_writers", path)
    assert spec is not None and spec.loader is not None
    module = module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def valid(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A small simulated scan (32 x 271 beams) as a range image and in every point-cloud format."""
    from fuzzyterrain.scan.range_scan import beam_points
    from fuzzyterrain.simulate import (
        ScannerConfig,
        SimulationConfig,
        simulate_scan,
        write_simulation,
    )

    w, d = _writers(), tmp_path_factory.mktemp("valid")
    scanner = ScannerConfig(dphi_deg=1.0, dpsi_deg=4.24)
    scan, truth = simulate_scan(SimulationConfig(scene="close-front", scanner=scanner))
    write_simulation(d / "scan.npz", scan, truth)
    rows, cols = np.indices(scan.shape).reshape(2, -1)
    grid, organized, xyz = scan.shape, beam_points(scan, rows, cols), scan.points()
    for encoding in ("ascii", "binary", "binary_compressed"):
        w.write_pcd(d / f"{encoding}.pcd", organized, encoding=encoding, grid=grid)
    w.write_ply(d / "text.ply", xyz, text=True)
    w.write_ply(d / "binary.ply", xyz)
    w.write_las(d / "cloud.las", xyz)
    w.write_las(d / "cloud.laz", xyz)
    w.write_e57(d / "cloud.e57", organized, grid=grid)
    for suffix in (".xyz", ".txt"):
        w.write_text(d / f"cloud{suffix}", xyz)
    w.write_text(d / "cloud.csv", xyz, header="x,y,z")
    np.save(d / "cloud.npy", organized.reshape(*grid, 3))
    small, small_grid = w.sample_xyz(organized=True), (w.ROWS, w.COLS)  # 24 points
    w.write_pcd(d / "small.pcd", small, encoding="ascii", grid=small_grid)
    np.save(d / "small.npy", small.reshape(*small_grid, 3))
    w.write_bag(d / "ros1.bag", [organized], ros1=True, grid=grid)
    mcap = w.write_bag(d / "ros2", [organized], ros1=False, grid=grid, mcap=True)
    shutil.move(next(mcap.glob("*.mcap")), d / "ros2.mcap")
    return {p.name: p for p in d.iterdir() if p.is_file()}


# --------------------------------------------------------------------------- strategies


Opt = tuple[st.SearchStrategy[str], st.SearchStrategy[str]]
"""Good values (valid or on the boundary) and bad values of one option."""


def choice(*values: str) -> st.SearchStrategy[str]:
    return st.sampled_from(values)


def number(*good: str) -> Opt:
    return choice(*good), choice(*NASTY)


def integer(*good: str) -> Opt:
    return choice(*good), choice(*NASTY_INT)


def damage(sources: tuple[str, ...]) -> st.SearchStrategy[Damage]:
    pos = st.integers(0, 2**31)
    kinds = st.one_of(
        st.just(("intact", None)),
        st.tuples(st.just("truncate"), pos),
        st.tuples(st.just("flip"), st.lists(st.tuples(pos, st.integers(0, 7)), min_size=1, max_size=4)),
        st.tuples(st.just("number"), st.tuples(st.integers(0, 24), choice(*NASTY[:12], "99999999999"))),
        st.tuples(st.just("array"), st.tuples(choice("range_m", "phi_rad", "psi_rad", "sensor_height_m", "min_range_m", "max_range_m"),
                                              choice("nan", "inf", "huge", "negative", "empty", "transpose", "scalar", "int", "str", "object", "drop"))),
        st.sampled_from([("empty", None), ("missing", None), ("folder", None)]),
    )  # fmt: skip
    return st.builds(
        lambda src, kd, sfx: Damage(src, kd[0], kd[1], sfx),
        st.sampled_from(sources),
        kinds,
        st.none() | st.sampled_from(SUFFIXES),
    )


OUTS = choice("out", "nested/deeper/out", "out.d", "\u00fc out", "-", "scan.npz/out", "keep.txt/o")
MAP_OPTIONS: dict[str, Opt] = {
    "--k": integer("3", "1", "2", "7"),
    "--r": number("1.3", "1.05", "2", "1.0000001", "1"),
    "--u-max": number("10", "5", "3", "1e6"),
    "--p": number("0.5", "1", "0.2", "none", "all", "NONE"),
    "--cell": number("0.1", "0.25", "0.5"),
    "--v-min": number("0.1", "0", "1", "0.5"),
    "--max-ground-slope": number("40", "90", "30", "1"),
    "--smoothing": number("0", "0.1", "10", "1e-3"),
    "--train": (choice("lse", "hybrid"), choice("LSE", "")),
    "--epochs": (choice("1", "2"), choice(*(v for v in NASTY_INT if v != "1000"))),  # slow
    "--grid-step": number("0.1", "0.25", "0.5", "1"),
    "--min-range": number("0.1", "0.5", "2"),
    "--max-range": number("30", "10", "5"),
    "--max-height": number("0", "1", "-0.5", "10"),
    "--origin": (choice("0,0,0", "0,0,1", "1,-2,0.5"), choice(*NASTY_TRIPLE)),
    "--rotation-axis": (
        choice("x", "y", "z", "0,0,1", "1,0,0", "0,1,1"),
        choice("1e308,1e308,0", "0,0,0", "nan,0,1", "inf,0,0", "w", "", "1,2", "X", "1e-300,0,0"),
    ),
    "--resolution-deg": (
        choice("1 1", "4.24 0.25", "0.5 2"),
        choice("1e-300 1e-300", "1e308 1e308", "0 0", "nan 1", "-1 1", "180 180", "5e-324 1"),
    ),
    "--index": integer("0", "1"),
    "--time": number("0", "0.5", "1", "100"),
    "--topic": (choice("/points"), choice("/chatter", "/nope", "")),
    "--frame": (choice("paper", "rep103"), choice("REP103")),
    "--transform": (choice("identity", "turned"), choice(*list(TRANSFORMS)[2:], "missing")),
    "--format": (
        choice("json", "grid", "json,grid", "png", "geotiff", "gridmap", "ply", "obj"),
        choice("json,grid,geotiff,gridmap,ply,obj", "", ",", "shp", "json,json", "JSON", " json "),
    ),
    "--frame-id": (
        choice("map", "odom", "/map", "a b", "\u00fc"),
        choice("", " ", "x" * 300, "a\nb"),
    ),
}
SPREAD = ("--resolution-deg", "--person", "--rock", "--tree")  # options with several values
FLAGS = ("--no-plot", "--force", "-q")


class Case(NamedTuple):
    """One command line and the files it reads (made in the example's fresh folder)."""

    argv: list[str]
    inputs: tuple[tuple[str, Damage], ...] = ()
    pose: str | None = None  # key of TRANSFORMS written to pose.tf


def _scan_name(d: Damage) -> str:
    return "scan" + (Path(d.source).suffix if d.suffix is None else d.suffix)


def _options(draw: st.DrawFn, options: dict[str, Opt]) -> dict[str, str]:
    """Up to four options with good values, one of which may get a bad value instead."""
    names = draw(st.lists(st.sampled_from(sorted(options)), max_size=4, unique=True))
    bad = draw(st.none() | st.sampled_from(names)) if names else None
    return {name: draw(options[name][1 if name == bad else 0]) for name in names}


def _arguments(opts: dict[str, str]) -> list[str]:
    """``--name=value``, or ``--name v1 v2`` for options with several values."""
    args: list[str] = []
    for name, value in opts.items():
        args += [name, *value.split(" ")] if name in SPREAD else [f"{name}={value}"]
    return args


def _pose(opts: dict[str, str]) -> str | None:
    pose = opts.get("--transform")
    if pose is not None:
        opts["--transform"] = "nope.tf" if pose == "missing" else "pose.tf"
    return None if pose == "missing" else pose


@st.composite
def map_case(draw: st.DrawFn, sources: tuple[str, ...], *, intact: bool = False) -> Case:
    scan = Damage(draw(st.sampled_from(sources)), "intact") if intact else draw(damage(sources))
    opts = _options(draw, MAP_OPTIONS)
    if "--epochs" in opts:
        opts.setdefault("--train", "hybrid")
    pose = _pose(opts)
    argv = ["map", _scan_name(scan), "--out", draw(OUTS)]
    argv += _arguments(opts)
    argv += draw(st.lists(st.sampled_from(FLAGS), max_size=2, unique=True))
    if "--format" not in opts:
        argv.append("--no-plot")  # map.png takes seconds: only when --format asks for it
    return Case(argv, ((argv[1], scan),), pose)


SIM_OPTIONS: dict[str, Opt] = {
    "--seed": integer("0", "1", "123"),
    "--dpsi-deg": number("4.24", "4", "3"),
    "--psi-min-deg": number("-90", "-80", "-70"),
    "--psi-max-deg": number("-60", "-45", "-89"),
    "--person": (choice("3 4", "-2 5"), choice("1e308 0", "nan 0", "0 0", "1e30 1e30", "1")),
    "--rock": (
        choice("1 5 0.3 0.2"),
        choice("0 5 1e308 1", "1e308 5 1 1", "0 5 -1 -1", "0 5 0 0", "0 5 inf 1", "0 5 1 nan"),
    ),
    "--tree": (choice("2 6"), choice("0 0", "0 1e30", "1e308 1", "-inf 0")),
}


@st.composite
def simulate_case(draw: st.DrawFn) -> Case:
    from fuzzyterrain.cli.simulate_cmd import SCENE_NAMES

    argv = ["simulate"]
    argv += draw(st.lists(choice(*SCENE_NAMES) | choice("", "moon", "NONE"), max_size=1))
    out = draw(
        st.none() | choice("sim.npz", "sub/sim.npz", "sim.txt", "sim", "sim.NPZ", "old/s.npz")
    )
    argv += [] if out is None else ["--out", out]
    opts = {"--dpsi-deg": "4.24", "--psi-min-deg": "-90", "--psi-max-deg": "-60"}  # 8 lines
    opts.update(_options(draw, SIM_OPTIONS))
    argv += _arguments(opts)
    flags = ("--no-noise", "--flat", "--force", "-q", "--list")
    argv += draw(st.lists(st.sampled_from(flags), max_size=2, unique=True))
    return Case(argv)


REPRODUCE_OPTIONS: dict[str, Opt] = {
    "--seed": integer("0", "1"),
    "--dpsi-deg": number("4.24", "4"),
    "--scenes": (choice("none", "far"), choice("", "none,none", "moon", ",", "NONE")),
    "--transform": MAP_OPTIONS["--transform"],
    "--frame": (choice("paper", "rep103"), choice("x")),
    "--min-range": number("0.1", "0.5"),
    "--max-height": number("1", "0"),
}


@st.composite
def reproduce_case(draw: st.DrawFn, sources: tuple[str, ...], *, figures: bool = False) -> Case:
    scans = draw(st.lists(damage(sources), max_size=2))
    inputs = tuple(
        (stem + _scan_name(d)[4:], d)
        for stem, d in zip(("scan", "other")[: len(scans)], scans, strict=True)
    )
    opts = _options(draw, REPRODUCE_OPTIONS)
    pose = _pose(opts)
    if not scans:
        opts = {"--dpsi-deg": "4.24", "--scenes": "none", **opts}
    argv = ["reproduce", *dict(inputs), "--out", draw(OUTS)]
    argv += _arguments(opts)
    argv += draw(st.lists(choice("--no-qslim", "--qslim"), min_size=1, max_size=2))
    argv += [] if figures and draw(st.booleans()) else ["--no-figures"]
    argv += draw(st.lists(st.sampled_from(("--force", "-q")), max_size=1))
    return Case(argv, inputs, pose)


# --------------------------------------------------------------------------- running the CLI


def _make_input(d: Damage, valid: dict[str, Path], target: Path) -> None:
    if d.kind == "missing":
        return
    if d.kind == "folder":
        target.mkdir()
        return
    data = valid[d.source].read_bytes()
    if d.kind == "truncate":
        data = data[: d.detail % len(data)]
    elif d.kind == "flip":
        buf = bytearray(data)
        for p, bit in d.detail:
            buf[p % len(buf)] ^= 1 << bit
        data = bytes(buf)
    elif d.kind == "number":
        head = data[:4096].decode("latin-1")
        tokens = list(re.finditer(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", head))
        if tokens:
            m = tokens[d.detail[0] % len(tokens)]
            head = head[: m.start()] + d.detail[1] + head[m.end() :]
            data = head.encode("latin-1") + data[4096:]
    elif d.kind == "array" and d.source.endswith((".npz", ".npy")):
        data = _rewrite(data, d.source.endswith(".npz"), *d.detail)
    elif d.kind == "empty":
        data = b""
    target.write_bytes(data)


def _rewrite(data: bytes, npz: bool, key: str, how: str) -> bytes:
    """The arrays of an .npz file (``key``) or of an .npy file, with one spoilt or dropped."""
    loaded = np.load(io.BytesIO(data))
    arrays = dict(loaded) if npz else {key: loaded}
    if how == "drop" and npz:
        del arrays[key]
    else:
        arrays[key] = _spoil(arrays[key], how)
    fh = io.BytesIO()
    if npz:
        np.savez(fh, **arrays)
    else:
        np.save(fh, arrays[key])  # object arrays are pickled, which readers must refuse
    return fh.getvalue()


def _spoil(a: np.ndarray[Any, Any], how: str) -> np.ndarray[Any, Any]:
    spoilt: dict[str, Callable[[], Any]] = {
        "nan": lambda: np.full_like(a, np.nan, dtype=np.float64),
        "inf": lambda: np.full_like(a, np.inf, dtype=np.float64),
        "huge": lambda: np.asarray(a, dtype=np.float64) * 1e300,
        "negative": lambda: -np.abs(np.asarray(a, dtype=np.float64)) - 1.0,
        "empty": lambda: a.reshape(-1)[:0],
        "transpose": lambda: a.T if a.ndim == 2 else a.reshape(-1)[::-1].copy(),
        "scalar": lambda: np.float64(1.0),
        "int": lambda: np.nan_to_num(np.asarray(a, dtype=np.float64)).astype(np.int64),
        "str": lambda: np.full(a.shape, "x"),
        "object": lambda: np.array([1, None], dtype=object),
        "drop": lambda: np.zeros(0),
    }
    return np.asarray(spoilt[how]())


@contextlib.contextmanager
def example_folder(valid: dict[str, Path]) -> Iterator[Path]:
    """A fresh folder with the ground truth, a bystander file and an earlier output folder."""
    folder = Path(tempfile.mkdtemp(prefix="run", dir=valid["scan.npz"].parent.parent))
    shutil.copy(valid["scan.truth.npz"], folder / "scan.truth.npz")
    (folder / "keep.txt").write_text("a bystander\n")
    (folder / "old").mkdir()
    (folder / "old" / "summary.json").write_text("{}\n")  # an earlier output folder
    try:
        yield folder
    finally:
        shutil.rmtree(folder)


def _listing(root: Path) -> dict[str, str]:
    """Relative path -> sha256 of every file, "dir" for every folder (hidden ones included)."""
    found: dict[str, str] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames:
            found[os.path.relpath(os.path.join(dirpath, name), root)] = "dir"
        for name in filenames:
            path = os.path.join(dirpath, name)
            found[os.path.relpath(path, root)] = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    return found


def _address_space_cap(extra_bytes: int) -> int:
    """This process's current virtual size plus ``extra_bytes`` (Linux), else no limit."""
    import resource

    try:
        status = Path("/proc/self/status").read_text()
    except OSError:
        return resource.RLIM_INFINITY
    kib = int(re.search(r"VmSize:\s*(\d+) kB", status).group(1))  # type: ignore[union-attr]
    return kib * 1024 + extra_bytes


@contextlib.contextmanager
def memory_cap() -> Iterator[None]:
    """At most 4 GiB more address space: an allocation that no small input can need fails with
    MemoryError (which main reports) instead of summoning the OOM killer on the test machine."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = _address_space_cap(MEMORY_HEADROOM)
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def run_in_process(argv: list[str], folder: Path) -> tuple[object, str, list[str], str]:
    """``main(argv)`` in ``folder``: exit code, stderr, warnings and any escaped exception."""
    err, escaped = io.StringIO(), ""
    with (
        memory_cap(),
        contextlib.chdir(folder),
        contextlib.redirect_stdout(io.StringIO()),
        contextlib.redirect_stderr(err),
        warnings.catch_warnings(record=True) as caught,
    ):
        warnings.simplefilter("always")
        code: object = None
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse exits by itself
            code = exc.code
        except Exception:  # anything else escaping main() is a failure
            escaped = traceback.format_exc()
    return code, err.getvalue(), [f"{w.category.__name__}: {w.message}" for w in caught], escaped


def problems(
    argv: list[str],
    folder: Path,
    run: Callable[[list[str], Path], tuple[object, str, list[str], str]] = run_in_process,
) -> list[str]:
    """Run the CLI once and list every broken property (empty: all hold)."""
    before = _listing(folder)
    code, stderr, caught, escaped = run(argv, folder)
    after, found = _listing(folder), []
    if escaped:
        found.append(f"exception escaped main():\n{escaped}")
    if code not in (0, 1, 2):
        found.append(f"exit code {code!r} not in (0, 1, 2)")
    if "Traceback" in stderr:
        found.append("traceback on stderr")
    if caught:
        found.append(f"warnings: {caught}")
    if "out of memory" in stderr:
        found.append("out of memory: asked for > 4 GiB on a small input (an unchecked value)")
    lines = stderr.strip().splitlines()
    errors = [line for line in lines if line.startswith(PREFIX)]
    one_final = len(errors) == 1 and lines[-1] == errors[0]
    if code == 1 and not (one_final and (len(lines) == 1 or "-q" not in argv)):
        found.append("exit 1 without one final 'fuzzyterrain: error: ' line (the only one with -q)")
    if code == 2 and not (lines and lines[-1].startswith(PREFIX)):
        found.append("exit 2 without a final 'fuzzyterrain: error: ' line on stderr")
    changed = sorted(p for p in before if after.get(p) != before[p])
    if changed:
        found.append(f"pre-existing entries changed or removed: {changed}")
    new = sorted(set(after) - set(before))
    allowed = _outputs(argv) if code == 0 else ()
    stray = [p for p in new if not any(_within(p, a) for a in allowed)]
    if stray:
        found.append(f"exit {code!r} left new entries: {stray}")
    if allowed and not any(_within(p, a) for p in new for a in allowed):
        found.append("exit 0 but no output written")
    if found:
        found.append(f"stderr: {stderr.strip()[-600:]!r}")
    return found


def _outputs(argv: list[str]) -> tuple[str, ...]:
    if "--list" in argv:
        return ()
    out = os.path.normpath(argv[argv.index("--out") + 1])
    if argv[0] == "simulate":
        return out, os.path.normpath(out[: -len(".npz")] + ".truth.npz")
    return (out,)


def _within(path: str, output: str) -> bool:
    """``path`` is ``output``, inside it, or one of its (new) parent folders."""
    return path == output or path.startswith(output + os.sep) or output.startswith(path + os.sep)


def describe(case: Case) -> str:
    return f"cd RUN && fuzzyterrain {shlex.join(case.argv)}  # inputs {list(case.inputs)}, pose.tf {case.pose}"


def check(case: Case, valid: dict[str, Path]) -> None:
    """Assert every property for one case, in a fresh folder."""
    with example_folder(valid) as folder:
        for name, d in case.inputs:
            _make_input(d, valid, folder / name)
        if case.pose is not None:
            (folder / "pose.tf").write_text(TRANSFORMS[case.pose])
        found = problems(case.argv, folder)
    assert not found, "\n".join([describe(case), *found])


# --------------------------------------------------------------------------- the properties

SOURCES = ("scan.npz", "ascii.pcd", "binary.pcd", "binary_compressed.pcd", "text.ply",
           "binary.ply", "cloud.las", "cloud.laz", "cloud.e57", "cloud.xyz", "cloud.txt",
           "cloud.csv", "cloud.npy", "small.pcd", "small.npy", "ros1.bag", "ros2.mcap")  # fmt: skip


@SETTINGS
@given(case=map_case(SOURCES, intact=True))
def test_map__random_options_on_valid_inputs(valid: dict[str, Path], case: Case) -> None:
    note(describe(case))
    check(case, valid)


@SETTINGS
@given(case=map_case(SOURCES))
def test_map__damaged_inputs(valid: dict[str, Path], case: Case) -> None:
    note(describe(case))
    check(case, valid)


@settings(SETTINGS, max_examples=60)
@given(case=simulate_case())
def test_simulate__random_options(valid: dict[str, Path], case: Case) -> None:
    note(describe(case))
    check(case, valid)


@settings(SETTINGS, max_examples=25)
@given(case=reproduce_case(SOURCES))
def test_reproduce__random_options_and_inputs(valid: dict[str, Path], case: Case) -> None:
    note(describe(case))
    check(case, valid)


@pytest.mark.slow
@settings(SETTINGS, max_examples=60)
@given(case=map_case(SOURCES) | simulate_case() | reproduce_case(SOURCES, figures=True))
def test_cli__larger_sweep(valid: dict[str, Path], case: Case) -> None:
    note(describe(case))
    check(case, valid)


def _case(line: str, source: str | None = None, kind: str = "intact", *detail: Any) -> Case:
    """``line`` reading ``source`` (made as its second word) damaged by ``kind``."""
    argv = shlex.split(line)
    if source is None:
        return Case(argv)
    d = Damage(source, kind, detail or None, Path(argv[1]).suffix)
    return Case(argv, ((argv[1], d),), "huge" if "--transform=pose.tf" in argv else None)


FOUND = [  # failures the sweeps found (issue 8), each kept as an explicit case
    _case("map scan.npz --out o --r=1e45 --no-plot", "scan.npz"),
    _case("map scan.pcd --out o --origin=1e30,0,0 --no-plot", "binary.pcd"),
    _case("map scan.pcd --out o --origin=1e308,0,0 --no-plot", "binary.pcd"),
    _case("map scan.npz --out o --no-plot", "cloud.npy"),  # an .npy file named .npz
    _case("map scan.pcd --out o --no-plot", "ascii.pcd", "number", 12, "1e30"),  # VIEWPOINT 1e30
    _case("map scan.ply --out o --rotation-axis=1e308,1e308,0 --no-plot", "text.ply"),
    _case("map scan.las --out o --resolution-deg 1e-300 1e-300 --no-plot", "cloud.las"),
    _case("map scan.ply --out o --transform=pose.tf --no-plot", "text.ply"),  # x + 1e308
    _case("map scan.npz --out o --max-range=1e45 --no-plot", "scan.npz"),
    _case("map scan.npz --out o --smoothing=1e308 --no-plot", "scan.npz"),
    _case("map scan.npz --out o --no-plot", "scan.npz", "array", "range_m", "huge"),  # 1e300 m
    _case("map scan.xyz --out o --no-plot", "cloud.xyz", "number", 0, "1e308"),  # x = 1e308
    _case("map scan.mcap --out o --no-plot", "ros2.mcap", "number", 13, "1e-300"),  # INT8=1e-300
    _case("simulate none --out s.npz --dpsi-deg=4.24 --psi-max-deg=-60 --person 1e308 0"),
    _case("simulate none --out s.npz --dpsi-deg=4.24 --psi-max-deg=-60 --rock 1e308 5 1 1"),
    _case("reproduce scan.ply --out r --transform=pose.tf --no-qslim --no-figures", "text.ply"),
]


@pytest.mark.parametrize("case", FOUND, ids=lambda case: " ".join(case.argv))
def test_cli__cases_found_by_the_sweeps(valid: dict[str, Path], case: Case) -> None:
    check(case, valid)


@pytest.mark.parametrize(
    "line",
    [
        "map scan.npz --out o --topic=/points",
        "map scan.npz --out o --origin=0,0,0",
        "map scan.npz --out o --transform=keep.txt",
        "map scan.pcd --out o --max-range=5",
    ],
)
def test_map__contradictory_options_are_usage_errors_before_reading(
    valid: dict[str, Path], line: str
) -> None:
    """The scan is garbage: exit 2 (not 1) shows the options were refused before reading it."""
    with example_folder(valid) as folder:
        (folder / shlex.split(line)[1]).write_bytes(b"garbage")
        code, stderr, _, _ = run_in_process(shlex.split(line), folder)
    assert code == 2, f"fuzzyterrain {line}: exit {code}, {stderr.strip()!r}"


def _cap_child() -> None:
    import resource

    cap = _address_space_cap(MEMORY_HEADROOM + (2 << 30))  # + the imports of numpy, scipy, ...
    resource.setrlimit(resource.RLIMIT_AS, (cap, resource.getrlimit(resource.RLIMIT_AS)[1]))


def run_subprocess(argv: list[str], folder: Path) -> tuple[object, str, list[str], str]:
    """The real entry point: ``python -m fuzzyterrain.cli.main ARGV`` in ``folder``."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    cmd = [sys.executable, "-m", "fuzzyterrain.cli.main", *argv]
    done = subprocess.run(
        cmd,
        cwd=folder,
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        preexec_fn=_cap_child,
    )
    return done.returncode, done.stderr, [], ""


@pytest.mark.parametrize(
    "case",
    [
        Case(["-q", "map", "scan.npz", "--out", "o", "--k", "3"], (("scan.npz", Damage("scan.npz", "intact")),)),
        Case(["map", "scan.npz", "--out", "o", "--r", "1e45"], (("scan.npz", Damage("scan.npz", "intact")),)),
        Case(["map", "scan.pcd", "--out", "o", "--origin", "1e30,0,0"], (("scan.pcd", Damage("binary.pcd", "intact")),)),
        Case(["map", "scan.npz", "--out", "o"], (("scan.npz", Damage("cloud.npy", "intact", None, ".npz")),)),
        Case(["map", "scan.ply", "--out", "o", "--k=abc"], (("scan.ply", Damage("text.ply", "intact")),)),
        Case(["map", "--out", "o", "--min-range", "1"]),
        Case(["simulate", "none", "--out", "s.txt"]),
        Case(["reproduce", "scan.npz", "--out", "r", "--scenes", "none"], (("scan.npz", Damage("scan.npz", "intact")),)),
    ],
    ids=lambda case: " ".join(case.argv),
)  # fmt: skip
def test_cli__real_entry_point(valid: dict[str, Path], case: Case) -> None:
    with example_folder(valid) as folder:
        for name, d in case.inputs:
            _make_input(d, valid, folder / name)
        found = problems(case.argv, folder, run_subprocess)
        assert not found, f"fuzzyterrain {shlex.join(case.argv)}\n" + "\n".join(found)
