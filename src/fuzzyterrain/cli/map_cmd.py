"""``fuzzyterrain map``: build a fuzzy elevation map from a scan (or the built-in demo scene)."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any

__all__ = ["add_parser", "run"]

log = logging.getLogger(__name__)


def _p_value(text: str) -> float | None:
    if text.lower() in {"none", "all"}:
        return None
    try:
        value = float(text)
    except ValueError:
        msg = f"expected a number in (0, 1] or 'none', got {text!r}"
        raise argparse.ArgumentTypeError(msg) from None
    if not 0 < value <= 1:
        msg = f"expected a number in (0, 1] or 'none', got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return value


def add_parser(sub: Any) -> None:
    """Register the ``map`` subcommand."""
    p = sub.add_parser(
        "map",
        help="build a fuzzy elevation map from one scan",
        description=(
            "Build a fuzzy elevation map z = H(x, y) with reliability mask v = V(x, y) from one "
            "scan. With no SCAN, maps the simulated close-front scene (full resolution)."
        ),
    )
    p.add_argument(
        "scan",
        nargs="?",
        type=Path,
        metavar="SCAN",
        help="range-image .npz or point-cloud file (default: simulated demo scene)",
    )
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    p.add_argument("--k", type=int, default=7, help="MFs per side: (2k+1)x(k+1) rules (default 7)")
    p.add_argument("--r", type=float, default=1.3, help="expansion ratio > 1 (default 1.3)")
    p.add_argument(
        "--u-max",
        type=float,
        default=10.0,
        metavar="M",
        help="universe half-width/depth in metres (default 10)",
    )
    p.add_argument(
        "--p",
        type=_p_value,
        default=0.5,
        help="spherical sub-sampling factor in (0, 1], or 'none' for all points (default 0.5)",
    )
    p.add_argument(
        "--cell",
        type=float,
        default=0.1,
        metavar="M",
        help="reliability occupancy cell in metres (default 0.1)",
    )
    p.add_argument("--v-min", type=float, default=0.1, help="reliability threshold (default 0.1)")
    p.add_argument(
        "--smoothing",
        type=float,
        default=0.0,
        help="Laplacian smoothness weight on the consequents (default 0)",
    )
    p.add_argument(
        "--train",
        choices=("lse", "hybrid"),
        default="lse",
        help="consequents by exact least squares with the fixed peaks of eq. 3 (default), or "
        "ANFIS hybrid learning that also moves the peaks",
    )
    p.add_argument("--epochs", type=int, default=10, help="epochs of --train hybrid (default 10)")
    p.add_argument(
        "--grid-step",
        type=float,
        default=0.1,
        metavar="M",
        help="step of grid.npz and the figure, metres (default 0.1)",
    )
    p.add_argument(
        "--min-range",
        type=float,
        default=None,
        metavar="M",
        help="drop returns closer than this (default: 0.1 m for range images)",
    )
    p.add_argument(
        "--max-range",
        type=float,
        default=None,
        metavar="M",
        help="drop returns farther than this (default: 30 m for range images)",
    )
    p.add_argument("--no-plot", action="store_true", help="do not write map.png")
    p.add_argument("--force", action="store_true", help="replace an existing output folder")
    p.set_defaults(run=run)


def _load_source(args: argparse.Namespace) -> Any:
    from fuzzyterrain.scan import DEFAULT_MAX_RANGE_M, DEFAULT_MIN_RANGE_M, read_scan

    if args.scan is None:
        from fuzzyterrain.simulate import default_demo_scan

        log.info("no SCAN given: simulating the close-front scene (full resolution)")
        return default_demo_scan()
    if args.scan.suffix.lower() == ".npz":
        return read_scan(
            args.scan,
            min_range_m=DEFAULT_MIN_RANGE_M if args.min_range is None else args.min_range,
            max_range_m=DEFAULT_MAX_RANGE_M if args.max_range is None else args.max_range,
        )
    from fuzzyterrain.scan.readers import read_point_cloud

    return read_point_cloud(args.scan, min_range_m=args.min_range)


def run(args: argparse.Namespace) -> int:
    """Execute ``fuzzyterrain map``; returns the exit code."""
    from fuzzyterrain.export.grid import sample_grid, write_grid
    from fuzzyterrain.export.map_json import save_map, write_json_atomic
    from fuzzyterrain.export.outdir import staged_output_dir
    from fuzzyterrain.export.plot import plot_available, plot_map
    from fuzzyterrain.pipeline import MapConfig, build_map

    config = MapConfig(
        k=args.k,
        r=args.r,
        u_max_m=args.u_max,
        p=args.p,
        cell_m=args.cell,
        v_min=args.v_min,
        smoothing=args.smoothing,
        train=args.train,
        epochs=args.epochs,
    )
    source = _load_source(args)
    result = build_map(source, config)
    grid = sample_grid(result.map, step_m=args.grid_step)
    summary = result.summary()
    summary["source"] = str(getattr(source, "source", args.scan))
    with staged_output_dir(args.out, force=args.force) as stage:
        save_map(stage / "map.json", result.map)
        write_json_atomic(stage / "summary.json", summary)
        write_grid(stage / "grid.npz", grid)
        if not args.no_plot and plot_available():
            plot_map(stage / "map.png", grid, title=summary["source"])
        written = sorted(f.name for f in stage.iterdir())
    if not args.quiet:
        s = summary
        print(
            f"fuzzy elevation map {s['rule_grid']} rules ({s['parameters']} parameters) "
            f"from {s['training_points']} training points\n"
            f"RMSE {s['rmse_m'] * 100:.2f} cm over {s['raw_points_in_universe']} raw points in "
            f"the universe; reliable area RMSE "
            + (
                f"{s['reliable_rmse_m'] * 100:.2f} cm"
                if s["reliable_rmse_m"] is not None
                else "n/a"
            )
            + f"\ntimes: sub-sampling {s['subsample_time_s'] * 1e3:.1f} ms, training "
            f"{s['train_time_s'] * 1e3:.1f} ms, mask {s['mask_time_s'] * 1e3:.1f} ms\n"
            f"wrote {args.out}/: {', '.join(written)}"
        )
    return 0
