"""``sb3_plume plot``: figures from the command line.

    sb3_plume plot trajectories --method moth --zeta 5 --seed 0 --out traj.png
    sb3_plume plot curves --run "RecurrentTD3=runs/rtd3_seed0,runs/rtd3_seed1" --run TD3=runs/td3 --out fig5.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sb3_plume.cli.evaluate import add_protocol_arguments, protocol_from_args


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("plot", help="draw figures", description=__doc__.splitlines()[0])
    kinds = parser.add_subparsers(dest="figure", required=True, metavar="FIGURE")
    traj = kinds.add_parser("trajectories", help="robot paths over the plume (paper Figs. 6-7)")
    add_protocol_arguments(traj)
    traj.add_argument("--episodes", type=int, default=1, help="trials, one panel each (default 1)")
    traj.add_argument("--out", type=Path, required=True, metavar="FILE.png", help="output PNG")
    traj.set_defaults(func=run_trajectories)
    curves = kinds.add_parser("curves", help="training success over the curriculum (paper Fig. 5)")
    curves.add_argument("--run", action="append", required=True, metavar="LABEL=RUN[,RUN...]",
                        help="a label and its runs (seeds): run folders or training-curve files "
                             "(results/training_curves/NAME.json); repeatable")
    curves.add_argument("--window", type=int, default=100, help="rolling window in episodes (default 100)")
    curves.add_argument("--out", type=Path, required=True, metavar="FILE.png", help="output PNG")
    curves.set_defaults(func=run_curves)


def run_curves(args: argparse.Namespace) -> int:
    from sb3_plume.experiments.plotting import plot_training_curves

    groups = {}
    for item in args.run:
        label, sep, folders = item.partition("=")
        if not sep or not folders:
            raise ValueError(f"--run {item!r} must be LABEL=RUN[,RUN...]")
        groups[label] = folders.split(",")
    if args.window < 1:
        raise ValueError(f"--window={args.window} must be at least 1")
    plot_training_curves(groups, args.out, args.window)
    print(f"wrote {args.out}")
    return 0


def run_trajectories(args: argparse.Namespace) -> int:
    from sb3_plume.experiments.plotting import plot_trajectories

    if not args.out.parent.exists():
        raise FileNotFoundError(f"directory {str(args.out.parent)!r} for --out does not exist")
    spec, config = protocol_from_args(args, episodes=args.episodes, workers=1, progress=False)
    for record in plot_trajectories(spec, config, args.out):
        print(f"trial {record.index} (seed {record.seed}): {record.outcome} at {record.end_time:.0f} s")
    print(f"wrote {args.out}")
    return 0
