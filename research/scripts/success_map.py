"""Success rate over start positions at one turbulence: the learned agent next to a hand-coded method.

    python research/scripts/success_map.py --methods rtd3 infotaxis --zeta 5 --grid 5 --episodes 10 \
        [--model rtd3=pretrained:rtd3_plume] [--out results/success_map_zeta5.png]

Starts on a ``--grid`` x ``--grid`` lattice over the area (5 m inside the walls, at least 10 m from the
source), the Table's source (20, 0) and wind, 400-s trials, ``--episodes`` trials per start with trial
seeds from ``--seed``. Writes the PNG (one panel per method, success % per start) and a JSON beside it.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

import numpy as np

from sb3_plume import pretrained
from sb3_plume.experiments.evaluation import TABLE_SOURCE, EvaluationConfig, evaluate
from sb3_plume.experiments.policies import PolicySpec


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", default=["rtd3", "infotaxis"])
    parser.add_argument("--model", action="append", default=[], metavar="METHOD=PATH")
    parser.add_argument("--zeta", type=float, default=5.0)
    parser.add_argument("--grid", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=700)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("results/success_map_zeta5.png"))
    args = parser.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = dict(item.split("=", 1) for item in args.model)
    xs = np.linspace(5.0, 95.0, args.grid)
    ys = np.linspace(-45.0, 45.0, args.grid)
    starts = [(float(x), float(y)) for y in ys for x in xs if np.hypot(x - TABLE_SOURCE[0], y - TABLE_SOURCE[1]) >= 10]
    cells = []
    fig, axes = plt.subplots(1, len(args.methods), figsize=(4.6 * len(args.methods), 4.2), squeeze=False)
    for ax, method in zip(axes[0], args.methods, strict=True):
        path = models.get(method) or pretrained.default_for(method)  # None for navigators: no agent ships
        spec = PolicySpec(method, model_path=path)
        spec.validate()
        rates = np.full((len(ys), len(xs)), np.nan)
        for start in starts:
            config = EvaluationConfig(episodes=args.episodes, zeta=args.zeta, start=start, source=TABLE_SOURCE,
                                      seed=args.seed, workers=args.workers, progress=False, keep_trajectories=False)
            result = evaluate(spec, config, method=method)
            rates[int(np.argmin(abs(ys - start[1]))), int(np.argmin(abs(xs - start[0])))] = result.success_rate
            cells.append({"method": method, "model": path, "start": start, "successes": result.successes,
                          "episodes": result.episodes, "mean_search_time": result.mean_search_time})
            print(f"{method} start {start}: {result.successes}/{result.episodes}", flush=True)
        step = (xs[1] - xs[0]) / 2 if len(xs) > 1 else 5.0
        image = ax.imshow(100 * rates, origin="lower", vmin=0, vmax=100, cmap="viridis",
                          extent=(xs[0] - step, xs[-1] + step, ys[0] - step, ys[-1] + step))
        for (i, j), value in np.ndenumerate(rates):
            if np.isfinite(value):
                ax.text(xs[j], ys[i], f"{100 * value:.0f}", ha="center", va="center", fontsize=8,
                        color="white" if value < 0.6 else "black")
        ax.plot(*TABLE_SOURCE, "*", color="tab:red", ms=14)
        overall = np.nanmean(rates)
        ax.set_title(f"{method}: {100 * overall:.0f} % over {len(starts)} starts, zeta={args.zeta:g}", fontsize=10)
        ax.set_xlabel("start x (m)")
        ax.set_ylabel("start y (m)")
    fig.colorbar(image, ax=axes[0].tolist(), label="success (%)", shrink=0.85)
    fig.savefig(args.out, dpi=110, bbox_inches="tight")
    command = "python research/scripts/success_map.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    args.out.with_suffix(".json").write_text(json.dumps({"command": command, "zeta": args.zeta, "cells": cells},
                                                        indent=1))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
