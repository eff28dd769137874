"""Choose among trained agents on the validation protocol (random starts and sources), never the Table's.

    python scripts/validate_agents.py runs/recipe_seed0/stage4/model.zip runs/recipe_seed1/stage4/model.zip ... \
        [--method rtd3] [--zetas 2 5] [--wind-angles 0] [--episodes 100] [--seed 20000] [--out results/validation.md]

Each model runs ``--episodes`` trials per zeta with a random start and a random source per trial (the
env's rules), 400 s, trial seeds from ``--seed`` (disjoint from the Table seeds 0-99 and the probes'
10000+). ``--source X Y`` fixes the source (random starts stay). ``--wind-angles`` adds cells with the mean
wind U0 = (1, 0) m/s turned by those angles (degrees, counter-clockwise). The chosen agent is the one with
the highest success summed over the cells, then the lowest mean search time. Writes the Markdown table and a
JSON beside it.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
from pathlib import Path

from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import PolicySpec


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="+")
    parser.add_argument("--method", default="rtd3")
    parser.add_argument("--zetas", nargs="+", type=float, default=[2.0, 5.0])
    parser.add_argument("--wind-angles", nargs="+", type=float, default=[0.0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=20_000)
    parser.add_argument("--source", nargs=2, type=float, default=None, metavar=("X", "Y"),
                        help="a fixed source (m) instead of a random one per trial (random starts stay)")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("results/validation.md"))
    args = parser.parse_args()

    cell_keys = [(zeta, angle) for angle in args.wind_angles for zeta in args.zetas]

    def cell_name(zeta: float, angle: float) -> str:
        return f"zeta = {zeta:g}" + (f", wind {angle:+g} deg" if angle else "")

    rows, data = [], []
    for model in args.models:
        spec = PolicySpec(args.method, model_path=model)
        spec.validate()
        cells = {}
        for zeta, angle in cell_keys:
            wind = (math.cos(math.radians(angle)), math.sin(math.radians(angle)))
            config = EvaluationConfig(episodes=args.episodes, zeta=zeta, start=None,
                                      source=None if args.source is None else tuple(args.source), seed=args.seed,
                                      mean_wind=wind, workers=args.workers, progress=False, keep_trajectories=False)
            result = evaluate(spec, config, method=args.method)
            cells[cell_name(zeta, angle)] = {"successes": result.successes, "episodes": result.episodes,
                           "mean_search_time": result.mean_search_time, "diverged": result.diverged}
        data.append({"model": model, "cells": cells})
        shown = " | ".join(f"{c['successes']}/{c['episodes']}, "
                           f"{'—' if c['mean_search_time'] is None else format(c['mean_search_time'], '.0f')} s"
                           + (f" ({c['diverged']} diverged)" if c["diverged"] else "")
                           for c in cells.values())
        rows.append(f"| `{model}` | {shown} |")
        print(rows[-1], flush=True)

    def score(entry):
        cells = entry["cells"].values()
        times = [c["mean_search_time"] for c in cells if c["mean_search_time"] is not None]
        return (-sum(c["successes"] for c in cells), sum(times) / max(len(times), 1))

    best = min(data, key=score)
    command = "python scripts/validate_agents.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    header = " | ".join(cell_name(z, a) for z, a in cell_keys)
    positions = ("Random start and random source per trial" if args.source is None else
                 f"Random start per trial, source fixed at ({args.source[0]:g}, {args.source[1]:g}) m")
    lines = ["# Validation protocol (agent selection)", "", f"Command: `{command}`", "",
             f"{positions}, 400 s, {args.episodes} trials per cell, trial seeds from {args.seed}. Success and mean "
             "search time (s, over successes).", "",
             f"| model | {header} |", "|---|" + "---|" * len(cell_keys), *rows, "",
             f"Chosen (most successes over the cells, then the shortest mean time): `{best['model']}`.", ""]
    args.out.write_text("\n".join(lines))
    args.out.with_suffix(".json").write_text(json.dumps({"command": command, "models": data,
                                                         "chosen": best["model"]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
