"""Learning probe: stage 1 of the curriculum (zeta = 2) on a few seeds, scored on a validation protocol.

    python research/scripts/learning_probe.py NAME --config research/configs/rtd3_recipe.yml --seeds 0 1 \
        [--episodes 1500] [--set key=value ...]

For each seed it trains with the same code as ``sb3_plume train --stage 1`` (``--set`` overrides
hyperparameters of the config, values parsed as YAML), then scores the final model on the
*validation* protocol — random starts and random sources, ``--val-episodes`` trials at zeta = 2 and
400 s, trial seeds 10_000 + seed — never on the Table protocol, which reports the shipped agents.
It writes ``research/records/rl_recipe/learning_probes/NAME_seedS.json`` with the training curve summary
(episodes and wall seconds until the 100-episode training success first reaches 50 % and 80 %, final last-100
success) and the validation result, and the resolved config as
``research/records/rl_recipe/learning_probes/configs/NAME.yml`` (so the probe reruns as it ran even after the
source config changes); ``research/scripts/probe_table.py`` turns those files into the ablation table of
``research/findings/rl_recipe.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch
import yaml

from sb3_plume.experiments.curriculum import run_training
from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import ModelPolicy
from sb3_plume.experiments.settings import EXPONENT_NUMBER, TrainSettings, algorithm_class, load_hyperparams
from sb3_plume.experiments.training import write_json

PROBE_DIR = Path("research/records/rl_recipe/learning_probes")


def first_reach(successes: np.ndarray, walls: np.ndarray, level: float, window: int = 100):
    """(episodes, wall s) when the rolling ``window``-episode success first reaches ``level``, or (None, None)."""
    if successes.size < window:
        return None, None
    rolling = np.convolve(successes, np.ones(window) / window, mode="valid")
    hits = np.flatnonzero(rolling >= level)
    if hits.size == 0:
        return None, None
    k = int(hits[0]) + window
    return k, float(walls[k - 1])


def parse_override(value: str):
    """A ``--set`` value as YAML, with ``3e-4`` a float (the string that ``load_hyperparams`` refuses in a file)."""
    parsed = yaml.safe_load(value)
    return float(parsed) if isinstance(parsed, str) and EXPONENT_NUMBER.fullmatch(parsed.strip()) else parsed


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name")
    parser.add_argument("--config", type=Path, required=True)
    parser.add_argument("--algo", default="rtd3")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--episodes", type=int, default=1500)
    parser.add_argument("--val-episodes", type=int, default=50)
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--runs", type=Path, default=Path("runs/probes"))
    args = parser.parse_args()
    torch.set_num_threads(1)

    hyperparams = load_hyperparams(args.config, args.algo)
    for item in args.overrides:
        key, _, value = item.partition("=")
        hyperparams[key] = parse_override(value)
    # The resolved config is committed with the results, so every probe can be rerun as it ran.
    config_path = PROBE_DIR / "configs" / f"{args.name}.yml"
    config_path.parent.mkdir(parents=True, exist_ok=True)
    config_path.write_text(yaml.safe_dump({"sb3_plume/PlumeTracking-v0": hyperparams}, sort_keys=False))
    load_hyperparams(config_path, args.algo)  # the overrides must be known keys

    PROBE_DIR.mkdir(parents=True, exist_ok=True)
    for seed in args.seeds:
        out = args.runs / f"{args.name}_seed{seed}"
        settings = TrainSettings(algo=args.algo, stage="1", config=config_path, episodes=args.episodes, seed=seed,
                                 output=out, checkpoint_every=0, eval_every=0, eval_episodes=0, progress=False)
        summary = run_training(settings)[0]
        log = json.loads((out / "stage1" / "episodes.json").read_text())["episodes"]
        successes = np.array([e["success"] for e in log], dtype=float)
        walls = np.array([e.get("wall", np.nan) for e in log], dtype=float)
        model = algorithm_class(args.algo).load(out / "stage1" / "model.zip", device="cpu")
        validation = evaluate(ModelPolicy(model), EvaluationConfig(
            episodes=args.val_episodes, zeta=2.0, start=None, source=None, seed=10_000 + seed, workers=1,
            progress=False, keep_trajectories=False), method=args.name)
        reach50, reach80 = first_reach(successes, walls, 0.5), first_reach(successes, walls, 0.8)
        record = {
            "name": args.name, "seed": seed, "algo": args.algo, "episodes": args.episodes,
            "command": "python research/scripts/learning_probe.py " + " ".join(sys.argv[1:]),
            "rerun": f"python research/scripts/learning_probe.py {args.name} --config {config_path} --seeds {seed} "
                     f"--episodes {args.episodes} --val-episodes {args.val_episodes}",
            "hyperparams": hyperparams,
            "wall_seconds": summary["wall_seconds"],
            "train_success_last100": summary["success_rate_last100"],
            "episodes_to_50": reach50[0], "wall_to_50": reach50[1],
            "episodes_to_80": reach80[0], "wall_to_80": reach80[1],
            "validation": {"zeta": 2.0, "episodes": args.val_episodes, "success_rate": validation.success_rate,
                           "mean_search_time": validation.mean_search_time},
        }
        write_json(PROBE_DIR / f"{args.name}_seed{seed}.json", record)
        print(json.dumps({k: v for k, v in record.items() if k not in {"hyperparams", "command"}}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
