"""``sb3_plume finetune``: the imitation agent's recipe, then RL on top of it (DAgger, then RecurrentTD3).

``sb3_plume finetune --out runs/finetune_seed0`` runs two jobs in one folder:

1. ``OUT/dagger/``: ``sb3_plume dagger`` with the shipped imitation recipe (every option of ``sb3_plume dagger``
   is accepted here with the same meaning and defaults); ``--student MODEL`` skips it and starts from a trained
   student instead (e.g. ``pretrained:rtd3_dagger_plume``);
2. ``OUT/rl/``: ``sb3_plume train --stage 1`` with ``--rl-config`` (``zoo_configs/rtd3_dagger_rl.yml``: the
   student's actor, fresh privileged critics trained alone first, then the actor anchored to the student with a
   constant weight; random sources, zeta in [2, 6], turned winds, 400-s episodes), from the student's actor.

The RL-fine-tuned agent is ``OUT/rl/stage1/model.zip`` (evaluate it with ``--method rtd3``, label "RL fine-tuned
from DAgger"); OUT/finetune.json records the command with every option spelled out. ``--resume`` continues an
interrupted RL job (the DAgger job has no checkpoints: it is rerun unless ``OUT/dagger/model.zip`` exists).
"""

from __future__ import annotations

import argparse
import json
import shlex
import time
from pathlib import Path

from sb3_plume.cli import dagger as dagger_cli

#: The RL job's defaults (``--rl-*``).
RL_DEFAULTS = {"config": Path("zoo_configs/rtd3_dagger_rl.yml"), "warmup_fraction": 0.05, "checkpoint_every": 500}


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("finetune", help="DAgger from a navigator, then RL fine-tuning (shipped recipe)",
                                   description=__doc__.splitlines()[0],
                                   formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    dagger_cli.add_arguments(parser, dagger_cli.SHIPPED_RECIPE)
    parser.add_argument("--student", default=None, metavar="MODEL",
                        help="start the RL job from this student (model .zip, export folder or pretrained:NAME) "
                             "instead of running DAgger")
    parser.add_argument("--rl-config", type=Path, default=RL_DEFAULTS["config"],
                        help="rl-zoo3 style YAML of the RL job (zoo_configs/... is also found in the installed "
                             "package)")
    parser.add_argument("--rl-episodes", type=int, default=None,
                        help="episodes of the RL job; None: the --rl-config's curriculum.episodes")
    parser.add_argument("--rl-warmup-fraction", type=float, default=RL_DEFAULTS["warmup_fraction"],
                        help="share of the RL job's episodes acted by the student with noise before any update")
    parser.add_argument("--rl-checkpoint-every", type=int, default=RL_DEFAULTS["checkpoint_every"],
                        help="episodes between checkpoints of the RL job (0: none)")
    parser.add_argument("--rl-snapshot-every", type=int, default=0,
                        help="keep the RL model every this many episodes (0: never)")
    parser.add_argument("--resume", action="store_true", help="continue an interrupted RL job")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)
    return parser


def explicit_command(args: argparse.Namespace) -> str:
    """``sb3_plume finetune`` with every option spelled out (the DAgger options as ``sb3_plume dagger`` spells
    them, then the RL job's)."""
    dagger_words = shlex.split(dagger_cli.explicit_command(_dagger_args(args, Path(args.out))))[2:]
    words = ["sb3_plume", "finetune", *dagger_words]
    if args.student is not None:
        words += ["--student", args.student]
    words += ["--rl-config", str(args.rl_config), "--rl-warmup-fraction", str(args.rl_warmup_fraction),
              "--rl-checkpoint-every", str(args.rl_checkpoint_every), "--rl-snapshot-every",
              str(args.rl_snapshot_every)]
    if args.rl_episodes is not None:
        words += ["--rl-episodes", str(args.rl_episodes)]
    return shlex.join(words)


def _dagger_args(args: argparse.Namespace, out: Path | None = None) -> argparse.Namespace:
    """The DAgger job's arguments: those of ``sb3_plume dagger``, with ``out`` (default OUT/dagger) as its folder."""
    own = {"student", "rl_config", "rl_episodes", "rl_warmup_fraction", "rl_checkpoint_every", "rl_snapshot_every",
           "resume", "no_progress"}
    values = {k: v for k, v in vars(args).items() if k not in own}
    values["out"] = Path(args.out) / "dagger" if out is None else out
    return argparse.Namespace(**values)


def rl_settings(args: argparse.Namespace, student: str):
    from sb3_plume.experiments.settings import TrainSettings

    settings = TrainSettings(
        algo="rtd3", stage="1", config=dagger_cli.resolve_config(args.rl_config), episodes=args.rl_episodes,
        warmup_fraction=args.rl_warmup_fraction, output=Path(args.out) / "rl", seed=args.seed, resume=args.resume,
        checkpoint_every=args.rl_checkpoint_every, snapshot_every=args.rl_snapshot_every, eval_every=0,
        eval_episodes=20, init_from=student, progress=not args.no_progress)
    settings.validate()
    return settings


def run(args: argparse.Namespace) -> int:
    from sb3_plume.experiments.curriculum import run_training

    if args.expert_kwargs is None and args.method == dagger_cli.SHIPPED_RECIPE["method"]:
        args.expert_kwargs = dagger_cli.SHIPPED_TEACHER_KWARGS
    if args.rl_episodes is not None and args.rl_episodes < 1:
        raise ValueError(f"--rl-episodes {args.rl_episodes}: must be a number of episodes >= 1")
    command = explicit_command(args)
    started = time.perf_counter()
    student = args.student
    dagger_seconds = None
    if student is None:
        dagger_args = _dagger_args(args)
        student = str(dagger_args.out / "model.zip")
        if not Path(student).is_file():
            job = dagger_cli.prepare(dagger_args)
            dagger_cli.train(job, dagger_cli.explicit_command(dagger_args))
            dagger_seconds = round(time.perf_counter() - started, 1)
    settings = rl_settings(args, student)  # checked before hours of RL
    summaries = run_training(settings)
    record = {"command": command, "student": student, "dagger_seconds": dagger_seconds,
              "rl_run": str(settings.output_dir()), "model": str(settings.output_dir() / "stage1" / "model.zip"),
              "wall_s": round(time.perf_counter() - started, 1),
              "rl_summary": {k: summaries[-1].get(k) for k in ("episodes", "success_rate", "wall_seconds")}}
    (Path(args.out) / "finetune.json").write_text(json.dumps(record, indent=1) + "\n")
    print(f"RL fine-tuned agent: {record['model']}")
    return 0
