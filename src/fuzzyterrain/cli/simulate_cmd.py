"""``fuzzyterrain simulate``: write a simulated scan and its ground truth.

numpy and the library are imported inside :func:`simulate_command` only, so
``fuzzyterrain --help`` stays fast. :func:`run` adapts the parsed arguments to it.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fuzzyterrain._limits import DEFAULT_DPSI_DEG, DPSI_MAX_DEG, DPSI_MIN_DEG, SEED_MAX
from fuzzyterrain.cli.options import file_path

__all__ = ["SCENE_NAMES", "add_parser", "dpsi_deg_type", "run", "seed_type", "simulate_command"]

#: Built-in scenes (kept equal to ``fuzzyterrain.simulate.list_scenes()``; a test checks it).
SCENE_NAMES = ("none", "close-front", "close-side", "far")


def _float_in(lo: float, hi: float) -> Any:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            msg = f"expected a number, got {text!r}"
            raise argparse.ArgumentTypeError(msg) from None
        if not lo <= value <= hi:
            msg = f"expected a value in [{lo:g}, {hi:g}], got {text}"
            raise argparse.ArgumentTypeError(msg)
        return value

    return parse


def seed_type(text: str) -> int:
    """An argparse ``type``: a simulation seed, an integer in ``[0, SEED_MAX]``."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= SEED_MAX:
        msg = f"expected an integer in [0, 2**63 - 1], got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return value


dpsi_deg_type = _float_in(DPSI_MIN_DEG, DPSI_MAX_DEG)
"""An argparse ``type``: a pitch step within the scanner's range, in degrees."""


def add_parser(subparsers: Any) -> None:
    """Register the ``simulate`` subcommand on ``subparsers``."""
    p = subparsers.add_parser(
        "simulate",
        help="simulate a scan of the paper's scenes (pitching Hokuyo UTM-30LX)",
        description=(
            "Simulate one 3D scan of natural terrain by a pitching Hokuyo UTM-30LX and write the "
            "range-image NPZ plus its ground truth (OUT with .truth.npz)."
        ),
    )
    p.add_argument(
        "scene",
        nargs="?",
        choices=SCENE_NAMES,
        metavar="SCENE",
        help=f"scene to simulate: {', '.join(SCENE_NAMES)}",
    )
    p.add_argument("--list", action="store_true", help="list the scenes and exit")
    p.add_argument(
        "--out", "-o", type=file_path, metavar="SCAN.npz", help="output scan file (.npz)"
    )
    p.add_argument("--seed", type=seed_type, default=0, help="random seed (default 0)")
    p.add_argument(
        "--dpsi-deg",
        type=dpsi_deg_type,
        default=DEFAULT_DPSI_DEG,
        help=f"pitch step in degrees, {DPSI_MIN_DEG:g}..{DPSI_MAX_DEG:g} "
        f"(default {DEFAULT_DPSI_DEG:g})",
    )
    p.add_argument(
        "--psi-min-deg",
        type=_float_in(-90.0, 90.0),
        default=-90.0,
        help="lowest pitch in degrees (default -90)",
    )
    p.add_argument(
        "--psi-max-deg",
        type=_float_in(-90.0, 90.0),
        default=45.0,
        help="highest pitch in degrees (default 45)",
    )
    p.add_argument("--no-noise", action="store_true", help="noise-free ranges")
    p.add_argument("--flat", action="store_true", help="flat level ground instead of the terrain")
    p.add_argument(
        "--person",
        nargs=2,
        type=float,
        action="append",
        default=[],
        metavar=("X_M", "Y_M"),
        help="add a standing person (repeatable)",
    )
    p.add_argument(
        "--rock",
        nargs=4,
        type=float,
        action="append",
        default=[],
        metavar=("X_M", "Y_M", "RADIUS_M", "HEIGHT_M"),
        help="add a rock (repeatable)",
    )
    p.add_argument(
        "--tree",
        nargs=2,
        type=float,
        action="append",
        default=[],
        metavar=("X_M", "Y_M"),
        help="add a tree trunk, radius 0.15 m (repeatable)",
    )
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(run=run)


