"""``sb3_plume validate``: choose among trained agents on the validation protocol (random starts and sources).

    sb3_plume validate runs/seed0/stage4/model.zip runs/seed1/stage4/model.zip [--method rtd3] [--zetas 2 5]
        [--wind-angles 0 20 -20] [--episodes 600] [--seed 20000] [--first-trial 0] [--downwind-starts]
        [--out validation.md]

The protocol is :mod:`sb3_plume.experiments.validation`: agents are chosen here, and only then evaluated on the
Table protocol (``sb3_plume tables``), which reports them. Writes the Markdown table and a JSON beside it
(``--out``: in the current folder unless told otherwise; missing parent folders are created).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path


def add_parser(subparsers) -> None:
    from sb3_plume.experiments.policies import METHODS
    from sb3_plume.experiments.validation import VALIDATION_SEED

    parser = subparsers.add_parser("validate", help="choose among agents on the validation protocol",
                                   description=__doc__.splitlines()[0],
                                   formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("models", nargs="+", help="saved models (.zip), export folders or pretrained:NAME; for a "
                        "hand-coded --method, JSON objects of its arguments")
    parser.add_argument("--method", default="rtd3", choices=METHODS)
    parser.add_argument("--zetas", nargs="+", type=float, default=[2.0, 5.0])
    parser.add_argument("--wind-angles", nargs="+", type=float, default=[0.0],
                        help="turns of the mean wind, degrees counter-clockwise (one cell each per zeta)")
    parser.add_argument("--episodes", type=int, default=100, help="trials per cell")
    parser.add_argument("--seed", type=int, default=VALIDATION_SEED, help="first trial seed")
    parser.add_argument("--first-trial", type=int, default=0,
                        help="run trials FIRST_TRIAL.. of every cell: the rest of a shorter run, to be joined to it "
                        "with research/scripts/join_validations.py")
    parser.add_argument("--source", nargs=2, type=float, default=None, metavar=("X", "Y"),
                        help="a fixed source (m) instead of a random one per trial (random starts stay)")
    parser.add_argument("--downwind-starts", action="store_true",
                        help="draw every start downwind of its source, within 45 deg of the mean wind (the Table "
                             "start's kind of place, drawn at random)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    parser.add_argument("--out", type=Path, default=Path("validation.md"),
                        help="Markdown output (its folder is created if missing); the JSON goes beside it")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from sb3_plume.experiments.validation import (
        ValidationProtocol,
        format_cells,
        policy_spec,
        selection_score,
        validate_model,
        validation_markdown,
    )

    if args.episodes < 1:
        raise ValueError(f"--episodes {args.episodes}: must be a number of trials >= 1")
    if args.first_trial < 0:
        raise ValueError(f"--first-trial {args.first_trial}: must be a trial number >= 0")
    protocol = ValidationProtocol(tuple(args.zetas), tuple(args.wind_angles), args.episodes, args.seed,
                                  None if args.source is None else tuple(args.source), args.first_trial,
                                  args.downwind_starts)
    for model in args.models:  # every model checked before hours of trials
        policy_spec(args.method, model)
    entries = []
    for model in args.models:
        cells = validate_model(args.method, model, protocol, args.workers)
        entries.append({"model": model, "cells": cells})
        print(f"| `{model}` | {format_cells(cells)} |", flush=True)
    chosen = min(entries, key=lambda e: selection_score(e["cells"]))["model"]
    command = "sb3_plume " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(validation_markdown(entries, protocol, f"Command: `{command}`", chosen))
    args.out.with_suffix(".json").write_text(json.dumps({"command": command, "protocol": protocol.record(),
                                                         "models": entries, "chosen": chosen},
                                                        indent=1))
    print(f"chosen: {chosen}")
    return 0
