"""Behaviour cloning alone: a RecurrentTD3 policy pretrained on a navigator's episodes, no environment step.

    python research/scripts/clone_navigator.py --out runs/clone_surge_cast_z5.zip [--method surge-cast] [--zeta 5]
        [--episodes 500] [--steps 3000] [--config research/configs/rtd3_recipe.yml] [--seed 0]

Collects ``--episodes`` episodes of the navigator in the training env of ``--config`` at ``--zeta`` (the
agent's observations, zigzag pre-search and rewards), then runs ``--steps`` updates of
``RecurrentTD3.pretrain_on_demonstrations`` on them with a dominant cloning term (``bc_weight`` 10), and
saves the model. It measures how much of a navigator the recipe's networks can copy from its episodes
(research/findings/imitation.md); evaluate the result with ``sb3_plume evaluate --method dagger --model OUT``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import torch

from sb3_plume.experiments.settings import load_hyperparams
from sb3_plume.experiments.training import build_model, make_training_env, split_hyperparams
from sb3_plume.imitation.demonstrations import collect_demonstrations


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--method", default="surge-cast")
    parser.add_argument("--zeta", type=float, default=5.0)
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--config", type=Path, default=Path("research/configs/rtd3_recipe.yml"))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    kwargs, env_kwargs, n_envs = split_hyperparams(load_hyperparams(args.config, "rtd3"))
    kwargs.update(demonstration_fraction=1.0, bc_weight=10.0)
    model = build_model("rtd3", kwargs, make_training_env(args.zeta, args.seed, env_kwargs, n_envs), args.seed)
    started = time.perf_counter()
    demos, stats = collect_demonstrations(args.method, args.episodes, args.seed, {**env_kwargs, "zeta": args.zeta})
    model.add_demonstrations(demos)
    print(f"{stats['kept']} episodes of {args.method} ({stats['successes']} found the source), "
          f"{stats['transitions']} transitions, {time.perf_counter() - started:.0f} s")
    model.pretrain_on_demonstrations(args.steps)
    loss = model.logger.name_to_value.get("train/bc_loss", float("nan"))
    print(f"mean cloning loss over the {args.steps} updates {loss:.4f}, {time.perf_counter() - started:.0f} s in all")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    model.save(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