def _usage(message: str) -> int:
    print(f"fuzzyterrain: error: simulate: {message}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Run ``fuzzyterrain simulate`` from parsed arguments; returns the exit code."""
    return simulate_command(
        scene=args.scene,
        out=args.out,
        list_only=args.list,
        seed=args.seed,
        dpsi_deg=args.dpsi_deg,
        psi_min_deg=args.psi_min_deg,
        psi_max_deg=args.psi_max_deg,
        noise=not args.no_noise,
        flat=args.flat,
        persons=[(x, y) for x, y in args.person],
        rocks=[(x, y, r, h) for x, y, r, h in args.rock],
        trees=[(x, y) for x, y in args.tree],
        force=args.force,
        quiet=args.quiet,
    )


def simulate_command(
    *,
    scene: str | None,
    out: Path | None,
    list_only: bool = False,
    seed: int = 0,
    dpsi_deg: float = DEFAULT_DPSI_DEG,
    psi_min_deg: float = -90.0,
    psi_max_deg: float = 45.0,
    noise: bool = True,
    flat: bool = False,
    persons: Sequence[tuple[float, float]] = (),
    rocks: Sequence[tuple[float, float, float, float]] = (),
    trees: Sequence[tuple[float, float]] = (),
    force: bool = False,
    quiet: bool = False,
) -> int:
    """``fuzzyterrain simulate``: write the scan ``out`` and its ground truth; returns the exit
    code (2 for a usage error). ``list_only`` prints the scenes instead; ``persons`` are
    ``(x_m, y_m)``, ``rocks`` ``(x_m, y_m, radius_m, height_m)``, ``trees`` ``(x_m, y_m)``."""
    from fuzzyterrain import simulate as sim

    if list_only:
        unused = [name for name, value in (("SCENE", scene), ("--out", out)) if value is not None]
        if unused:  # was: ignored silently
            return _usage(
                f"--list prints the scenes and writes nothing; drop {' and '.join(unused)}"
            )
        for name in sim.list_scenes():
            print(f"{name:12s} {sim.get_scene(name).description}")
        return 0
    if scene is None:
        return _usage("a SCENE is required (or --list)")
    if out is None:
        return _usage("--out SCAN.npz is required")
    if out.suffix.lower() != ".npz":
        return _usage(f"--out must end in '.npz', got {str(out)!r}")
    if out.name.lower().endswith(".truth.npz"):  # was: another scan's truth replaced by a scan
        return _usage(
            f"--out must not end in '.truth.npz' (the ground truth of SCAN.npz is written to "
            f"SCAN.truth.npz), got {str(out)!r}"
        )
    if psi_min_deg > psi_max_deg:
        return _usage(f"--psi-min-deg {psi_min_deg:g} exceeds --psi-max-deg {psi_max_deg:g}")
    extra: list[sim.Obstacle] = []
    try:  # in the option's terms: "--person nan 1: X_M must be …", not "Person.x_m must be …"
        for flag, kind, given in (
            ("--person", sim.Person, persons),
            ("--rock", sim.Rock, rocks),
            ("--tree", sim.TreeTrunk, trees),
        ):
            for values in given:
                where = f"{flag} {' '.join(f'{v:g}' for v in values)}"
                names = ("x_m", "y_m", "radius_m", "height_m")[: len(values)]
                extra.append(kind(**dict(zip(names, values, strict=True))))
    except (TypeError, ValueError) as exc:
        text = str(exc).replace(kind.__name__ + ".", "")  # "x_m must be ...": as the metavar
        field_name = text.split(" ", 1)[0]
        if field_name in names:
            text = field_name.upper() + text[len(field_name) :]
        return _usage(f"{where}: {text}")
    from fuzzyterrain.cli.safety import check_output_files  # after the usage errors above

    check_output_files((out, sim.truth_path_for(out)), (), force=force)
    quiet_scanner = {"noise_sigma_near_m": 0.0, "noise_sigma_far_m": 0.0} if not noise else {}
    config = sim.SimulationConfig(
        scene=scene,
        obstacles=tuple(extra),
        terrain=sim.TerrainConfig.flat() if flat else sim.TerrainConfig(),
        scanner=sim.ScannerConfig(
            dpsi_deg=dpsi_deg,
            psi_min_deg=psi_min_deg,
            psi_max_deg=psi_max_deg,
            **quiet_scanner,
        ),
        seed=seed,
    )
    t0 = time.perf_counter()
    scan, truth = sim.simulate_scan(config)
    elapsed = time.perf_counter() - t0
    scan_path, truth_path = sim.write_simulation(out, scan, truth, overwrite=force)
    if not quiet:
        n_psi, n_phi = scan.shape
        info = truth.info
        print(
            f"wrote {scan_path} ({n_psi} x {n_phi} beams, {scan.n_returns} returns, scene "
            f"{info.scene}, seed {info.seed}, scanner time {info.scan_time_s:.2f} s, "
            f"simulated in {elapsed:.2f} s) and {truth_path}"
        )
    return 0
