"""How trials ended, from ``sb3_plume evaluate --json`` files: outcomes, exits by wall, time after first detection.

    python research/scripts/trial_outcomes.py RESULT.json [RESULT.json ...] [--x-range 0 100] [--y-range -50 50]
    python research/scripts/trial_outcomes.py A.json --versus B.json   # the same trials of two methods, side by side
    python research/scripts/trial_outcomes.py A.json --positions-at 10 20 30 40  # robots' places at 10-40 s
    python research/scripts/trial_outcomes.py A.json --failures  # each failed trial: closest approach, upwind reach

Per file: successes; the outcomes (found, timeout, left_area); the trials that never detected odour; which wall each
exit crossed, and the exits' median first detection, end time and last heading; and, over the successful trials, the
mean time of the first detection, the straight-line distance (m) from the robot's position then to the source and
the mean time (s) from then to the source; over the timeouts, the mean closest approach to the source and the mean
distance at the end (m): a robot that came within a few metres and timed out lost the plume by the source, one that
never came close lost it on the way.
The files need their trajectories (do not pass ``--no-trajectories``). With ``--versus B.json`` (the same command
with another method: the same trial seeds) it also counts the trials by (outcome in A, outcome in B). With
``--positions-at T...`` it adds the mean position (m) of the robots T s after their start and their mean distance
(m) to the source then (a trial that ended before T counts where it ended): which way a search goes first. With
``--failures`` it lists every failed trial: its outcome, first detection (s), closest approach to the source (m),
where and when, the smallest x reached after it (how far upwind it went on, with the wind along +x) and where it
ended. Used in ``research/findings/rl_past_imitation.md``.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

import numpy as np


def exit_wall(position, x_range, y_range) -> str:
    """The wall a position outside the area lies beyond (x = x0, x = x1, y = y0 or y = y1)."""
    x, y = position
    (x0, x1), (y0, y1) = x_range, y_range
    if x < x0:
        return f"x = {x0:g}"
    if x > x1:
        return f"x = {x1:g}"
    return f"y = {y0:g}" if y < y0 else f"y = {y1:g}"


def positions_at(trials: list[dict], seconds: list[float]) -> dict[str, list[float]]:
    """Per time T (s): the robots' mean (x, y) and mean distance to the source T s after the start (the last point of a
    trial that ended sooner); one trajectory point per 1-s step."""
    out = {}
    sources = np.array([t["source"] for t in trials])
    for t_s in seconds:
        points = np.array([t["trajectory"][min(int(round(t_s)), len(t["trajectory"]) - 1)] for t in trials])
        x, y = points.mean(axis=0)
        distance = np.hypot(*(points - sources).T).mean()
        out[f"{t_s:g} s: mean x, y, distance to source (m)"] = [round(float(v), 1) for v in (x, y, distance)]
    return out


def distances_to_source(trial: dict) -> np.ndarray:
    """The robot's distance (m) to the source at every trajectory point (one per 1-s step)."""
    return np.hypot(*(np.asarray(trial["trajectory"], dtype=float) - np.asarray(trial["source"])).T)


def exit_medians(exits: list[dict]) -> list[float | None] | None:
    """Over the trials that left the area: the medians of the first detection (None if fewer than half detected),
    of the end time and of the heading of the last 15 s of the path (deg from +x: which way they were going)."""
    if not exits:
        return None
    detections = sorted(t["first_detection_time"] for t in exits if t["first_detection_time"] is not None)
    headings = []
    for t in exits:
        path = np.asarray(t["trajectory"], dtype=float)
        step = path[-1] - path[max(len(path) - 16, 0)]
        headings.append(np.degrees(np.arctan2(step[1], step[0])))
    detection = float(np.median(detections)) if 2 * len(detections) >= len(exits) else None
    return [detection, float(np.median([t["end_time"] for t in exits])), round(float(np.median(headings)), 1)]


