"""``sb3_plume dagger``: teach RecurrentTD3's recurrent actor a hand-coded navigator by DAgger (no RL, no critic).

``sb3_plume dagger --out runs/dagger_seed0`` trains the recipe of the shipped imitation agent
``pretrained:rtd3_dagger_plume`` (the ``dagger: shipped`` recipe of ``zoo_configs/rtd3_dagger.yml``): surge-cast
with walls, overshoot casts, a first cast leaning upwind and up to 8 casts as the teacher; the student and task of
that file (the position observation and a log-scaled delta, its ``env_wrapper``); 8 rounds of 600 rollouts of
400 s with the source drawn at random and zeta drawn from [2, 7]; 2000 fitting steps per round; the last 30 steps
of rollouts that left the area weighted 10 times. About 45 minutes on one core of a 2-core AMD EPYC (AVX2, fp32),
10-14 on an Intel Xeon with AMX (bf16). Every option can be changed, e.g. ``--method infotaxis`` for another
teacher (with its own defaults; ``--expert-kwargs JSON`` sets its arguments).

It builds the model of ``--config`` (or loads ``--init``), then runs :func:`sb3_plume.imitation.dagger.dagger` in
the training env of that config (its env settings; turbulence drawn per episode from ``--zeta-range``;
``--random-source`` also draws the source, which the navigator never reads; ``--wind-angle-range`` turns the mean
wind by an angle drawn per episode, degrees; ``--max-episode-seconds`` replaces the config's time limit of the
rollouts; ``--expert-kwargs`` is a JSON object of navigator constructor arguments, angles in radians). It writes
OUT/model.zip, OUT/round<i>.zip after every round and OUT/dagger.json (settings, per-round log, wall time, and the
command with every option spelled out). ``--exit-weight W`` weights the last ``--exit-window`` steps of every
rollout that left the area W times (:func:`~sb3_plume.imitation.dagger.exit_reweight`). Evaluate with
``sb3_plume evaluate --method dagger --model OUT/model.zip``; export weights-only with ``sb3_plume export``.
The earlier imitation experiments ran the same job through ``research/scripts/dagger_navigator.py`` with defaults of
their own (research/README.md says at which commit their recorded commands rerun).
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import time
from pathlib import Path
from typing import Any

from sb3_plume.experiments.settings import CONFIG_DIR

#: The file whose ``dagger:`` section holds the recipe ``shipped``: the defaults of ``sb3_plume dagger``.
RECIPE_FILE = CONFIG_DIR / "rtd3_dagger.yml"
RECIPE_KEYS = ("method", "expert_kwargs", "config", "zeta_range", "random_source", "max_episode_seconds",
               "iterations", "episodes", "steps", "exit_weight", "exit_window")


def load_recipe(name: str, path: Path = RECIPE_FILE) -> dict[str, Any]:
    """The recipe ``name`` of the ``dagger:`` section of ``path``, as defaults of :func:`add_arguments`
    (``ValueError`` naming a missing recipe or a missing or unknown key)."""
    import yaml

    recipes = (yaml.safe_load(path.read_text()) or {}).get("dagger") or {}
    if name not in recipes:
        raise ValueError(f"{path}: no dagger recipe {name!r} (found: {sorted(recipes)})")
    recipe = dict(recipes[name])
    if set(recipe) != set(RECIPE_KEYS):
        raise ValueError(f"{path}: dagger.{name} must hold exactly {list(RECIPE_KEYS)}; missing "
                         f"{sorted(set(RECIPE_KEYS) - set(recipe))}, unknown {sorted(set(recipe) - set(RECIPE_KEYS))}")
    recipe["config"] = Path(recipe["config"])
    recipe["zeta_range"] = tuple(float(z) for z in recipe["zeta_range"])
    if recipe["expert_kwargs"] is not None:
        recipe["expert_kwargs"] = json.dumps(recipe["expert_kwargs"])  # as --expert-kwargs takes it
    return recipe


#: The shipped imitation agent's recipe (``pretrained/rtd3_dagger_plume``): the defaults of ``sb3_plume dagger``.
SHIPPED_RECIPE = load_recipe("shipped")
#: Its teacher's arguments (``--expert-kwargs '{}'`` for surge-cast's spec defaults).
SHIPPED_TEACHER_KWARGS: str = SHIPPED_RECIPE["expert_kwargs"]


def add_arguments(parser: argparse.ArgumentParser, defaults: dict[str, Any]) -> None:
    """The job's options, with a recipe's values (:data:`SHIPPED_RECIPE`) as their defaults."""
    from sb3_plume.experiments.policies import NAVIGATOR_METHODS

    parser.add_argument("--out", type=Path, required=True, help="run folder")
    parser.add_argument("--method", default=defaults["method"], choices=NAVIGATOR_METHODS, help="the teacher")
    parser.add_argument("--expert-kwargs", default=None, metavar="JSON",
                        help="JSON object of the teacher's constructor arguments (angles in rad); with sb3_plume "
                             f"dagger, None means {SHIPPED_TEACHER_KWARGS} for surge-cast and the defaults of any "
                             "other teacher")
    parser.add_argument("--config", type=Path, default=defaults["config"],
                        help="rl-zoo3 style YAML of the student and its task (zoo_configs/... is also found in the "
                             "installed package)")
    parser.add_argument("--init", type=Path, default=None, help="start from this saved rtd3 model (.zip)")
    parser.add_argument("--zeta-range", type=float, nargs=2, default=defaults["zeta_range"], metavar=("LOW", "HIGH"),
                        help="turbulence of the rollouts, drawn per episode")
    parser.add_argument("--random-source", action=argparse.BooleanOptionalAction, default=defaults["random_source"],
                        help="draw the source per episode")
    parser.add_argument("--wind-angle-range", type=float, nargs=2, default=None, metavar=("LOW", "HIGH"),
                        help="turn the mean wind by an angle drawn per episode (degrees)")
    parser.add_argument("--max-episode-seconds", type=float, default=defaults["max_episode_seconds"], metavar="S",
                        help="time limit of the rollouts in s (unset: the config's)")
    parser.add_argument("--iterations", type=int, default=defaults["iterations"], help="DAgger rounds after round 0")
    parser.add_argument("--episodes", type=int, default=defaults["episodes"], help="rollouts per round")
    parser.add_argument("--steps", type=int, default=defaults["steps"], help="fitting steps per round")
    parser.add_argument("--batch-size", type=int, default=32, help="episodes per fitting step")
    parser.add_argument("--expert-decay", type=float, default=0.5, help="DAgger's beta falls by this factor a round")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--exit-weight", type=float, default=defaults["exit_weight"], metavar="W",
                        help="weight of the last --exit-window steps of rollouts that left the area (1: unweighted)")
    parser.add_argument("--exit-window", type=int, default=defaults["exit_window"], metavar="K", help="steps")


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("dagger", help="teach the recurrent actor a navigator by DAgger (shipped recipe)",
                                   description=__doc__.splitlines()[0],
                                   formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_arguments(parser, SHIPPED_RECIPE)
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    if args.expert_kwargs is None and args.method == SHIPPED_RECIPE["method"]:
        args.expert_kwargs = SHIPPED_TEACHER_KWARGS  # the recipe's teacher (recorded in the command)
    job = prepare(args)
    return train(job, explicit_command(args))


def explicit_command(args: argparse.Namespace) -> str:
    """``sb3_plume dagger`` with every option of ``args`` spelled out: it means the same if the defaults change."""
    words = ["sb3_plume", "dagger"]
    for key, value in vars(args).items():
        if key in ("func", "command") or value is None or value is False:
            continue
        flag = "--" + key.replace("_", "-")
        if value is True:
            words.append(flag)
        elif isinstance(value, (tuple, list)):
            words += [flag, *map(str, value)]
        else:
            words += [flag, str(value)]
    if not args.random_source:
        words.append("--no-random-source")
    return shlex.join(words)


def resolve_config(path: Path) -> Path:
    """``path`` if it is a file, else the installed package's copy of ``zoo_configs/...`` (found from any folder)."""
    if path.is_file() or not path.parts or path.parts[0] != "zoo_configs":
        return path
    packaged = CONFIG_DIR.joinpath(*path.parts[1:])
    return packaged if packaged.is_file() else path


