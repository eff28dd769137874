"""DAgger: teach a RecurrentTD3 actor a navigator on the agent's own rollouts (no RL, no critic update).

    python scripts/dagger_navigator.py --out runs/dagger_surge_cast_seed0 [--method surge-cast]
        [--config zoo_configs/rtd3_recipe.yml] [--init MODEL.zip] [--zeta-range 2 5] [--random-source]
        [--wind-angle-range LOW HIGH]
        [--iterations 6] [--episodes 200] [--steps 1000] [--seed 0]

Builds the model of ``--config`` (or loads ``--init``), then runs :func:`sb3_plume.experiments.dagger.dagger`
in the training env of that config (its env settings; turbulence drawn per episode from ``--zeta-range``;
``--random-source`` also draws the source, which the navigator never reads; ``--wind-angle-range`` turns the
mean wind by an angle drawn per episode, degrees). Writes OUT/model.zip,
OUT/round<i>.zip after every round and OUT/dagger.json (settings, per-round log, wall time). Evaluate with
``sb3_plume evaluate --method rtd3 --model OUT/model.zip`` or scripts/validate_agents.py.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import gymnasium as gym
import torch

from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.dagger import DaggerSettings, dagger
from sb3_plume.experiments.policies import NAVIGATOR_METHODS, NavigatorPolicy, build_navigator, load_model
from sb3_plume.experiments.settings import load_hyperparams
from sb3_plume.experiments.training import build_model, make_training_env, split_hyperparams


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--method", default="surge-cast", choices=NAVIGATOR_METHODS)
    parser.add_argument("--config", type=Path, default=Path("zoo_configs/rtd3_recipe.yml"))
    parser.add_argument("--init", type=Path, default=None, help="start from this saved rtd3 model")
    parser.add_argument("--zeta-range", type=float, nargs=2, default=(2.0, 5.0), metavar=("LOW", "HIGH"))
    parser.add_argument("--random-source", action="store_true")
    parser.add_argument("--wind-angle-range", type=float, nargs=2, default=None, metavar=("LOW", "HIGH"))
    parser.add_argument("--iterations", type=int, default=6)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--batch-size", type=int, default=32)
    parser.add_argument("--expert-decay", type=float, default=0.5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    settings = DaggerSettings(args.iterations, args.episodes, args.steps, args.batch_size, args.expert_decay)
    settings.validate()
    # The config gives the task settings (and, without --init, the networks); DAgger steps one env.
    kwargs, env_kwargs, _ = split_hyperparams(load_hyperparams(args.config, "rtd3"))
    env_kwargs = {**env_kwargs, "zeta": float(args.zeta_range[0]), "zeta_range": tuple(args.zeta_range),
                  "random_source": bool(args.random_source)}
    if args.wind_angle_range is not None:
        env_kwargs["wind_angle_range"] = tuple(args.wind_angle_range)
    if args.init is not None:
        if args.init.suffix != ".zip" or not args.init.is_file():
            parser.error(f"--init {args.init}: needs a saved RecurrentTD3 model file (.zip); an export folder or "
                         "pretrained:NAME holds the policy alone, without the optimizer DAgger trains with")
        model = load_model("rtd3", str(args.init))
    else:
        model = build_model("rtd3", kwargs, make_training_env(args.zeta_range[0], args.seed, env_kwargs, 1),
                            args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    rounds = []

    def log(entry):
        entry["wall_s"] = round(time.perf_counter() - started, 1)
        rounds.append(entry)
        model.save(args.out / f"round{entry['round']}.zip")
        print(json.dumps(entry), flush=True)

    expert = NavigatorPolicy(build_navigator(args.method))
    dagger(model, expert, lambda: gym.make(PLUME_TRACKING_ID, **env_kwargs), settings, args.seed, log)
    model.save(args.out / "model.zip")
    record = {"command": "python scripts/dagger_navigator.py " + " ".join(sys.argv[1:]), "method": args.method,
              "config": str(args.config), "init": None if args.init is None else str(args.init),
              "env_kwargs": {k: list(v) if isinstance(v, tuple) else v for k, v in env_kwargs.items()},
              "settings": vars(settings), "seed": args.seed, "rounds": rounds,
              "wall_s": round(time.perf_counter() - started, 1)}
    (args.out / "dagger.json").write_text(json.dumps(record, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
