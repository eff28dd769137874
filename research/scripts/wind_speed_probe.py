"""How fast the simulated wind gets at high turbulence: the largest |u| + |v| on the grid over a trial.

    python research/scripts/wind_speed_probe.py [--zetas 6 6.5 7] [--angles 0 20] [--runs 64] [--seconds 400]

For each zeta and mean-wind angle (degrees, U0 = 1 m/s), ``--runs`` independent plumes (``PlumeSimulator``
alone, no robot; seeds [7, k]) are advanced ``--seconds`` s, and the peak of the wind scheme's reported speed is
recorded per run. Prints, per cell, how many runs passed 15 and 30 m/s, the largest peak, and how many ended in
``PlumeInstabilityError`` (speed past min(dx, dy) / dt = 50 m/s). docs/simulator.md reads it.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from sb3_plume.simulator import PlumeConfig, PlumeInstabilityError, PlumeSimulator


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--zetas", nargs="+", type=float, default=[6.0, 6.5, 7.0])
    parser.add_argument("--angles", nargs="+", type=float, default=[0.0, 20.0])
    parser.add_argument("--runs", type=int, default=64)
    parser.add_argument("--seconds", type=int, default=400)
    args = parser.parse_args()
    print("| zeta | wind angle (deg) | runs | peak > 15 m/s | peak > 30 m/s | largest peak (m/s) | diverged |")
    print("|---|---|---|---|---|---|---|")
    for zeta in args.zetas:
        for angle in args.angles:
            config = PlumeConfig(zeta=zeta, mean_wind=(math.cos(math.radians(angle)), math.sin(math.radians(angle))))
            peaks, diverged = [], 0
            for k in range(args.runs):  # one plume per simulator: a divergence ends that run only
                sim = PlumeSimulator(config, n_envs=1)
                sim.reset([np.random.default_rng([7, k])])
                peak = 0.0
                try:
                    for _ in range(args.seconds):
                        sim.advance(1.0)
                        peak = max(peak, float(sim._speed_max[0]))
                except PlumeInstabilityError:
                    diverged += 1
                    continue
                peaks.append(peak)
            peaks_arr = np.array(peaks)
            print(f"| {zeta:g} | {angle:g} | {args.runs} | {(peaks_arr > 15).sum()} | {(peaks_arr > 30).sum()} | "
                  f"{peaks_arr.max():.1f} | {diverged} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