def check_arguments(args: argparse.Namespace) -> None:
    """Refuse bad values before anything is built: a ``ValueError`` naming the option, its value and the range."""
    if not (math.isfinite(args.exit_weight) and args.exit_weight > 0):
        raise ValueError(f"--exit-weight {args.exit_weight}: must be a positive weight, e.g. 10 (1 = unweighted)")
    if not 1 <= args.exit_window <= 10**6:
        raise ValueError(f"--exit-window {args.exit_window}: must be a number of steps in [1, 1000000], e.g. 30")
    if args.max_episode_seconds is not None and not (math.isfinite(args.max_episode_seconds)
                                                     and args.max_episode_seconds > 0):
        raise ValueError(f"--max-episode-seconds {args.max_episode_seconds}: must be a positive number of seconds")
    if args.init is not None and (args.init.suffix != ".zip" or not args.init.is_file()):
        raise ValueError(f"--init {args.init}: needs a saved RecurrentTD3 model file (.zip); an export folder or "
                         "pretrained:NAME holds the policy alone, without the optimizer DAgger trains with")
    if args.out.exists() and not args.out.is_dir():
        raise ValueError(f"--out {args.out}: is a file; give a folder for the run (created if missing)")


def prepare(args: argparse.Namespace) -> dict[str, Any]:
    """Check the options and build the student, the teacher and the rollouts' env settings (``ValueError`` on bad
    input, before any training)."""
    import torch

    from sb3_plume.envs.config import merge_env_kwargs
    from sb3_plume.envs.wrappers.stack import model_stack, policy_stack
    from sb3_plume.experiments.policies import NavigatorPolicy, build_navigator, load_model, navigator_arguments
    from sb3_plume.experiments.settings import load_hyperparams
    from sb3_plume.experiments.training import build_model, make_training_env, split_hyperparams
    from sb3_plume.imitation.dagger import DaggerSettings

    check_arguments(args)
    try:  # before anything is built: an unwritable place fails now, in one line
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"--out {args.out}: cannot create the folder ({exc.strerror})") from None
    torch.set_num_threads(1)
    settings = DaggerSettings(args.iterations, args.episodes, args.steps, args.batch_size, args.expert_decay)
    settings.validate()
    expert_kwargs = {} if args.expert_kwargs is None else navigator_arguments(args.expert_kwargs, "--expert-kwargs",
                                                                               args.method)
    expert = NavigatorPolicy(build_navigator(args.method, **expert_kwargs))
    # The config gives the task settings (and, without --init, the networks); DAgger steps one env.
    hyperparams = load_hyperparams(resolve_config(args.config), "rtd3")
    kwargs, env_kwargs, _ = split_hyperparams(hyperparams)
    episodes = {"zeta_range": list(args.zeta_range), "random_source": bool(args.random_source)}
    if args.wind_angle_range is not None:
        episodes["wind_angle_range"] = list(args.wind_angle_range)
    env_kwargs = merge_env_kwargs(env_kwargs, {"zeta": float(args.zeta_range[0]), "episodes": episodes})
    if args.max_episode_seconds is not None:
        env_kwargs["max_episode_seconds"] = float(args.max_episode_seconds)
    if args.init is not None:
        model = load_model("rtd3", str(args.init))
    else:
        env = make_training_env(args.zeta_range[0], args.seed, env_kwargs, 1,
                                env_wrapper=hyperparams.get("env_wrapper"))
        model = build_model("rtd3", kwargs, env, args.seed)
    # The rollouts' wrappers: the observation and control ones the student acts through (no critic, no reward).
    stack = policy_stack(hyperparams.get("env_wrapper"), env_kwargs)
    recorded = model_stack(model)
    if recorded is not None and recorded != stack:
        raise ValueError(f"--init {args.init} was trained with {recorded}, but --config gives {stack}")
    model.env_stack = stack  # saved with the model: evaluation rebuilds these wrappers
    return {"args": args, "model": model, "expert": expert, "expert_kwargs": expert_kwargs, "env_kwargs": env_kwargs,
            "env_wrapper": stack["env_wrapper"], "settings": settings}