def summarise(result: dict, x_range, y_range, seconds: list[float] = ()) -> dict:
    trials = result["trials"]
    if any(t.get("trajectory") is None for t in trials):
        raise ValueError("the file has no trajectories: rerun sb3_plume evaluate without --no-trajectories")
    after = []
    for t in trials:
        if t["success"] and t["first_detection_time"] is not None:
            path = np.asarray(t["trajectory"])
            k = min(int(round(t["first_detection_time"])), len(path) - 1)  # one trajectory point per 1-s step
            distance = float(np.hypot(*(path[k] - np.asarray(t["source"]))))
            after.append((t["first_detection_time"], distance, t["search_time"] - t["first_detection_time"]))
    timeouts = [distances_to_source(t) for t in trials if t["outcome"] == "timeout"]
    exits = [t for t in trials if t["outcome"] == "left_area"]
    return {
        "successes": f"{result['successes']}/{result['episodes']}",
        "outcomes": dict(Counter(t["outcome"] for t in trials)),
        "never detected": sum(t["first_detection_time"] is None for t in trials),
        "exits by wall": dict(Counter(exit_wall(t["trajectory"][-1], x_range, y_range) for t in exits)),
        "exits: median first detection (s), end time (s), heading over the last 15 s (deg)": exit_medians(exits),
        "successes: mean first detection (s), distance then (m), time after (s)":
            [round(float(v), 1) for v in np.mean(after, axis=0)] if after else None,
        "timeouts: mean closest approach, distance at the end (m)":
            [round(float(np.mean([d.min() for d in timeouts])), 1), round(float(np.mean([d[-1] for d in timeouts])), 1)]
            if timeouts else None,
        **positions_at(trials, list(seconds)),
    }


def failures(result: dict) -> list[str]:
    """One line per failed trial: outcome, first detection, closest approach (distance, position, time), the smallest x
    reached after it and the end position (one trajectory point per 1-s step)."""
    lines = []
    for t in result["trials"]:
        if t["success"]:
            continue
        path, distance = np.asarray(t["trajectory"], dtype=float), distances_to_source(t)
        k = int(distance.argmin())
        detection = "never" if t["first_detection_time"] is None else f"{t['first_detection_time']:g} s"
        lines.append(f"{t['outcome']}, detected {detection}: closest {distance[k]:.1f} m at ({path[k, 0]:.0f}, "
                     f"{path[k, 1]:.0f}) after {k} s, then x down to {path[k:, 0].min():.0f}; "
                     f"ended at ({path[-1, 0]:.0f}, {path[-1, 1]:.0f})")
    return lines


def versus(a: dict, b: dict) -> dict[tuple[str, str], tuple[int, int]]:
    """(outcome in ``a``, outcome in ``b``) -> (trials, of them the trials in which ``a`` never detected odour); the
    two results must hold the same trial seeds."""
    seeds_a, seeds_b = [t["seed"] for t in a["trials"]], [t["seed"] for t in b["trials"]]
    if seeds_a != seeds_b:
        raise ValueError("the two files hold different trials: run both with the same --episodes and --seed")
    pairs = list(zip(a["trials"], b["trials"], strict=True))
    counts = Counter((ta["outcome"], tb["outcome"]) for ta, tb in pairs)
    undetected = Counter((ta["outcome"], tb["outcome"]) for ta, tb in pairs if ta["first_detection_time"] is None)
    return {key: (n, undetected[key]) for key, n in counts.items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", type=Path, nargs="+")
    parser.add_argument("--x-range", type=float, nargs=2, default=(0.0, 100.0), metavar=("X0", "X1"))
    parser.add_argument("--y-range", type=float, nargs=2, default=(-50.0, 50.0), metavar=("Y0", "Y1"))
    parser.add_argument("--versus", type=Path, help="a second result on the same trials: cross-tabulate outcomes")
    parser.add_argument("--positions-at", type=float, nargs="+", default=[], metavar="T",
                        help="also the robots' mean position and distance to the source T s after the start")
    parser.add_argument("--failures", action="store_true", help="also list every failed trial (see above)")
    args = parser.parse_args()
    if any(not (0 <= t < 1e6) for t in args.positions_at):
        parser.error(f"--positions-at {args.positions_at}: times must be seconds in [0, 1e6)")
    if args.versus is not None:
        if len(args.files) != 1:
            parser.error("--versus compares one file with one other")
        try:
            pairs = versus(json.loads(args.files[0].read_text()), json.loads(args.versus.read_text()))
        except (OSError, ValueError, KeyError) as exc:
            parser.error(str(exc))
        print(f"outcome in {args.files[0]} | outcome in {args.versus} | trials | of them never detected in the first")
        for (a, b), (n, undetected) in sorted(pairs.items(), key=lambda item: -item[1][0]):
            print(f"{a} | {b} | {n} | {undetected}")
    for path in args.files:
        try:
            result = json.loads(path.read_text())
            summary = summarise(result, args.x_range, args.y_range, args.positions_at)
        except (OSError, ValueError, KeyError) as exc:
            parser.error(f"{path}: {exc}")
        print(path)
        for key, value in summary.items():
            print(f"  {key}: {value}")
        if args.failures:
            for line in failures(result):
                print(f"    {line}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
