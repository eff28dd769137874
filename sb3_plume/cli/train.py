"""``sb3_plume train``: the paper's curriculum (zeta 2 -> 3 -> 4 -> 5) from the command line.

``sb3_plume train --algo rtd3 --stage all`` is the paper's main job (10K episodes per stage, the first
1K random). ``--stage k`` trains one stage, starting from stage k-1's model in the same ``--output``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sb3_plume.experiments.settings import ALGORITHMS, STAGE_ZETAS, TrainSettings, algo_from_config

DEFAULTS = TrainSettings()


def add_parser(subparsers) -> argparse.ArgumentParser:
    stages = ", ".join(f"{k}: zeta={z:g}" for k, z in enumerate(STAGE_ZETAS, start=1))
    parser = subparsers.add_parser("train", help="train an agent on the curriculum (one stage or all)",
                                   description=__doc__.splitlines()[0],
                                   formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--algo", choices=list(ALGORITHMS), default=None,
                        help="algorithm; None: the --config file's name if it is one, else rtd3")
    parser.add_argument("--stage", choices=[*map(str, range(1, len(STAGE_ZETAS) + 1)), "all"], default=DEFAULTS.stage,
                        help=f"curriculum stage ({stages}) or all")
    parser.add_argument("--config", type=Path, default=None,
                        help="rl-zoo3 style hyperparameter YAML; None: zoo_configs/<algo>.yml")
    parser.add_argument("--episodes", type=stage_episodes, default=None,
                        help="episodes per stage: one number, or four comma-separated ones (stages 1-4); None: the "
                             "config's curriculum.episodes, else the paper's 10000")
    parser.add_argument("--warmup-fraction", type=float, default=DEFAULTS.warmup_fraction,
                        help="share of each stage's episodes with uniformly random actions and no updates")
    parser.add_argument("--output", type=Path, default=None, help="run folder; None: runs/<algo>_seed<seed>")
    parser.add_argument("--seed", type=int, default=DEFAULTS.seed, help="random seed")
    parser.add_argument("--resume", action="store_true",
                        help="continue an interrupted stage from its last checkpoint; skip finished stages")
    parser.add_argument("--checkpoint-every", type=int, default=DEFAULTS.checkpoint_every,
                        help="episodes between checkpoints (0: none)")
    parser.add_argument("--snapshot-every", type=int, default=DEFAULTS.snapshot_every,
                        help="keep the model every this many episodes in stage<k>/snapshots/ (0: never), to "
                             "choose among them afterwards, e.g. with sb3_plume validate")
    parser.add_argument("--eval-every", type=int, default=DEFAULTS.eval_every,
                        help="episodes between evaluations on the Table protocol (0: none)")
    parser.add_argument("--eval-episodes", type=int, default=DEFAULTS.eval_episodes,
                        help="trials per evaluation (0: no evaluation at all)")
    parser.add_argument("--eval-zeta", type=float, default=None, help="zeta of the evaluations; None: the stage's")
    parser.add_argument("--init-from", default=None, metavar="MODEL",
                        help="start the first stage of this call from these weights (model .zip, export folder or "
                             "pretrained:NAME) instead of the previous stage's model, e.g. to fine-tune a shipped "
                             "agent on other conditions")
    parser.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE", dest="env_kwarg",
                        help="set an env keyword (value read as YAML) on top of the config's env_kwargs, for the "
                             "stages of this call, e.g. max_episode_seconds=400; repeatable")
    parser.add_argument("--device", default=DEFAULTS.device, help="torch device")
    parser.add_argument("--threads", type=int, default=DEFAULTS.torch_threads, help="torch threads")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--verbose", type=int, default=DEFAULTS.verbose, help="SB3 verbosity")
    parser.set_defaults(func=run)
    return parser


def stage_episodes(text: str) -> int | tuple[int, ...]:
    """``"10000"`` -> 10000; ``"3000,1000,1000,1000"`` -> one count per stage."""
    try:
        counts = tuple(int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number or 4 comma-separated ones") from None
    return counts[0] if len(counts) == 1 else counts


def env_overrides(items: list[str]) -> dict:
    """``["max_episode_seconds=400", "episodes.zeta_range=[2, 6]"]`` -> ``{"max_episode_seconds": 400, "episodes":
    {"zeta_range": [2, 6]}}`` (values parsed as YAML; ``GROUP.FIELD`` sets one field of a config group)."""
    import yaml

    from sb3_plume.envs.config import CONFIG_KEYWORDS

    overrides: dict = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--env-kwarg {item!r} must be KEY=VALUE")
        group, dot, field = key.partition(".")
        if dot and group not in CONFIG_KEYWORDS:
            raise ValueError(f"--env-kwarg {item!r}: {group!r} is not a config group ({', '.join(CONFIG_KEYWORDS)})")
        if dot:
            overrides.setdefault(group, {})[field] = yaml.safe_load(value)
        else:
            overrides[key] = yaml.safe_load(value)
    return overrides


def settings_from_args(args: argparse.Namespace) -> TrainSettings:
    algo = args.algo or (algo_from_config(args.config) if args.config is not None else None) or DEFAULTS.algo
    settings = TrainSettings(
        algo=algo, stage=args.stage, config=args.config, episodes=args.episodes,
        warmup_fraction=args.warmup_fraction, output=args.output, seed=args.seed, resume=args.resume,
        checkpoint_every=args.checkpoint_every, snapshot_every=args.snapshot_every,
        eval_every=args.eval_every, eval_episodes=args.eval_episodes,
        eval_zeta=args.eval_zeta, init_from=args.init_from, env_overrides=env_overrides(args.env_kwarg),
        device=args.device, torch_threads=args.threads, progress=not args.no_progress,
        verbose=args.verbose,
    )
    settings.validate()
    return settings


def run(args: argparse.Namespace) -> int:
    from sb3_plume.experiments.curriculum import run_training

    settings = settings_from_args(args)
    run_training(settings)
    return 0