def train(job: dict[str, Any], command: str) -> int:
    """Run DAgger on a :func:`prepare`'d job (prepare made OUT); write the models and OUT/dagger.json."""
    import gymnasium as gym

    from sb3_plume.envs import PLUME_TRACKING_ID
    from sb3_plume.envs.wrappers import apply_wrappers
    from sb3_plume.imitation.dagger import dagger, exit_reweight

    args, model, env_kwargs, settings = job["args"], job["model"], job["env_kwargs"], job["settings"]
    started = time.perf_counter()
    rounds: list[dict[str, Any]] = []

    def log(entry):
        entry["wall_s"] = round(time.perf_counter() - started, 1)
        rounds.append(entry)
        model.save(args.out / f"round{entry['round']}.zip")
        print(json.dumps(entry), flush=True)

    make_env = lambda: apply_wrappers(gym.make(PLUME_TRACKING_ID, **env_kwargs), job["env_wrapper"])  # noqa: E731
    reweight = None
    if args.exit_weight != 1.0:
        probe_env = make_env()
        reweight = exit_reweight(probe_env.unwrapped.plume_config, args.exit_weight, args.exit_window)
        probe_env.close()
    dagger(model, job["expert"], make_env, settings, args.seed, log, reweight=reweight)
    model.save(args.out / "model.zip")
    record = {"command": command, "method": args.method, "expert_kwargs": job["expert_kwargs"],
              "config": str(args.config), "init": None if args.init is None else str(args.init),
              "env_kwargs": {k: list(v) if isinstance(v, tuple) else v for k, v in env_kwargs.items()},
              "env_wrapper": job["env_wrapper"],
              "settings": vars(settings), "seed": args.seed, "rounds": rounds,
              "exit_weight": None if reweight is None else {"weight": args.exit_weight, "window": args.exit_window},
              "wall_s": round(time.perf_counter() - started, 1)}
    (args.out / "dagger.json").write_text(json.dumps(record, indent=1) + "\n")
    return 0
