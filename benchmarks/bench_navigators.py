"""Per-step cost of the hand-coded navigators, and the wall time of 100 Table-protocol trials.

    python benchmarks/bench_navigators.py            # writes the "navigators" section of results/benchmarks.md

Targets (issue 4): the Bayesian map <= 5 ms per step at 40 x 25 cells and 100 s of history on one core;
100 Table trials of any hand-coded method <= 2 minutes on this machine.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.report import write_section  # noqa: E402
from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate  # noqa: E402
from sb3_plume.experiments.policies import NAVIGATOR_METHODS, PolicySpec, build_navigator  # noqa: E402


def step_cost(method: str, steps: int = 300) -> float:
    """Mean ms per ``heading`` call of ``method`` once 100 s of history has accumulated (one core)."""
    rng = np.random.default_rng(0)
    nav = build_navigator(method)
    info = {"position": np.array([60.0, -10.0]), "heading": 0.0, "wind": np.array([1.0, 0.1]),
            "concentration": 0.0, "detected": False, "time": 0.0, "time_since_detection": np.inf,
            "presearch_seconds": 0.0}
    nav.reset(info)

    def sense(k: int) -> dict:
        detected = bool(rng.random() < 0.2)
        pos = np.array([60.0 - (0.1 * k) % 30, -10.0 + 5 * np.sin(k / 7)])
        return dict(info, position=pos, detected=detected, time=float(k), time_since_detection=0.0 if detected else 3.0,
                    wind=np.array([1.0, 0.2 * np.sin(k / 13)]))

    for k in range(100):  # fill the flow history
        nav.heading(sense(k))
    start = time.perf_counter()
    for k in range(100, 100 + steps):
        nav.heading(sense(k))
    return (time.perf_counter() - start) / steps * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--zeta", type=float, default=5.0)
    parser.add_argument("--methods", nargs="+", default=list(NAVIGATOR_METHODS))
    args = parser.parse_args()
    rows = []
    for method in args.methods:
        ms = step_cost(method)
        result = evaluate(PolicySpec(method), EvaluationConfig(episodes=args.trials, zeta=args.zeta, seed=1,
                                                                progress=False, keep_trajectories=False))
        steps = sum(t.end_time for t in result.trials)
        rows.append(f"| {method} | {ms:.2f} | {result.wall_seconds:.1f} | {steps / result.wall_seconds:.0f} | "
                    f"{result.successes}/{result.episodes} |")
        print(rows[-1], flush=True)
    body = (
        f"Navigator cost per step (heading only, after 100 s of history, one process) and the wall time of "
        f"{args.trials} Table-protocol trials at zeta = {args.zeta:g} (start (80, -40), 400 s) on "
        f"{os.cpu_count()} worker processes, plume simulation included. Targets: Bayesian <= 5 ms/step; "
        f"100 trials <= 120 s.\n\n"
        "| method | navigator ms/step | 100-trial wall (s) | env steps/s | success |\n|---|---|---|---|---|\n"
        + "\n".join(rows)
    )
    write_section("navigators", "Hand-coded navigators", body, command="python benchmarks/bench_navigators.py")


if __name__ == "__main__":
    main()
