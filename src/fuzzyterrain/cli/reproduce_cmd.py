"""``fuzzyterrain reproduce``: the paper's Tables 1 and 2 and Figs. 4–7, beside its numbers.

numpy and the library are imported inside :func:`reproduce_command` only, so
``fuzzyterrain --help`` stays fast. :func:`run` adapts the parsed arguments to it.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fuzzyterrain._limits import DEFAULT_DPSI_DEG, SEED_MAX
from fuzzyterrain.cli.options import (
    add_filter_arguments,
    add_pose_arguments,
    folder_path,
    input_path,
)
from fuzzyterrain.cli.simulate_cmd import SCENE_NAMES, dpsi_deg_type, seed_type

if TYPE_CHECKING:
    from fuzzyterrain.scan.pose import Frame

__all__ = ["DEFAULT_SCENES", "add_parser", "reproduce_command", "run"]

DEFAULT_SCENES = ("none", "far", "close-side", "close-front")
"""The paper's four scenes, in the order of its Table 2."""

_DEFAULT_SEED = 0
MAX_SEEDS = 1000
"""Largest ``--seeds``."""


def _seeds_type(text: str) -> int:
    """An argparse ``type``: the number of seeds, an integer in ``[1, MAX_SEEDS]``."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if not 1 <= value <= MAX_SEEDS:
        msg = f"expected an integer in [1, {MAX_SEEDS}], got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return value


def _scene_list(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    bad = [n for n in names if n not in SCENE_NAMES]
    if not names or bad:
        msg = f"expected a comma-separated list of {', '.join(SCENE_NAMES)}, got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    if len(set(names)) != len(names):
        msg = f"scenes must not repeat, got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return names


def add_parser(subparsers: Any) -> None:
    """Register the ``reproduce`` subcommand on ``subparsers``."""
    p = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's Tables 1 and 2 and Figs. 4-7",
        description=(
            "Run the paper's experiments (Table 1: p x rule structure; Table 2: [23] and QSlim) "
            "on the four simulated scenes or on the given scans, and write the tables with the "
            "paper's numbers beside ours, the findings and the figures to DIR. A SCAN is a "
            "range-image .npz (a NAME.truth.npz beside it is used), a point cloud (.pcd .ply "
            ".las .laz .e57 .xyz .txt .csv .asc .npy) or a ROS bag."
        ),
    )
    p.add_argument(
        "scans",
        nargs="*",
        type=input_path,
        metavar="SCAN",
        help="range images, point clouds or ROS bags; default: the simulated scenes",
    )
    p.add_argument(
        "--out", "-o", type=folder_path, required=True, metavar="DIR", help="output folder"
    )
    p.add_argument(
        "--seed", type=seed_type, help=f"(first) simulation seed (default {_DEFAULT_SEED})"
    )
    p.add_argument(
        "--seeds",
        type=_seeds_type,
        metavar="N",
        help="run every experiment on N simulated terrains, seeds SEED .. SEED+N-1; the tables "
        "give mean ± sd (default 1)",
    )
    p.add_argument(
        "--dpsi-deg",
        type=dpsi_deg_type,
        help=f"pitch step of the simulated scans in degrees (default {DEFAULT_DPSI_DEG})",
    )
    p.add_argument(
        "--scenes",
        type=_scene_list,
        default=None,
        metavar="LIST",
        help=f"simulated scenes, comma-separated (default {','.join(DEFAULT_SCENES)})",
    )
    q = p.add_mutually_exclusive_group()
    q.add_argument(
        "--qslim",
        dest="qslim",
        action="store_true",
        default=None,
        help="require the QSlim baseline (error if pymeshlab is missing)",
    )
    q.add_argument("--no-qslim", dest="qslim", action="store_false", help="skip QSlim")
    add_pose_arguments(p.add_argument_group("point clouds and bags"))
    add_filter_arguments(p.add_argument_group("filters (SCAN files)"))
    p.add_argument("--no-figures", action="store_true", help="do not write the figures")
    p.add_argument(
        "--pareto",
        action="store_true",
        help="also compare the automatic rule structures (RMSE against parameters, 20-1000) with "
        "15x8, 7x4, [23] and QSlim: pareto.md, pareto.json, pareto.png (about 20 s per scene)",
    )
    p.add_argument("--force", action="store_true", help="replace an existing output folder")
    p.set_defaults(run=run)


def _single_blas_thread() -> None:
    """Pin BLAS to one thread if numpy is not loaded yet (threadpoolctl covers the rest)."""
    if "numpy" not in sys.modules:
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")


def run(args: argparse.Namespace) -> int:
    """Run ``fuzzyterrain reproduce`` from parsed arguments; returns the exit code."""
    return reproduce_command(
        scans=args.scans,
        out=args.out,
        seed=args.seed,
        seeds=args.seeds,
        dpsi_deg=args.dpsi_deg,
        scenes=args.scenes,
        qslim=args.qslim,
        transform=args.transform,
        frame=args.frame,
        min_range_m=args.min_range,
        max_height_m=args.max_height,
        figures=not args.no_figures,
        pareto=args.pareto,
        force=args.force,
        quiet=args.quiet,
    )


def _usage_error(
    scans: Sequence[Path],
    scenes: Sequence[str] | None,
    simulation: dict[str, object],
    pose: dict[str, object],
    filters: dict[str, object],
) -> str | None:
    """What is wrong with the combination of arguments (known before any read), or ``None``;
    ``simulation``, ``pose`` and ``filters`` map flags to values (``None``: not given)."""
    given = {
        kind: [f for f, v in flags.items() if v is not None]
        for kind, flags in (("simulation", simulation), ("pose", pose), ("filters", filters))
    }
    if scans and scenes is not None:
        return "give SCAN files or --scenes, not both"
    if scans:
        if given["simulation"]:
            return (
                f"{', '.join(given['simulation'])} "
                + ("applies" if len(given["simulation"]) == 1 else "apply")
                + " to the simulated scenes, not to SCAN files"
            )
        by_name: dict[str, list[str]] = {}
        for p in scans:  # each scene is named after its file's stem (the tables' rows)
            by_name.setdefault(p.stem or p.name, []).append(str(p))
        same = next((files for files in by_name.values() if len(files) > 1), None)
        if same is not None:
            return (
                f"the SCAN files {', '.join(same)} would be scenes of one name, "
                f"{Path(same[0]).stem or same[0]!r} (the file name without its suffix); "
                "rename one"
            )
        images = [str(p) for p in scans if p.suffix.lower() == ".npz" and not p.is_dir()]
        if given["pose"] and images:
            return (
                f"{', '.join(given['pose'])} apply to point clouds and bags, not range images "
                f"({', '.join(images)})"
            )
        return None
    readers = given["pose"] + given["filters"]
    if readers:
        return f"{', '.join(readers)} apply to SCAN files, not to the simulated scenes"
    return None


def reproduce_command(
    *,
    scans: Sequence[Path] = (),
    out: Path,
    seed: int | None = None,
    seeds: int | None = None,
    dpsi_deg: float | None = None,
    scenes: Sequence[str] | None = None,
    qslim: bool | None = None,
    transform: Path | None = None,
    frame: Frame | None = None,
    min_range_m: float | None = None,
    max_height_m: float | None = None,
    figures: bool = True,
    pareto: bool = False,
    force: bool = False,
    quiet: bool = False,
) -> int:
    """``fuzzyterrain reproduce``: the paper's experiments on the simulated ``scenes`` (default
    all four; ``dpsi_deg``; ``seeds`` terrains, default 1, from ``seed`` on) or on the ``scans``
    (read with ``transform``, ``frame``, ``min_range_m``, ``max_height_m``), reported into the
    folder ``out``; returns the exit code (2 for a usage error)."""
    problem = _usage_error(
        scans,
        scenes,
        {"--seed": seed, "--seeds": seeds, "--dpsi-deg": dpsi_deg},
        {"--transform": transform, "--frame": frame},
        {"--min-range": min_range_m, "--max-height": max_height_m},
    )
    first_seed = _DEFAULT_SEED if seed is None else seed
    n_seeds = 1 if seeds is None else seeds
    if problem is None and first_seed + n_seeds - 1 > SEED_MAX:
        problem = f"--seed {first_seed} with --seeds {n_seeds} goes past the largest seed 2**63 - 1"
    if problem is not None:
        print(f"fuzzyterrain: error: {problem}", file=sys.stderr)
        return 2
    _single_blas_thread()
    from fuzzyterrain.cli.safety import check_output_folder
    from fuzzyterrain.evaluation.report import REPORT_LAYOUT

    check_output_folder(out, [*scans, transform], force=force, layout=REPORT_LAYOUT)
    t0 = time.perf_counter()
    from fuzzyterrain.cli.progress import progress_bar
    from fuzzyterrain.evaluation.experiments import ExperimentConfig, run_experiments
    from fuzzyterrain.evaluation.report import summary_text, write_report
    from fuzzyterrain.evaluation.scenes import SceneInput, SimulatedScene, load_scan_scene
    from fuzzyterrain.export.outdir import staged_output_dir
    from fuzzyterrain.scan.cloud import PointCloud

    inputs: list[SceneInput | SimulatedScene]
    if scans:
        readers: dict[str, Any] = {
            "transform": transform,
            "frame": frame,
            "min_range_m": min_range_m,
            "max_height_m": max_height_m,
        }
        # every file is read before any output is written, so a bad one fails early
        loaded = [load_scan_scene(path, **readers) for path in scans]
        inputs = list(loaded)
        # the convention each cloud was read in (with no --frame: rep103 for bags, else paper)
        conventions = {
            str(path): scene.scan.pose.convention
            for path, scene in zip(scans, loaded, strict=True)
            if isinstance(scene.scan, PointCloud) and scene.scan.pose is not None
        }
    else:
        names = DEFAULT_SCENES if scenes is None else scenes
        seed_list = list(range(first_seed, first_seed + n_seeds))
        dpsi_deg = DEFAULT_DPSI_DEG if dpsi_deg is None else dpsi_deg
        inputs = [
            SimulatedScene(scene=n, seed=sd, dpsi_deg=dpsi_deg) for sd in seed_list for n in names
        ]
    config = ExperimentConfig(qslim=qslim)
    extra: dict[str, Any] = {"scans": [str(p) for p in scans]}
    if scans:
        extra["readers"] = {
            k: None if v is None else str(v) if k == "transform" else v for k, v in readers.items()
        }
        extra["conventions"] = conventions
    else:
        extra.update(scenes=list(names), seed=first_seed, seeds=seed_list, dpsi_deg=dpsi_deg)
    with staged_output_dir(out, layout=REPORT_LAYOUT, force=force) as stage:
        with progress_bar(not quiet) as progress:
            results = run_experiments(inputs, config, progress=progress)
        written, findings = write_report(stage, results, figures=figures, extra=extra)
        if pareto:
            from fuzzyterrain.evaluation.pareto import pareto_report

            written = sorted([*written, *pareto_report(stage, inputs, config, results)])
    if not quiet:
        print(summary_text(results, findings))
        print(f"wrote {out}/: {', '.join(written)} ({time.perf_counter() - t0:.1f} s in all)")
    return 0
