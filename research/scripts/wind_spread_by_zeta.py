"""How well the observed spread of the wind direction (``observe_wind_spread``) tells the turbulence before a detection.

    python research/scripts/wind_spread_by_zeta.py [--zetas 2 3 5 6] [--episodes 100] [--seed 0] [--out FILE.md]

Rolls out the tuned surge-cast navigator (the residual agents' base) in the validation protocol's episodes (random
start and source, no pre-search) at each zeta and records the observed wind spread (rad) at 30, 60 and 120 s in the
episodes that have not yet detected odour then. Prints, per time, the median spread per zeta and the probability that
an episode at the lowest zeta reads a smaller spread than one at each other zeta (the area under the ROC curve: 0.5
says nothing, 1 separates them). Used in ``research/findings/rl_past_imitation.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from sb3_plume.envs.plume_tracking import PlumeTrackingEnv

TIMES = (30, 60, 120)
NAVIGATOR = {"method": "surge-cast",
             "kwargs": {"wall_margin": 6, "lost_time": 3, "overshoot_cast": 0.35, "first_cast_upwind": 0.5,
                        "max_casts": 8}}


def spreads_before_detection(zeta: float, episodes: int, seed: int) -> dict[int, list[float]]:
    """The observed wind spread at each of TIMES, over the episodes still running without a detection then."""
    env = PlumeTrackingEnv(zeta=zeta, max_episode_seconds=max(TIMES) + 1, zigzag_presearch=False, random_source=True,
                           observe_position=True, observe_wind_spread=True, residual_to=NAVIGATOR)
    found: dict[int, list[float]] = {t: [] for t in TIMES}
    for episode in range(episodes):
        obs, info = env.reset(seed=seed + episode)
        for step in range(1, max(TIMES) + 1):
            obs, _, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))  # the navigator alone
            if terminated or truncated or np.isfinite(info["time_since_detection"]):  # ended, or odour met
                break
            if step in found:
                found[step].append(float(obs[-2]))  # the spread; the navigator's action comes last
    return found


def auc(low: list[float], high: list[float]) -> float:
    """P(a draw from ``low`` < a draw from ``high``), ties counting half."""
    a, b = np.asarray(low)[:, None], np.asarray(high)[None, :]
    return float(np.mean(a < b) + 0.5 * np.mean(a == b))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--zetas", type=float, nargs="+", default=[2.0, 3.0, 5.0, 6.0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    spreads = {z: spreads_before_detection(z, args.episodes, args.seed) for z in args.zetas}
    low = args.zetas[0]
    lines = ["| time (s) | " + " | ".join(f"zeta = {z:g}: median (rad), episodes" for z in args.zetas)
             + " | " + " | ".join(f"AUC {low:g} vs {z:g}" for z in args.zetas[1:]) + " |",
             "|---" * (2 * len(args.zetas)) + "|"]
    for t in TIMES:
        cells = [f"{np.median(spreads[z][t]):.3f}, {len(spreads[z][t])}" if spreads[z][t] else "-, 0"
                 for z in args.zetas]
        aucs = [f"{auc(spreads[low][t], spreads[z][t]):.2f}" if spreads[low][t] and spreads[z][t] else "-"
                for z in args.zetas[1:]]
        lines.append(f"| {t} | " + " | ".join(cells) + " | " + " | ".join(aucs) + " |")
    table = "\n".join(lines)
    print(table)
    if args.out is not None:
        command = "python research/scripts/wind_spread_by_zeta.py " + " ".join(sys.argv[1:])
        args.out.write_text("# The observed wind spread before a first detection, by turbulence\n\n"
                            f"Command:\n\n    {command}\n\n" + __doc__.split("\n\n")[2].replace("\n", " ")
                            + "\n\n" + table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
