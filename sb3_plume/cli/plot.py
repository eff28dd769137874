"""``sb3_plume plot``: figures from the command line.

    sb3_plume plot trajectories --method moth --zeta 5 --seed 0 --out traj.png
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


def run_trajectories(args: argparse.Namespace) -> int:
    from sb3_plume.experiments.plotting import plot_trajectories

    if not args.out.parent.exists():
        raise FileNotFoundError(f"directory {str(args.out.parent)!r} for --out does not exist")
    spec, config = protocol_from_args(args, episodes=args.episodes, workers=1, progress=False)
    for record in plot_trajectories(spec, config, args.out):
        print(f"trial {record.index} (seed {record.seed}): {record.outcome} at {record.end_time:.0f} s")
    print(f"wrote {args.out}")
    return 0
