"""``fuzzyterrain reproduce``: the paper's Tables 1 and 2 and Figs. 4–7, beside its numbers.

numpy and the library are imported inside :func:`run` only, so ``fuzzyterrain --help`` stays fast.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

from fuzzyterrain._limits import DEFAULT_DPSI_DEG
from fuzzyterrain.cli.options import add_filter_arguments, add_pose_arguments
from fuzzyterrain.cli.simulate_cmd import SCENE_NAMES, dpsi_deg_type, seed_type

__all__ = ["DEFAULT_SCENES", "add_parser", "run"]

DEFAULT_SCENES = ("none", "far", "close-side", "close-front")
"""The paper's four scenes, in the order of its Table 2."""

_DEFAULT_SEED = 0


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
        type=Path,
        metavar="SCAN",
        help="range images, point clouds or ROS bags; default: the simulated scenes",
    )
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    p.add_argument("--seed", type=seed_type, help=f"simulation seed (default {_DEFAULT_SEED})")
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
    p.add_argument("--force", action="store_true", help="replace an existing output folder")
    p.set_defaults(run=run)


def _single_blas_thread() -> None:
    """Pin BLAS to one thread if numpy is not loaded yet (threadpoolctl covers the rest)."""
    if "numpy" not in sys.modules:
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")


_SIMULATION_FLAGS = (("--seed", "seed"), ("--dpsi-deg", "dpsi_deg"))
_POSE_FLAGS = (("--transform", "transform"), ("--frame", "frame"))
_READER_FLAGS = (*_POSE_FLAGS, ("--min-range", "min_range"), ("--max-height", "max_height"))


def _usage_error(args: argparse.Namespace) -> str | None:
    """What is wrong with the combination of arguments (known before any read), or ``None``."""
    if args.scans and args.scenes is not None:
        return "give SCAN files or --scenes, not both"
    if args.scans:
        given = [f for f, name in _SIMULATION_FLAGS if getattr(args, name) is not None]
        if given:
            return f"{', '.join(given)} apply to the simulated scenes, not to SCAN files"
        pose = [f for f, name in _POSE_FLAGS if getattr(args, name) is not None]
        images = [str(p) for p in args.scans if p.suffix.lower() == ".npz" and not p.is_dir()]
        if pose and images:
            return (
                f"{', '.join(pose)} apply to point clouds and bags, not range images "
                f"({', '.join(images)})"
            )
    else:
        given = [flag for flag, name in _READER_FLAGS if getattr(args, name) is not None]
        if given:
            return f"{', '.join(given)} apply to SCAN files, not to the simulated scenes"
    return None


def run(args: argparse.Namespace) -> int:
    """Run ``fuzzyterrain reproduce``; returns the exit code (2 for a usage error)."""
    problem = _usage_error(args)
    if problem is not None:
        print(f"fuzzyterrain: error: {problem}", file=sys.stderr)
        return 2
    _single_blas_thread()
    from fuzzyterrain.cli.safety import check_output_args
    from fuzzyterrain.evaluation.report import REPORT_LAYOUT

    check_output_args(args, REPORT_LAYOUT)
    t0 = time.perf_counter()
    from fuzzyterrain.cli.progress import progress_bar
    from fuzzyterrain.evaluation.experiments import ExperimentConfig, run_experiments
    from fuzzyterrain.evaluation.report import summary_text, write_report
    from fuzzyterrain.evaluation.scenes import SceneInput, SimulatedScene, load_scan_scene
    from fuzzyterrain.export.outdir import staged_output_dir

    scenes: list[SceneInput | SimulatedScene]
    if args.scans:
        readers: dict[str, Any] = {
            "transform": args.transform,
            "frame": args.frame or "paper",
            "min_range_m": args.min_range,
            "max_height_m": args.max_height,
        }
        # every file is read before any output is written, so a bad one fails early
        scenes = [load_scan_scene(path, **readers) for path in args.scans]
    else:
        names = DEFAULT_SCENES if args.scenes is None else args.scenes
        seed = _DEFAULT_SEED if args.seed is None else args.seed
        dpsi_deg = DEFAULT_DPSI_DEG if args.dpsi_deg is None else args.dpsi_deg
        scenes = [SimulatedScene(scene=n, seed=seed, dpsi_deg=dpsi_deg) for n in names]
    config = ExperimentConfig(qslim=args.qslim)
    extra: dict[str, Any] = {"scans": [str(p) for p in args.scans]}
    if args.scans:
        extra["readers"] = {
            k: None if v is None else str(v) if k == "transform" else v for k, v in readers.items()
        }
    else:
        extra.update(scenes=[sc.name for sc in scenes], seed=seed, dpsi_deg=dpsi_deg)
    with staged_output_dir(args.out, layout=REPORT_LAYOUT, force=args.force) as stage:
        with progress_bar(not args.quiet) as progress:
            results = run_experiments(scenes, config, progress=progress)
        written, findings = write_report(stage, results, figures=not args.no_figures, extra=extra)
    if not args.quiet:
        print(summary_text(results, findings))
        print(f"wrote {args.out}/: {', '.join(written)} ({time.perf_counter() - t0:.1f} s in all)")
    return 0
