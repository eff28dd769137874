"""``sb3_plume evaluate``: run the Table protocol for one method and print (and optionally save) the result.

    sb3_plume evaluate --method moth --zeta 5 --episodes 100 --json moth_z5.json
    sb3_plume evaluate --method rtd3 --model runs/rtd3/final.zip --zeta 5
    sb3_plume evaluate --method rtd3-residual --zeta 5          # the shipped residual agent
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sb3_plume.experiments.evaluation import (
    TABLE_EPISODES,
    TABLE_MEAN_WIND,
    TABLE_SECONDS,
    TABLE_SOURCE,
    TABLE_START,
    EvaluationConfig,
    WindCondition,
)
from sb3_plume.experiments.policies import METHODS, MODEL_METHODS, PolicySpec

#: What the learned methods' names mean, for ``--method``'s help.
METHOD_HELP = ("rtd3: RecurrentTD3 trained end to end by RL, the paper's method; rtd3-residual: RecurrentTD3 trained "
               "by RL as a correction of a surge-cast navigator that rides along; dagger: its LSTM actor taught by "
               "DAgger from surge-cast, no RL; the three load any RecurrentTD3 model alike: the name picks the "
               "default agent")


def add_protocol_arguments(parser: argparse.ArgumentParser) -> None:
    """The method and protocol options shared by ``evaluate`` and ``plot trajectories``."""
    from sb3_plume import pretrained

    parser.add_argument("--method", required=True, metavar="METHOD",
                        help=f"one of: {', '.join(METHODS)} ({METHOD_HELP})")
    defaults = "; ".join(f"{method} -> pretrained:{name}" for method, name in pretrained.DEFAULT_AGENTS.items())
    parser.add_argument("--model", default=None, metavar="PATH",
                        help=f"saved model (.zip), export directory or pretrained:NAME, for {', '.join(MODEL_METHODS)} "
                             f"(default: the shipped agent of the method: {defaults})")
    parser.add_argument("--zeta", type=float, default=2.0, help="turbulence (default 2)")
    parser.add_argument("--start", type=float, nargs=2, default=TABLE_START, metavar=("X", "Y"),
                        help="start position in m (default 80 -40)")
    parser.add_argument("--source", type=float, nargs=2, default=TABLE_SOURCE, metavar=("X", "Y"),
                        help="source position in m (default 20 0)")
    parser.add_argument("--random-start", action="store_true", help="draw a random start per trial")
    parser.add_argument("--random-source", action="store_true", help="draw a random source per trial")
    parser.add_argument("--downwind-start", action="store_true",
                        help="draw each start downwind of its source, within 45 deg of the mean wind (a random start "
                             "of the Table start's kind; with --random-source the source is drawn with it)")
    parser.add_argument("--mean-wind", type=float, nargs=2, default=TABLE_MEAN_WIND, metavar=("UX", "UY"),
                        help="mean wind U0 in m/s (default 1 0)")
    parser.add_argument("--wind-turn", type=float, nargs=2, default=None, metavar=("SECONDS", "DEGREES"),
                        help="turn the mean wind by DEGREES (counter-clockwise) at SECONDS of each trial (default: a "
                             "steady wind)")
    parser.add_argument("--max-steps", type=float, default=TABLE_SECONDS, metavar="S",
                        help="time limit per trial in 1-s steps (default 400)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the run (default 0)")
    parser.add_argument("--navigator-kwargs", default=None, metavar="JSON",
                        help='constructor arguments of a hand-coded method as a JSON object, angles in rad, e.g. '
                             '\'{"wall_margin": 6, "lost_time": 3}\' for surge-cast (default: its recorded parameters)')


def navigator_kwargs(args: argparse.Namespace) -> dict:
    """``--navigator-kwargs`` parsed and checked by building the navigator once (``ValueError`` naming it)."""
    text = getattr(args, "navigator_kwargs", None)
    if text is None:
        return {}
    from sb3_plume.experiments.policies import NAVIGATOR_METHODS, navigator_arguments

    if args.method not in NAVIGATOR_METHODS:
        raise ValueError(f"--navigator-kwargs applies to the hand-coded methods ({', '.join(NAVIGATOR_METHODS)}), "
                         f"not to {args.method!r}")

    return navigator_arguments(text, "--navigator-kwargs", args.method)


def wind_condition(mean_wind, wind_turn, calm: bool = True, zetas: tuple[float, ...] = ()) -> WindCondition:
    """``--mean-wind UX UY`` and ``--wind-turn SECONDS DEGREES`` (or None) as a :class:`WindCondition`, checked
    (:meth:`WindCondition.check_mean_wind` at ``zetas``, :meth:`WindCondition.check_wind_turn`): ``ValueError`` naming
    the option, its value and the accepted range. ``calm`` False refuses a zero mean wind."""
    condition = WindCondition(tuple(mean_wind), None if wind_turn is None else tuple(wind_turn))
    for option, values, check in (("--mean-wind", mean_wind, lambda: condition.check_mean_wind(calm, zetas)),
                                  ("--wind-turn", wind_turn, condition.check_wind_turn)):
        try:
            check()
        except ValueError as exc:
            raise ValueError(f"{option} {' '.join(f'{v:g}' for v in values)}: {exc}") from exc
    return condition


def protocol_from_args(args: argparse.Namespace, **overrides) -> tuple[PolicySpec, EvaluationConfig]:
    """The method and protocol the arguments describe, validated (``ValueError`` on a bad value)."""
    kwargs = navigator_kwargs(args)
    model = args.model
    if model is None and args.method in MODEL_METHODS:
        from sb3_plume import pretrained

        model = pretrained.default_for(args.method)
        if model is not None:
            print(f"--model not given: using the shipped agent {model}", file=sys.stderr)
    spec = PolicySpec(args.method, model_path=model, kwargs=kwargs)
    spec.check()
    settings = dict(
        zeta=args.zeta, max_seconds=args.max_steps, seed=args.seed,
        start=None if args.random_start or args.downwind_start else tuple(args.start),
        source=None if args.random_source else tuple(args.source), downwind_start=args.downwind_start,
        **wind_condition(args.mean_wind, args.wind_turn, zetas=(args.zeta,)).settings(),
    )
    settings.update(overrides)
    config = EvaluationConfig(**settings)
    config.validate()
    return spec, config


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("evaluate", help="evaluate a method under the paper's Table protocol",
                                   description=__doc__.splitlines()[0])
    add_protocol_arguments(parser)
    parser.add_argument("--episodes", type=int, default=TABLE_EPISODES, help="trials (default 100)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    parser.add_argument("--json", type=Path, default=None, metavar="FILE", help="write the result as JSON")
    parser.add_argument("--no-trajectories", action="store_true", help="leave the paths out of the JSON")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from sb3_plume.experiments.evaluation import evaluate

    if args.json is not None and not args.json.parent.exists():
        raise FileNotFoundError(f"directory {str(args.json.parent)!r} for --json does not exist")
    spec, config = protocol_from_args(args, episodes=args.episodes, workers=args.workers,
                                      progress=not args.no_progress, keep_trajectories=not args.no_trajectories)
    result = evaluate(spec, config)
    print(result.summary())
    if args.json is not None:
        data = result.to_dict()
        if spec.kwargs:  # a navigator run with other than its recorded parameters says so
            data["navigator_kwargs"] = spec.kwargs
        args.json.write_text(json.dumps(data, indent=1))
    return 0
