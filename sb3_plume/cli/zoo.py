"""``sb3_plume zoo train|enjoy ...``: rl-zoo3's own commands with ``rtd3`` and ``rdpg`` added (see sb3_plume.zoo)."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "zoo", help="train/enjoy through rl-zoo3 (rtd3 and rdpg added to its algorithms)", add_help=False,
        description="Pass the arguments to rl-zoo3's train or enjoy; --env, --gym-packages and --conf-file default "
                    "to this package's env and zoo_configs/<algo>.yml.")
    parser.add_argument("zoo_args", nargs=argparse.REMAINDER, help="train|enjoy followed by rl-zoo3 arguments")
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    from sb3_plume.zoo import main

    return main(args.zoo_args)
