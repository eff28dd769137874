"""Tune a hand-coded navigator's parameters on the validation protocol (random starts and sources).

    python research/scripts/tune_navigator.py --method surge-cast --param lost_time 1 2 3 --param first_cast 2 4 6 \
        [--zetas 2 5] [--wind-angles 0 -20] [--episodes 150] [--seed 20000] [--passes 2] [--source X Y] \
        [--out research/records/navigators/tuning_surge_cast_wall_margin.md]

Coordinate search: from the navigator's defaults, each parameter in turn takes each listed value with the
others held at the best so far, and keeps the best; ``--passes`` repeats the sweep. A setting's score is its
success summed over the cells minus ``--time-weight`` times the mean search time in s (default 0: time only
breaks ties) (cells: zeta x mean-wind angle, ``--episodes`` trials each, random start and source,
400 s, trial seeds from ``--seed``: disjoint from the Table's 0-99; ``--source`` fixes the source, random starts
stay), ties broken by the shortest mean search
time. Angles given in degrees are passed to the navigator in radians when the parameter's name ends in
``_deg`` (``cast_upwind_deg 20`` sets ``cast_upwind`` to 20 degrees). Nothing here reads the Table protocol.
Writes the Markdown table of every setting tried and a JSON beside it.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import time
from pathlib import Path

from sb3_plume.experiments.evaluation import TABLE_SECONDS as MAX_SECONDS
from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import NAVIGATOR_METHODS, PolicySpec, build_navigator


def navigator_kwargs(setting: dict[str, float]) -> dict[str, float]:
    """Constructor keywords of a setting (``*_deg`` parameters converted to radians)."""
    return {(k[:-4] if k.endswith("_deg") else k): (math.radians(v) if k.endswith("_deg") else v)
            for k, v in setting.items()}


def evaluate_setting(method: str, setting: dict[str, float], cells: list[tuple[float, float]], episodes: int,
                     seed: int, workers: int | None, source: tuple[float, float] | None = None) -> dict:
    """Successes and mean search time (s) per cell, and the setting's score."""
    spec = PolicySpec(method, kwargs=navigator_kwargs(setting))
    results = {}
    for zeta, angle in cells:
        wind = (math.cos(math.radians(angle)), math.sin(math.radians(angle)))
        config = EvaluationConfig(episodes=episodes, zeta=zeta, start=None, source=source, seed=seed, mean_wind=wind,
                                  workers=workers, progress=False, keep_trajectories=False)
        result = evaluate(spec, config)
        results[f"zeta {zeta:g}, wind {angle:+g}"] = {"successes": result.successes,
                                                      "mean_search_time": result.mean_search_time}
    # A cell without a success counts at the time limit, so failing a whole cell never looks fast.
    times = [c["mean_search_time"] if c["mean_search_time"] is not None else MAX_SECONDS for c in results.values()]
    return {"setting": dict(setting), "cells": results,
            "successes": sum(c["successes"] for c in results.values()),
            "mean_time": sum(times) / len(times)}


