"""DAgger: teach a RecurrentTD3 actor a navigator on the agent's own rollouts (no RL, no critic update).

    python scripts/dagger_navigator.py --out runs/dagger_surge_cast_seed0 [--method surge-cast]
        [--expert-kwargs '{"wall_margin": 6}']
        [--config zoo_configs/rtd3_recipe.yml] [--init MODEL.zip] [--zeta-range 2 5] [--random-source]
        [--wind-angle-range LOW HIGH] [--max-episode-seconds S]
        [--iterations 6] [--episodes 200] [--steps 1000] [--seed 0]
        [--polish-steps N [--polish-lr 1e-4]] [--wall-weight W [--wall-distance 10]]
        [--exit-weight W [--exit-window 30]]
        [--no-dagger] [--self-imitation-rounds R [--candidates 4] [--noise-std 0.3] [--min-gain 5]]

Builds the model of ``--config`` (or loads ``--init``), then runs :func:`sb3_plume.experiments.dagger.dagger`
in the training env of that config (its env settings; turbulence drawn per episode from ``--zeta-range``;
``--random-source`` also draws the source, which the navigator never reads; ``--wind-angle-range`` turns the
mean wind by an angle drawn per episode, degrees; ``--max-episode-seconds`` replaces the config's time limit of
the rollouts, e.g. 400 for the evaluation protocol's horizon instead of training's 200 s; ``--expert-kwargs``
is a JSON object of navigator constructor arguments, e.g. a setting tuned by scripts/tune_navigator.py; angles in
radians). Writes OUT/model.zip, OUT/round<i>.zip after every round and OUT/dagger.json (settings, per-round log,
wall time). Evaluate with ``sb3_plume evaluate --method rtd3 --model OUT/model.zip`` or scripts/validate_agents.py.

``--polish-steps N`` ends DAgger with N more fitting steps on the whole aggregated dataset at the lower
learning rate ``--polish-lr`` (OUT/polish.zip): the rounds' fits at the recipe's 1e-3 stop at a noisy loss,
and a smaller final step size settles the actor closer to the labels.

``--wall-weight W`` weights the fit's steps taken within ``--wall-distance`` m of a wall W times (1 elsewhere): a
student that copies its teacher's turns at the walls a little late leaves the area, which ends the episode as
a failure, while the same error in open field costs a second.

``--exit-weight W`` weights the last ``--exit-window`` steps of every rollout that left the area W times: the
teacher's labels there say how the exit would have been avoided, and a student exits in a few per cent of its
rollouts, so those labels weigh little in an unweighted fit. Unlike ``--wall-weight`` it weights only the
approaches that went wrong, not every step near a wall.

``--self-imitation-rounds R`` follows DAgger with R rounds of
:func:`sb3_plume.experiments.self_imitation.self_imitation` (``--episodes`` seeds per round, ``--steps``
fitting steps; OUT/self<r>.zip after every round);
``--no-dagger`` skips DAgger (with ``--init``, to continue a DAgger model).
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.envs.task import observation_env_kwargs
from sb3_plume.experiments.dagger import DaggerSettings, RelabelledEpisode, dagger, fit_actor, weight_tail
from sb3_plume.experiments.policies import (
    NAVIGATOR_METHODS,
    NavigatorPolicy,
    build_navigator,
    load_model,
    navigator_arguments,
)
from sb3_plume.experiments.self_imitation import SelfImitationSettings, self_imitation
from sb3_plume.experiments.settings import load_hyperparams
from sb3_plume.experiments.training import build_model, make_training_env, split_hyperparams

#: Second word of the polish fit's seed, [seed, POLISH_STREAM].
POLISH_STREAM = 7


def wall_step_weight(plume_config, weight: float, distance: float):
    """A DAgger step weight: ``weight`` within ``distance`` m of a wall of the area, 1 elsewhere."""
    (x0, x1), (y0, y1) = plume_config.x_range, plume_config.y_range

    def step_weight(info) -> float:
        x, y = float(info["position"][0]), float(info["position"][1])
        return weight if min(x - x0, x1 - x, y - y0, y1 - y) < distance else 1.0
    return step_weight


def left_area(plume_config, episode: RelabelledEpisode) -> bool:
    """Whether a rollout ended outside the area (``final_info``'s position beyond a wall)."""
    if episode.success or episode.final_info is None:
        return False
    return not plume_config.contains(episode.final_info["position"])


def exit_reweight(plume_config, weight: float, window: int):
    """A DAgger ``reweight``: the last ``window`` steps of a rollout that left the area weigh ``weight``."""
    def reweight(episode: RelabelledEpisode) -> RelabelledEpisode:
        return weight_tail(episode, weight, window) if left_area(plume_config, episode) else episode
    return reweight


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--method", default="surge-cast", choices=NAVIGATOR_METHODS)
    parser.add_argument("--expert-kwargs", default=None, metavar="JSON",
                        help="JSON object of the navigator's constructor arguments (angles in rad)")
    parser.add_argument("--config", type=Path, default=Path("zoo_configs/rtd3_recipe.yml"))
    parser.add_argument("--init", type=Path, default=None, help="start from this saved rtd3 model")
    parser.add_argument("--zeta-range", type=float, nargs=2, default=(2.0, 5.0), metavar=("LOW", "HIGH"))
    parser.add_argument("--random-source", action="store_true")
    parser.add_argument("--wind-angle-range", type=float, nargs=2, default=None, metavar=("LOW", "HIGH"))
    parser.add_argument("--max-episode-seconds", type=float, default=None, metavar="S",
                        help="time limit of the rollouts in s (default: the config's)")
    parser.add_argument("--iterations", type=int, default=6)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--batch-size", type=int, default=32)
    parser.add_argument("--expert-decay", type=float, default=0.5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--polish-steps", type=int, default=0, help="fitting steps on the whole dataset after DAgger")
    parser.add_argument("--polish-lr", type=float, default=1e-4, help="their learning rate")
    parser.add_argument("--wall-weight", type=float, default=1.0, metavar="W",
                        help="weight in the fit of the steps within --wall-distance of a wall (default 1: none)")
    parser.add_argument("--wall-distance", type=float, default=10.0, metavar="D", help="m (default 10)")
    parser.add_argument("--exit-weight", type=float, default=1.0, metavar="W",
                        help="weight of the last steps of rollouts that left the area (default 1: unweighted)")
    parser.add_argument("--exit-window", type=int, default=30, metavar="K", help="steps (default 30)")
    parser.add_argument("--no-dagger", action="store_true", help="skip DAgger (continue an --init model)")
    parser.add_argument("--self-imitation-rounds", type=int, default=0)
    parser.add_argument("--candidates", type=int, default=4)
    parser.add_argument("--noise-std", type=float, default=0.3)
    parser.add_argument("--min-gain", type=int, default=5)
    args = parser.parse_args()
    if args.no_dagger and args.init is None:
        parser.error("--no-dagger needs --init MODEL.zip (there is nothing to continue otherwise)")
    if args.no_dagger and not args.self_imitation_rounds:
        parser.error("--no-dagger without --self-imitation-rounds R would train nothing")
    if args.polish_steps < 0:
        parser.error(f"--polish-steps {args.polish_steps}: must be >= 0")
    if args.polish_steps and args.no_dagger:
        parser.error("--polish-steps fits the DAgger dataset, which --no-dagger does not collect")
    if not (args.polish_lr > 0 and math.isfinite(args.polish_lr)):
        parser.error(f"--polish-lr {args.polish_lr}: must be a positive learning rate, e.g. 1e-4")
    if args.self_imitation_rounds < 0:
        parser.error(f"--self-imitation-rounds {args.self_imitation_rounds}: must be >= 0")
    if not (math.isfinite(args.wall_weight) and args.wall_weight > 0):
        parser.error(f"--wall-weight {args.wall_weight}: must be a positive weight, e.g. 4 (1 = unweighted)")
    if not (math.isfinite(args.wall_distance) and args.wall_distance > 0):
        parser.error(f"--wall-distance {args.wall_distance}: must be a positive distance in m, e.g. 10")
    if not (math.isfinite(args.exit_weight) and args.exit_weight > 0):
        parser.error(f"--exit-weight {args.exit_weight}: must be a positive weight, e.g. 10 (1 = unweighted)")
    if not 1 <= args.exit_window <= 10**6:
        parser.error(f"--exit-window {args.exit_window}: must be a number of steps in [1, 1000000], e.g. 30")
    if args.max_episode_seconds is not None and not (math.isfinite(args.max_episode_seconds)
                                                     and args.max_episode_seconds > 0):
        parser.error(f"--max-episode-seconds {args.max_episode_seconds}: must be a positive number of seconds")
    torch.set_num_threads(1)
    settings = DaggerSettings(args.iterations, args.episodes, args.steps, args.batch_size, args.expert_decay)
    self_settings = None
    if args.self_imitation_rounds:
        self_settings = SelfImitationSettings(args.self_imitation_rounds, args.episodes, args.candidates,
                                              args.noise_std, args.min_gain, args.steps, args.batch_size)
    try:
        settings.validate()
        if self_settings is not None:
            self_settings.validate()
    except ValueError as exc:
        parser.error(str(exc))
    try:
        expert_kwargs = {} if args.expert_kwargs is None else navigator_arguments(args.expert_kwargs,
                                                                                   "--expert-kwargs", args.method)
    except ValueError as exc:
        parser.error(str(exc))
    expert = NavigatorPolicy(build_navigator(args.method, **expert_kwargs))
    # The config gives the task settings (and, without --init, the networks); DAgger steps one env.
    kwargs, env_kwargs, _ = split_hyperparams(load_hyperparams(args.config, "rtd3"))
    env_kwargs = {**env_kwargs, "zeta": float(args.zeta_range[0]), "zeta_range": tuple(args.zeta_range),
                  "random_source": bool(args.random_source)}
    if args.wind_angle_range is not None:
        env_kwargs["wind_angle_range"] = tuple(args.wind_angle_range)
    if args.max_episode_seconds is not None:
        env_kwargs["max_episode_seconds"] = float(args.max_episode_seconds)
    if args.init is not None:
        if args.init.suffix != ".zip" or not args.init.is_file():
            parser.error(f"--init {args.init}: needs a saved RecurrentTD3 model file (.zip); an export folder or "
                         "pretrained:NAME holds the policy alone, without the optimizer DAgger trains with")
        model = load_model("rtd3", str(args.init))
    else:
        model = build_model("rtd3", kwargs, make_training_env(args.zeta_range[0], args.seed, env_kwargs, 1),
                            args.seed)
    observation = observation_env_kwargs(env_kwargs)
    recorded = getattr(model, "observation_env_kwargs", None)
    if recorded is not None and recorded != observation:
        parser.error(f"--init {args.init} was trained on the observation {recorded}, but --config gives {observation}")
    model.observation_env_kwargs = observation  # saved with the model: evaluation rebuilds this observation
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    rounds = []

    def logger(stem):
        def log(entry):
            entry["wall_s"] = round(time.perf_counter() - started, 1)
            (rounds if stem == "round" else self_rounds).append(entry)
            model.save(args.out / f"{stem}{entry['round']}.zip")
            print(json.dumps(entry), flush=True)
        return log

    self_rounds, polish = [], None
    make_env = lambda: gym.make(PLUME_TRACKING_ID, **env_kwargs)  # noqa: E731
    step_weight = reweight = None
    probe_env = make_env()
    plume_config = probe_env.unwrapped.task.plume_config
    probe_env.close()
    if args.wall_weight != 1.0:
        step_weight = wall_step_weight(plume_config, args.wall_weight, args.wall_distance)
    if args.exit_weight != 1.0:
        reweight = exit_reweight(plume_config, args.exit_weight, args.exit_window)
    if not args.no_dagger:
        dataset = dagger(model, expert, make_env, settings, args.seed, logger("round"), step_weight=step_weight,
                         reweight=reweight)
        if args.polish_steps and dataset:
            # After the rounds, on a stream of its own: the DAgger generator (and anything after) is left untouched.
            loss = fit_actor(model, dataset, args.polish_steps, args.batch_size,
                             np.random.default_rng([args.seed, POLISH_STREAM]), learning_rate=args.polish_lr)
            polish = {"steps": args.polish_steps, "learning_rate": args.polish_lr, "dataset_episodes": len(dataset),
                      "loss": loss, "wall_s": round(time.perf_counter() - started, 1)}
            model.save(args.out / "polish.zip")
            print(json.dumps({"polish": polish}), flush=True)
    if self_settings is not None:
        self_imitation(model, expert, make_env, self_settings, args.seed, logger("self"))
    model.save(args.out / "model.zip")
    record = {"command": "python scripts/dagger_navigator.py " + shlex.join(sys.argv[1:]), "method": args.method,
              "expert_kwargs": expert_kwargs,
              "config": str(args.config), "init": None if args.init is None else str(args.init),
              "env_kwargs": {k: list(v) if isinstance(v, tuple) else v for k, v in env_kwargs.items()},
              "settings": None if args.no_dagger else vars(settings), "seed": args.seed, "rounds": rounds,
              "polish": polish,
              "wall_weight": None if step_weight is None else {"weight": args.wall_weight,
                                                               "distance_m": args.wall_distance},
              "exit_weight": None if reweight is None else {"weight": args.exit_weight, "window": args.exit_window},
              "self_imitation": None if self_settings is None else vars(self_settings), "self_rounds": self_rounds,
              "wall_s": round(time.perf_counter() - started, 1)}
    (args.out / "dagger.json").write_text(json.dumps(record, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
