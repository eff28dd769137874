"""How well a running average of the anemometer tells the mean wind's direction, by time constant and turbulence.

    python research/scripts/mean_wind_time_constant.py [--zetas 2 5 6] [--plumes 16] [--seed 0]

Senses the wind at one fixed random point per plume (mean wind (1, 0) m/s, so the true direction is 0) for 400 s
after the plume's warm-up, averages the vector readings with each time constant (0: the raw reading) and prints the
RMS direction error (deg) over 100-400 s. Chose ``MEAN_WIND_SECONDS`` of ``sb3_plume.envs.wrappers.wind_frame``.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from sb3_plume.simulator import PlumeConfig
from sb3_plume.simulator.plume import PlumeSimulator

TIME_CONSTANTS = (0.0, 5.0, 10.0, 20.0, 40.0, 80.0)


def direction_errors(zeta: float, plumes: int, seed: int) -> dict[float, float]:
    """RMS error (deg) of the averaged wind's direction for each of :data:`TIME_CONSTANTS` (s)."""
    sim = PlumeSimulator(PlumeConfig(zeta=zeta), n_envs=plumes)
    sim.reset([np.random.default_rng([seed, e]) for e in range(plumes)])
    points = np.random.default_rng(seed).uniform([10.0, -40.0], [90.0, 40.0], (plumes, 2))
    means: dict[float, np.ndarray] = {}
    squared: dict[float, list[np.ndarray]] = {tau: [] for tau in TIME_CONSTANTS}
    for second in range(400):
        sim.advance(1.0)
        _, wind = sim.sense(points)
        for tau in TIME_CONSTANTS:
            gain = 1.0 if tau == 0 else 1.0 - math.exp(-1.0 / tau)
            means[tau] = wind.copy() if tau not in means else means[tau] + gain * (wind - means[tau])
            if second >= 100:
                squared[tau].append(np.arctan2(means[tau][:, 1], means[tau][:, 0]) ** 2)
    return {tau: math.degrees(math.sqrt(float(np.mean(squared[tau])))) for tau in TIME_CONSTANTS}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--zetas", nargs="+", type=float, default=[2.0, 5.0, 6.0])
    parser.add_argument("--plumes", type=int, default=16)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print("| zeta | " + " | ".join(f"tau {tau:g} s" for tau in TIME_CONSTANTS) + " |")
    print("|---|" + "---|" * len(TIME_CONSTANTS))
    for zeta in args.zetas:
        errors = direction_errors(zeta, args.plumes, args.seed)
        print(f"| {zeta:g} | " + " | ".join(f"{errors[tau]:.1f}" for tau in TIME_CONSTANTS) + " |")


if __name__ == "__main__":
    main()
