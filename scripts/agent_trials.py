"""Every shipped agent's per-trial outcomes on the Table protocol, to show that a change keeps its behaviour.

Runs each agent in ``sb3_plume/pretrained`` on the Table trials (start (80, -40) m, source (20, 0) m, 400 s, trial
seed 1, 100 trials) at zeta 2 and 5 and writes one record per trial: outcome, search time, end time and a hash of the
trajectory. With ``--compare BEFORE.json`` it then lists every trial whose record differs from BEFORE's and exits
with 1 if any does. Trajectories depend on the CPU's arithmetic (fp32 kernels, bf16 where native), so before and
after must run on the same machine; the file records the CPU.

    python scripts/agent_trials.py --out before.json
    python scripts/agent_trials.py --out results/agent_trials.json --compare before.json
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import PolicySpec
from sb3_plume.experiments.provenance import cpu_name
from sb3_plume.pretrained import AGENT_METHODS as METHOD_OF  # the method that loads each shipped agent


def trial_records(name: str, zeta: float, episodes: int, seed: int, workers: int) -> list[dict]:
    config = EvaluationConfig(episodes=episodes, zeta=zeta, seed=seed, workers=workers, progress=False)
    result = evaluate(PolicySpec(METHOD_OF[name], model_path=f"pretrained:{name}"), config)
    return [{"trial": r.index, "outcome": r.outcome, "search_time": r.search_time, "end_time": r.end_time,
             "trajectory_sha1": hashlib.sha1(json.dumps(r.trajectory).encode()).hexdigest()[:16]}
            for r in result.trials]


def differences(before: dict, after: dict) -> list[str]:
    """One line per trial (or missing cell) whose record differs."""
    lines = []
    for key, records in after["cells"].items():
        old = before["cells"].get(key)
        if old is None:
            lines.append(f"{key}: not in the earlier file")
            continue
        lines += [f"{key} trial {new['trial']}: {was} -> {new}" for was, new in zip(old, records, strict=True)
                  if was != new]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="JSON file to write")
    parser.add_argument("--compare", help="an earlier output: list the trials that differ from it")
    parser.add_argument("--agents", nargs="+", default=sorted(METHOD_OF), choices=sorted(METHOD_OF))
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1, help="trial seed (1: the published Tables')")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    cells = {}
    for name in args.agents:
        for zeta in (2.0, 5.0):
            cells[f"{name} zeta={zeta:g}"] = records = trial_records(name, zeta, args.episodes, args.seed, args.workers)
            found = sum(r["outcome"] == "found" for r in records)
            print(f"{name} zeta={zeta:g}: {found}/{len(records)}", flush=True)
    output = {"command": "python scripts/agent_trials.py " + " ".join(argv if argv is not None else sys.argv[1:]),
              "cpu": cpu_name(), "seed": args.seed, "cells": cells}
    if args.compare:
        changed = differences(json.loads(Path(args.compare).read_text()), output)
        output["compared_with"] = {"file": Path(args.compare).name, "differing_trials": len(changed)}
        print("\n".join(changed) or f"every trial as in {args.compare}")
    Path(args.out).write_text(json.dumps(output, indent=1) + "\n")
    return 1 if args.compare and output["compared_with"]["differing_trials"] else 0


if __name__ == "__main__":
    sys.exit(main())
