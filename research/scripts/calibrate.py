"""Check the simulator's calibration: Table-protocol success rates of the hand-coded baselines vs zeta.

Runs ``sb3_plume.experiments.evaluation`` for each method and zeta (start (80, -40), source (20, 0),
U0 (1, 0), 400 s) and writes ``results/calibration.json`` (every run's summary, no trajectories) and
``results/calibration.md`` (the table quoted in ``docs/calibration.md``). Runs already in the JSON for
the same method, zeta, episodes and seed are kept unless ``--force``, so methods can be added one by one.

    python research/scripts/calibrate.py --methods moth bayesian --zetas 2 3 4 5 6 --episodes 100 --seed 2024
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import NAVIGATOR_METHODS, PolicySpec
from sb3_plume.simulator import PlumeConfig

RESULTS = Path(__file__).resolve().parents[2] / "results"
#: The paper's Tables I-II: (successes out of 100, mean, std of the search time in s).
PAPER = {("moth", 2.0): (100, 133.16, 50.54), ("moth", 5.0): (59, 287.37, 112.22),
         ("bayesian", 2.0): (100, 147.25, 30.80), ("bayesian", 5.0): (88, 190.02, 91.87)}


def run_key(run: dict) -> tuple:
    return run["method"], float(run["zeta"]), int(run["episodes"]), int(run["seed"])


def markdown(runs: list[dict], command: str) -> str:
    cfg = PlumeConfig()
    lines = [
        "# Calibration: hand-coded baselines under the Table protocol",
        "",
        f"Command: `{command}`",
        "",
        f"Simulator defaults: boundary noise {cfg.boundary_noise}, G(zeta) = {cfg.meander_gain_coefficient} "
        f"zeta^{cfg.meander_gain_exponent}, filter (a, b) = ({cfg.meander_a}, {cfg.meander_b}), "
        f"K = {cfg.diffusivity} m^2/s, filament sigma = {cfg.dispersion} m/sqrt(s), threshold 100.",
        "Protocol: start (80, -40) m, source (20, 0) m, U0 (1, 0) m/s, T = 400 s; search time = env time at "
        "success (pre-search included), mean +- std (ddof=0) over successful trials.",
        "",
        "| method | zeta | success | search time (s) | paper success | paper time (s) | trials | seed | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for run in sorted(runs, key=lambda r: (r["method"], r["zeta"])):
        paper = PAPER.get((run["method"], float(run["zeta"])))
        t = "—" if run["mean_search_time"] is None else f"{run['mean_search_time']:.1f} ± {run['std_search_time']:.1f}"
        p_s, p_t = ("—", "—") if paper is None else (f"{paper[0]}/100", f"{paper[1]:.1f} ± {paper[2]:.1f}")
        lines.append(f"| {run['method']} | {run['zeta']:g} | {run['successes']}/{run['episodes']} | {t} | {p_s} | "
                     f"{p_t} | {run['episodes']} | {run['seed']} | {run['wall_seconds']:.0f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", default=["moth", "bayesian"], choices=NAVIGATOR_METHODS)
    parser.add_argument("--zetas", nargs="+", type=float, default=[2.0, 3.0, 4.0, 5.0, 6.0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=2024)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=RESULTS / "calibration")
    parser.add_argument("--force", action="store_true", help="rerun runs already in the JSON")
    args = parser.parse_args()
    json_path, md_path = args.out.with_suffix(".json"), args.out.with_suffix(".md")
    runs = {run_key(r): r for r in json.loads(json_path.read_text())["runs"]} if json_path.exists() else {}
    for method in args.methods:
        for zeta in args.zetas:
            key = (method, float(zeta), args.episodes, args.seed)
            if key in runs and not args.force:
                continue
            config = EvaluationConfig(episodes=args.episodes, zeta=zeta, seed=args.seed, workers=args.workers,
                                      keep_trajectories=False)
            result = evaluate(PolicySpec(method), config)
            print(result.summary(), flush=True)
            runs[key] = {k: v for k, v in result.to_dict().items() if k not in ("trials", "seeds")}
            json_path.parent.mkdir(parents=True, exist_ok=True)
            json_path.write_text(json.dumps({"plume_config": PlumeConfig().to_dict(),
                                             "runs": list(runs.values())}, indent=1))
            md_path.write_text(markdown(list(runs.values()), "python research/scripts/calibrate.py --methods moth "
                                        "bayesian surge-cast infotaxis zigzag --zetas 2 3 4 5 6 --episodes 100 "
                                        "--seed 2024"))


if __name__ == "__main__":
    main()
