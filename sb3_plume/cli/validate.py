"""``sb3_plume validate``: choose among trained agents on the validation protocol (random starts and sources).

    sb3_plume validate runs/seed0/stage4/model.zip runs/seed1/stage4/model.zip [--method rtd3] [--zetas 2 5]
        [--wind-angles 0 20 -20] [--episodes 600] [--seed 20000] [--first-trial 0] [--downwind-starts]
        [--out validation.md]

    sb3_plume validate --compass pretrained:rtd3_plume '{}' --method rtd3 --method surge-cast [--zetas 2 5 6]
        [--wind-angles 0 45 ... 315] [--episodes 100] [--out compass.md]

The protocol is :mod:`sb3_plume.experiments.validation`: agents are chosen here, and only then evaluated on the
Table protocol (``sb3_plume tables``), which reports them. Writes the Markdown table and a JSON beside it
(``--out``: in the current folder unless told otherwise; missing parent folders are created). ``--compass`` runs the
compass protocol instead (:mod:`sb3_plume.experiments.compass`): the mean wind from eight directions, the same trials
for every method, the first method compared with each other one, and a plot of success against direction beside the
table (.md, .json, .png).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path


def add_parser(subparsers) -> None:
    from sb3_plume.experiments.compass import COMPASS_SEED
    from sb3_plume.experiments.policies import METHODS
    from sb3_plume.experiments.validation import VALIDATION_SEED

    parser = subparsers.add_parser("validate", help="choose among agents on the validation protocol",
                                   description=__doc__.splitlines()[0],
                                   formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("models", nargs="+", help="saved models (.zip), export folders or pretrained:NAME; for a "
                        "hand-coded --method, JSON objects of its arguments")
    # Defaults that depend on --compass are suppressed, so that the help states them once, in words.
    parser.add_argument("--method", action="append", choices=METHODS, default=argparse.SUPPRESS,
                        help="the method of every model (default: rtd3), or, given once per model in their order, "
                             "each model's (with --compass: methods side by side); rtd3, rtd3-residual and dagger "
                             "load any RecurrentTD3 model alike, the name says how it was trained")
    parser.add_argument("--compass", action="store_true",
                        help="the compass protocol: zetas 2 5 6, the wind from 0 45 ... 315 deg, trial seeds per cell "
                             f"from {COMPASS_SEED}, the first model compared with each other one, and a plot")
    parser.add_argument("--zetas", nargs="+", type=float, default=argparse.SUPPRESS,
                        help="turbulences, one cell each per wind angle (default: 2 5; with --compass 2 5 6)")
    parser.add_argument("--wind-angles", nargs="+", type=float, default=argparse.SUPPRESS,
                        help="turns of the mean wind, degrees counter-clockwise (one cell each per zeta; default: 0; "
                             "with --compass 0 45 ... 315)")
    parser.add_argument("--episodes", type=int, default=100, help="trials per cell")
    parser.add_argument("--seed", type=int, default=argparse.SUPPRESS,
                        help=f"first trial seed (default: {VALIDATION_SEED}; with --compass {COMPASS_SEED})")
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
    for name in ("method", "zetas", "wind_angles", "seed"):  # suppressed defaults: absent unless given
        setattr(args, name, getattr(args, name, None))
    from sb3_plume.experiments.validation import (
        VALIDATION_SEED,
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
    given = args.method or ["rtd3"]
    if len(given) not in (1, len(args.models)):
        raise ValueError(f"--method given {len(given)} times for {len(args.models)} models: give one method for all "
                         "of them or one per model")
    methods = given * len(args.models) if len(given) == 1 else given
    for method, model in zip(methods, args.models, strict=True):  # every model checked before hours of trials
        policy_spec(method, model)
    if args.compass:
        return run_compass(args, methods)
    if len(set(methods)) > 1:
        raise ValueError(f"--method {' '.join(methods)}: one method per model needs --compass")
    method = methods[0]
    protocol = ValidationProtocol(tuple(args.zetas or (2.0, 5.0)), tuple(args.wind_angles or (0.0,)), args.episodes,
                                  VALIDATION_SEED if args.seed is None else args.seed,
                                  None if args.source is None else tuple(args.source), args.first_trial,
                                  args.downwind_starts)
    entries = []
    for model in args.models:
        cells = validate_model(method, model, protocol, args.workers)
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


def run_compass(args: argparse.Namespace, methods: list[str]) -> int:
    """The compass protocol (``--compass``): writes the report, its JSON and the per-direction plot."""
    from sb3_plume.experiments.compass import (
        CompassProtocol,
        compass_markdown,
        paired_comparisons,
        plot_compass,
    )
    from sb3_plume.experiments.provenance import cpu_name
    from sb3_plume.experiments.validation import format_cells, validate_model

    if args.source is not None or args.downwind_starts or args.first_trial:
        raise ValueError("--compass draws a random start and source per trial from trial 0: it takes no --source, "
                         "--downwind-starts or --first-trial")
    overrides = {key: value for key, value in (("zetas", args.zetas), ("wind_angles", args.wind_angles))
                 if value is not None}
    protocol = CompassProtocol(episodes=args.episodes, **{k: tuple(v) for k, v in overrides.items()},
                               **({} if args.seed is None else {"seed": args.seed}))
    several = len(set(methods)) > 1
    entries = []
    for method, model in zip(methods, args.models, strict=True):
        cells = validate_model(method, model, protocol, args.workers, positions=True)
        label = f"{method} {model}" if several else model
        entries.append({"label": label, "method": method, "model": model, "cells": cells,
                        "wall_seconds": round(sum(c["wall_seconds"] for c in cells.values()), 1)})
        print(f"| `{label}` | {format_cells(cells)} |", flush=True)
    comparisons = paired_comparisons(entries, protocol)
    command = "sb3_plume " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    plot = args.out.with_suffix(".png")
    plot_compass(entries, protocol, plot)
    cpu = cpu_name()
    args.out.write_text(compass_markdown(entries, protocol, f"Command: `{command}`", comparisons, plot.name, cpu))
    args.out.with_suffix(".json").write_text(json.dumps({"command": command, "cpu": cpu, "protocol": protocol.record(),
                                                         "models": entries, "comparisons": comparisons}, indent=1))
    print(f"wrote {args.out}, {args.out.with_suffix('.json')} and {plot}")
    return 0
