"""Two recipes on the Table protocol, trial by trial: successes and mean search time, from `sb3_plume evaluate --json`.

    python research/scripts/compare_tables.py A0.json,A1.json,A2.json B0.json,B1.json,B2.json

Each side is one JSON per seed of a recipe, all on the same trials (the same --zeta, --seed and --episodes). Per trial
the successes are summed over a side's seeds and paired with the other side's (sb3_plume.experiments.aggregate); the
mean search time is over a side's successful trials, pooled over its seeds, and its difference gets a percentile
bootstrap interval that resamples the trials (a trial keeps its outcome under every seed of both sides). Also
printed: how many successes took over 150 s, the slow trials that pull a Table's mean time up.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sb3_plume.experiments.aggregate import BOOTSTRAP_RESAMPLES, paired_difference

SLOW_SECONDS = 150.0


def read_side(paths: str) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Per seed and trial: success (bool) and search time (NaN where it failed), and the trial seeds."""
    runs = [json.loads(Path(p).read_text()) for p in paths.split(",")]
    trial_seeds = [t["seed"] for t in runs[0]["trials"]]
    for path, run in zip(paths.split(","), runs, strict=True):
        if [t["seed"] for t in run["trials"]] != trial_seeds:
            raise SystemExit(f"{path}: its trials are not those of {paths.split(',')[0]} (other trial seeds)")
    success = np.array([[t["success"] for t in run["trials"]] for run in runs], dtype=bool)
    times = np.array([[t["search_time"] if t["success"] else np.nan for t in run["trials"]] for run in runs])
    return success, times, trial_seeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first", help="comma-separated Table JSONs of recipe A (one per seed)")
    parser.add_argument("second", help="comma-separated Table JSONs of recipe B, on the same trials")
    args = parser.parse_args()
    success_a, times_a, seeds_a = read_side(args.first)
    success_b, times_b, seeds_b = read_side(args.second)
    if seeds_a != seeds_b:
        raise SystemExit("the two sides ran different trials (other --seed, --episodes or --zeta)")
    difference, low, high = paired_difference(success_a.sum(axis=0), success_b.sum(axis=0))
    print(f"successes: {success_a.sum()} of {success_a.size} - {success_b.sum()} of {success_b.size} = "
          f"{difference:+.0f} (95 % paired bootstrap interval {low:+.0f} to {high:+.0f})")
    trials = success_a.shape[1]
    rng = np.random.default_rng(0)
    resampled = []
    for _ in range(BOOTSTRAP_RESAMPLES):
        pick = rng.integers(0, trials, trials)
        resampled.append(np.nanmean(times_a[:, pick]) - np.nanmean(times_b[:, pick]))
    low_t, high_t = np.percentile(resampled, [2.5, 97.5])
    mean_a, mean_b = np.nanmean(times_a), np.nanmean(times_b)
    print(f"mean search time over successes: {mean_a:.1f} s - {mean_b:.1f} s = {mean_a - mean_b:+.1f} s "
          f"(95 % bootstrap interval over the trials {low_t:+.1f} to {high_t:+.1f})")
    print(f"successes over {SLOW_SECONDS:.0f} s: {int((times_a > SLOW_SECONDS).sum())} and "
          f"{int((times_b > SLOW_SECONDS).sum())}")


if __name__ == "__main__":
    main()
