"""Per-step cost of the hand-coded navigators, and the wall time of 100 Table-protocol trials.

    python benchmarks/bench_navigators.py            # writes the "navigators" section of results/benchmarks.md
    python benchmarks/bench_navigators.py --methods bayesian --workers 1   # re-measures one row, keeps the rest

Targets: the Bayesian map <= 5 ms per step at 40 x 25 cells and 100 s of history on one core;
100 Table trials of any hand-coded method <= 2 minutes on this machine.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.report import RESULTS, write_section  # noqa: E402
from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate  # noqa: E402
from sb3_plume.experiments.policies import NAVIGATOR_METHODS, PolicySpec, build_navigator  # noqa: E402


def step_cost(method: str, steps: int = 300, **kwargs) -> float:
    """Mean CPU ms per ``heading`` call of ``method`` (navigator ``kwargs``) once 100 s of history has
    accumulated, single-threaded. CPU time of this process, not wall time, so that other jobs sharing the
    cores do not inflate it."""
    rng = np.random.default_rng(0)
    nav = build_navigator(method, **kwargs)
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
    start = time.process_time()
    for k in range(100, 100 + steps):
        nav.heading(sense(k))
    return (time.process_time() - start) / steps * 1e3


def previous_rows() -> dict[str, str]:
    """The table rows of the current "navigators" section by method, so a partial rerun keeps the others.

    Rows written before the workers and load columns existed get the section's worker count and "—".
    """
    text = RESULTS.read_text() if RESULTS.exists() else ""
    section = re.search(r"<!-- begin navigators -->.*?<!-- end navigators -->", text, re.S)
    if section is None:
        return {}
    old_workers = re.search(r"on (\d+) worker processes", section.group(0))
    rows = {}
    for line in re.findall(r"^\| [\w-]+ \| [\d.]+ \|.*\|$", section.group(0), re.M):
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 5:  # method, ms/step, wall, steps/s, success
            cells[3:3] = [old_workers.group(1) if old_workers else "—", "—"]
        rows[cells[0]] = "| " + " | ".join(cells) + " |"
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--zeta", type=float, default=5.0)
    parser.add_argument("--methods", nargs="+", default=list(NAVIGATOR_METHODS))
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    args = parser.parse_args()
    rows = previous_rows()
    workers = args.workers or os.cpu_count()
    for method in args.methods:
        load = os.getloadavg()[0]
        ms = step_cost(method)
        result = evaluate(PolicySpec(method), EvaluationConfig(episodes=args.trials, zeta=args.zeta, seed=1,
                                                                workers=workers, progress=False,
                                                                keep_trajectories=False))
        steps = sum(t.end_time for t in result.trials)
        rows[method] = (f"| {method} | {ms:.2f} | {result.wall_seconds:.1f} | {workers} | {load:.1f} | "
                        f"{steps / result.wall_seconds:.0f} | {result.successes}/{result.episodes} |")
        print(rows[method], flush=True)
    body = (
        f"Navigator cost per step (heading only, after 100 s of history, one process; CPU time, wall time "
        f"in rows without a load figure) and the wall time of "
        f"{args.trials} Table-protocol trials at zeta = {args.zeta:g} (start (80, -40), 400 s, seed 1) on the "
        f"given number of worker processes, plume simulation included; the load average of the "
        f"{os.cpu_count()}-core machine when the row was measured (rows may come from separate runs). "
        f"Targets: Bayesian <= 5 ms/step; 100 trials <= 120 s.\n\n"
        "| method | navigator ms/step | 100-trial wall (s) | workers | load before | env steps/s | success |\n"
        "|---|---|---|---|---|---|---|\n"
        + "\n".join(rows[m] for m in NAVIGATOR_METHODS if m in rows)
    )
    write_section("navigators", "Hand-coded navigators", body,
                  command="python benchmarks/bench_navigators.py " + shlex.join(sys.argv[1:]))


if __name__ == "__main__":
    main()
