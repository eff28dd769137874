"""Every shipped agent and hand-coded method on conditions the paper did not test, in one results file.

    python research/scripts/beyond_paper.py [--episodes 50] [--methods rtd3 surge-cast infotaxis moth] \
        [--model dagger=pretrained:rtd3_dagger_plume] [--workers 2] [--seed 500]

Conditions (``CONDITIONS``): the Table start and source at other turbulence (zeta 3, 4, 6, 7), random
starts and sources at zeta 2, 5 and 6, other fixed starts and sources, mean winds turned by 30 and
-45 degrees (random starts and sources, so that the plume stays in the area), and mean winds of 0.5 and
2 m/s instead of 1 on the Table positions. 400-s trials, trial seeds
from ``--seed`` (not the seeds of ``sb3_plume tables``). Writes ``results/beyond_paper.md`` and ``.json``.
``--keep JSON`` keeps an earlier file's cells of the methods this run does not evaluate (same trials), marked [k]
with the command that made them: a new agent is measured without rerunning every navigator.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
from pathlib import Path

from sb3_plume import pretrained
from sb3_plume.experiments.evaluation import TABLE_SOURCE, TABLE_START, EvaluationConfig, evaluate
from sb3_plume.experiments.policies import PolicySpec


def turned(degrees: float, speed: float = 1.0) -> tuple[float, float]:
    """A mean wind of ``speed`` m/s blowing ``degrees`` counter-clockwise from +x."""
    return (round(speed * math.cos(math.radians(degrees)), 6), round(speed * math.sin(math.radians(degrees)), 6))


#: name -> EvaluationConfig keyword arguments (start/source None = random per trial).
CONDITIONS: dict[str, dict] = {
    **{f"Table positions, zeta={z:g}": dict(zeta=z, start=TABLE_START, source=TABLE_SOURCE)
       for z in (3.0, 4.0, 6.0, 7.0)},
    **{f"random start and source, zeta={z:g}": dict(zeta=z, start=None, source=None) for z in (2.0, 5.0, 6.0)},
    "start (80, 40), source (20, 0), zeta=5": dict(zeta=5.0, start=(80.0, 40.0), source=(20.0, 0.0)),
    "start (90, 0), source (40, 20), zeta=5": dict(zeta=5.0, start=(90.0, 0.0), source=(40.0, 20.0)),
    "start (60, -30), source (10, -30), zeta=5": dict(zeta=5.0, start=(60.0, -30.0), source=(10.0, -30.0)),
    "wind turned +30 deg, random start and source, zeta=5": dict(zeta=5.0, start=None, source=None,
                                                                  mean_wind=turned(30.0)),
    "wind turned -45 deg, random start and source, zeta=5": dict(zeta=5.0, start=None, source=None,
                                                                  mean_wind=turned(-45.0)),
    # Every method was built and trained at U0 = 1 m/s; the plume's width and the time a filament takes to
    # reach the robot both scale with the wind speed.
    **{f"wind {u:g} m/s, Table positions, zeta=5": dict(zeta=5.0, start=TABLE_START, source=TABLE_SOURCE,
                                                        mean_wind=turned(0.0, u)) for u in (0.5, 2.0)},
}


def cell_row(entry: dict, kept: bool) -> str:
    """The markdown row of one (condition, method) cell."""
    mean = "—" if entry["mean_search_time"] is None else \
        f"{entry['mean_search_time']:.0f} ± {entry['std_search_time']:.0f}"
    # A trial whose simulated plume diverged is a failure the method did not cause: say so in the cell.
    diverged = f" ({entry['diverged']} diverged)" if entry["diverged"] else ""
    method = entry["method"] + (" [k]" if kept else "")
    success = f"{entry['successes']}/{entry['episodes']}{diverged}"
    return f"| {entry['condition']} | {method} | {success} | {mean} |"


def load_kept(path: Path, methods: list[str], conditions: list[str], episodes: int, seed: int) -> tuple[list, str]:
    """The cells of ``path`` (a JSON of this script) for methods not in ``methods``, and its command."""
    earlier = json.loads(path.read_text())
    cells = [c for c in earlier["cells"] if c["method"] not in methods and c["condition"] in conditions]
    for cell in cells:
        if cell["episodes"] != episodes or cell.get("seed", seed) != seed:
            raise SystemExit(f"--keep {path}: the cell {cell['condition']!r} / {cell['method']} has "
                             f"{cell['episodes']} trials from seed {cell.get('seed', seed)}; this run uses "
                             f"{episodes} from seed {seed}")
    return cells, earlier["command"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", default=["rtd3", "surge-cast", "infotaxis", "moth"])
    parser.add_argument("--model", action="append", default=[], metavar="METHOD=PATH",
                        help="model of a learned method (default: its shipped agent)")
    parser.add_argument("--conditions", nargs="+", default=list(CONDITIONS), help="names of CONDITIONS")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--seed", type=int, default=500)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("results/beyond_paper.md"))
    parser.add_argument("--keep", type=Path, default=None, metavar="JSON",
                        help="keep the cells of an earlier JSON of this script for methods not in --methods")
    args = parser.parse_args()
    kept, kept_command = load_kept(args.keep, args.methods, args.conditions, args.episodes, args.seed) \
        if args.keep else ([], None)

    models = dict(item.split("=", 1) for item in args.model)
    specs = {}
    for method in args.methods:
        path = models.get(method) or pretrained.default_for(method)  # None for navigators: no agent ships
        specs[method] = PolicySpec(method, model_path=path)
        specs[method].validate()
    data = []
    for condition in args.conditions:
        settings = CONDITIONS[condition]
        for method, spec in specs.items():
            config = EvaluationConfig(episodes=args.episodes, seed=args.seed, workers=args.workers, progress=False,
                                      keep_trajectories=False, **settings)
            result = evaluate(spec, config, method=method)
            entry = {"condition": condition, "method": method, "model": spec.model_path, **settings,
                     "episodes": result.episodes, "seed": args.seed, "successes": result.successes,
                     "success_rate": result.success_rate, "mean_search_time": result.mean_search_time,
                     "std_search_time": result.std_search_time, "diverged": result.diverged}
            data.append(entry)
            print(cell_row(entry, kept=False), flush=True)
    # Per condition, the evaluated methods first, then the kept ones in their earlier order; kept cells carry the
    # command that made them, so a file kept twice still names its source.
    cells = [(c, False) for c in data] + [({**c, "command": c.get("command", kept_command)}, True) for c in kept]
    order = {condition: i for i, condition in enumerate(args.conditions)}
    cells.sort(key=lambda item: order[item[0]["condition"]])
    rows = [cell_row(cell, was_kept) for cell, was_kept in cells]
    command = "python research/scripts/beyond_paper.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    kept_agents = {c["method"]: c["model"] for c in kept if c.get("model")}
    agents = ", ".join([*(f"{m}: `{s.model_path}`" for m, s in specs.items() if s.model_path),
                        *(f"{m} [k]: `{path}`" for m, path in kept_agents.items())])
    kept_note = [f"Rows marked [k] were kept from an earlier run with the same trials (`--keep`): "
                 f"`{kept_command}`.", ""] if kept else []
    lines = ["# Beyond the paper: other turbulence, positions and wind directions", "", f"Command: `{command}`", "",
             *kept_note,
             f"Learned agents: {agents or 'none'}. {args.episodes} trials per cell, 400 s each, trial seeds from "
             f"{args.seed}; search time (s) = mean ± std over successful trials, zigzag pre-search included.", "",
             "| condition | method | success | search time (s) |", "|---|---|---|---|", *rows, ""]
    args.out.write_text("\n".join(lines))
    args.out.with_suffix(".json").write_text(json.dumps({"command": command, "cells": [c for c, _ in cells]},
                                                        indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