def better(a: dict, b: dict | None, time_weight: float = 0.0) -> bool:
    """A higher score (successes - time_weight * mean time), then a shorter mean time."""
    def key(e: dict) -> tuple[float, float]:
        return e["successes"] - time_weight * e["mean_time"], -e["mean_time"]
    return b is None or key(a) > key(b)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="surge-cast", choices=NAVIGATOR_METHODS)
    parser.add_argument("--param", nargs="+", action="append", required=True, metavar=("NAME", "VALUE"),
                        help="a parameter and the values to try (repeat the option per parameter)")
    parser.add_argument("--zetas", nargs="+", type=float, default=[2.0, 5.0])
    parser.add_argument("--wind-angles", nargs="+", type=float, default=[0.0])
    parser.add_argument("--episodes", type=int, default=150)
    parser.add_argument("--seed", type=int, default=30_000,
                        help="trial seeds (default 30000: disjoint from sb3_plume validate's 20000 and the Table's)")
    parser.add_argument("--passes", type=int, default=1)
    parser.add_argument("--time-weight", type=float, default=0.0,
                        help="successes one second of mean search time is worth in the score")
    parser.add_argument("--source", nargs=2, type=float, default=None, metavar=("X", "Y"),
                        help="a fixed source (m) instead of a random one per trial (random starts stay)")
    parser.add_argument("--start", nargs="+", default=[], metavar="NAME=VALUE",
                        help="starting values other than the navigator's defaults")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes {args.episodes}: needs at least 1 trial per cell")

    def number(text: str, where: str) -> float:
        try:
            value = float(text)
        except ValueError:
            parser.error(f"{where}: {text!r} is not a number")
        if not math.isfinite(value):
            parser.error(f"{where}: {text!r} must be finite")
        return value

    grid = {}
    for entry in args.param:
        if len(entry) < 2:
            parser.error(f"--param {entry[0]} needs at least one value")
        grid[entry[0]] = [number(v, f"--param {entry[0]}") for v in entry[1:]]
    current = {}
    for item in args.start:
        name, sep, value = item.partition("=")
        if not sep:
            parser.error(f"--start {item!r} must be NAME=VALUE")
        current[name] = number(value, f"--start {name}")
    # Every setting the search can reach must build, so a typo fails now and not an hour in.
    for name, values in grid.items():
        for value in values:
            try:
                build_navigator(args.method, **navigator_kwargs({**current, name: value}))
            except (TypeError, ValueError) as exc:
                parser.error(f"--param {name} {value:g}: {exc}")
    cells = [(z, a) for a in args.wind_angles for z in args.zetas]

    started = time.perf_counter()
    tried: dict[str, dict] = {}

    def run(setting: dict[str, float]) -> dict:
        key = json.dumps(setting, sort_keys=True)
        if key not in tried:
            tried[key] = evaluate_setting(args.method, setting, cells, args.episodes, args.seed, args.workers,
                                          None if args.source is None else tuple(args.source))
            entry = tried[key]
            print(f"{entry['successes']:4d}  {entry['mean_time']:6.1f} s  {setting}", flush=True)
        return tried[key]

    best = run(current)
    for _ in range(args.passes):
        for name, values in grid.items():
            for value in values:
                candidate = run({**best["setting"], name: value})
                if better(candidate, best, args.time_weight):
                    best = candidate
    wall = time.perf_counter() - started

    command = "python research/scripts/tune_navigator.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    names = list(tried.values())[0]["cells"].keys()

    def cell_text(cell: dict) -> str:
        time_text = "—" if cell["mean_search_time"] is None else format(cell["mean_search_time"], ".0f")
        return f"{cell['successes']}, {time_text} s"

    rows = [f"| {', '.join(f'{k}={v:g}' for k, v in e['setting'].items()) or 'defaults'} | "
            + " | ".join(cell_text(c) for c in e["cells"].values())
            + f" | {e['successes']} | {e['mean_time']:.1f} |" for e in tried.values()]
    positions = ("Random start and source per trial" if args.source is None else
                 f"Random start per trial, source fixed at ({args.source[0]:g}, {args.source[1]:g}) m")
    lines = [f"# Tuning {args.method} on the validation protocol", "", f"Command: `{command}`", "",
             f"{positions}, 400 s, {args.episodes} trials per cell, trial seeds from "
             f"{args.seed}; coordinate search ({args.passes} pass(es)), {wall / 60:.1f} min wall. Cells: "
             "successes, mean search time over successes.", "",
             "| setting | " + " | ".join(names) + " | successes | mean time (s) |",
             "|---|" + "---|" * (len(cells) + 2), *rows, "",
             f"Best: `{json.dumps(best['setting'], sort_keys=True)}` ({best['successes']} successes, "
             f"{best['mean_time']:.1f} s).", ""]
    args.out.write_text("\n".join(lines))
    args.out.with_suffix(".json").write_text(json.dumps({"command": command, "tried": list(tried.values()),
                                                         "best": best["setting"]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
