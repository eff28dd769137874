"""Sensitivity of the Bayesian-inference navigator : one change at a time from a base navigator.

    python research/scripts/bayesian_sensitivity.py --episodes 50                       # every row, around the defaults
    python research/scripts/bayesian_sensitivity.py --episodes 200 --protocols val5 --base 'planner="argmax"' beta=0.5 \
        --rows default beta-0.1 history-60                                     # a few rows around another base
    python research/scripts/bayesian_sensitivity.py --plume-stats 0.1 0.2               # the plume's meander statistics

``docs/calibration.md`` lists the commands behind ``research/records/navigators/bayesian_sensitivity.md``.

Each row changes one reconstructed parameter, map-update detail or the planner of the base navigator
(``--base KEY=VALUE`` on top of the navigator's defaults, values read as JSON), or, in the ``meander``
group, the simulator's meander gain at fixed zeta with the navigator unchanged. Every row runs on the
protocols named by ``--protocols``:

- ``table5``: the Table protocol at zeta = 5 (start (80, -40), source (20, 0), 400 s), seed 2024 by
  default, so the first N trials are those of ``results/calibration.md``;
- ``val5`` / ``val2``: the validation protocol, random starts and sources, zeta 5 with seed 20000 and
  zeta 2 with seed 10000. Values the sources leave open are chosen on these, never on ``table5``.

Results are cached in ``research/records/navigators/bayesian_sensitivity.json`` (a run with the same
navigator, plume, protocol, trials and seed is kept unless ``--force``), and
``research/records/navigators/bayesian_sensitivity.md`` is rewritten from the sections recorded in it, each
table headed by the command that made it (rerunning a command replaces its section).
One process (``--workers 1`` by default).
"""

from __future__ import annotations

import argparse
import inspect
import json
import shlex
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sb3_plume.experiments.evaluation import TABLE_SOURCE, TABLE_START, EvaluationConfig, evaluate
from sb3_plume.experiments.policies import NavigatorPolicy, PolicySpec
from sb3_plume.navigators.bayesian import BayesianNavigator, SourceMap
from sb3_plume.simulator import PlumeConfig
from sb3_plume.simulator.statistics import measure_plume_statistics

RESULTS = Path(__file__).resolve().parents[2] / "research" / "records" / "navigators"


class NoNonDetectionMap(SourceMap):
    """Diagnostic: non-detections carry no information (only detections update the map)."""

    def update(self, position: np.ndarray, detected: bool, wind: np.ndarray) -> None:
        if detected:
            super().update(position, detected, wind)
        else:
            self._winds.append(np.asarray(wind, dtype=float).copy())
            del self._winds[:-self.history]


class CellCentreMap(SourceMap):
    """Diagnostic: the observation is placed at the centre of the robot's cell (the restatement's x_j)."""

    def update(self, position: np.ndarray, detected: bool, wind: np.ndarray) -> None:
        ix = int(np.clip(np.searchsorted(self.xc + 0.5 * self.cell[0], position[0]), 0, self.xc.size - 1))
        iy = int(np.clip(np.searchsorted(self.yc + 0.5 * self.cell[1], position[1]), 0, self.yc.size - 1))
        super().update(np.array([self.xc[ix], self.yc[iy]]), detected, wind)


#: Diagnostic map variants by name (not navigator options: departures from the method, for the screen only).
MAP_VARIANTS = {"no-non-detections": NoNonDetectionMap, "cell-centre": CellCentreMap}


@dataclass(frozen=True)
class Row:
    """One variant: navigator keyword overrides, a diagnostic map class, and plume overrides."""

    group: str
    name: str
    kwargs: dict[str, Any] = field(default_factory=dict)
    map_variant: str | None = None
    plume: dict[str, Any] = field(default_factory=dict)
    method: str = "bayesian"


ROWS = [
    Row("base", "default"),
    # 0.05 lies outside the spec's range 0.1-0.9: shown for the trend, not a candidate.
    *(Row("beta", f"beta-{b:g}", {"beta": b}) for b in (0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9)),
    *(Row("history", f"history-{h}", {"history": h}) for h in (30, 60, 150, 200)),
    *(Row("sigma", f"sigma-x{f:g}", {"sigma_scale": f}) for f in (0.5, 2.0)),
    Row("sigma", "sigma-y-x2", {"sigma_scale": (1.0, 2.0)}),
    Row("grid", "grid-20x20", {"shape": (20, 20)}),
    Row("grid", "grid-50x50", {"shape": (50, 50)}),
    Row("planner", "planner-argmax", {"planner": "argmax"}),
    Row("planner", "planner-vi", {"planner": "value_iteration"}),
    *(Row("planner", f"planner-vi-gamma-{g:g}", {"planner": "value_iteration", "gamma": g}) for g in (0.8, 0.95)),
    Row("map", "pad-history", {"pad_history": True}),
    Row("map", "no-pad-history", {"pad_history": False}),
    Row("map", "no-exclusion", {"exclusion_radius": 0.0}),
    Row("map", "no-non-detections", map_variant="no-non-detections"),
    Row("map", "cell-centre", map_variant="cell-centre"),
    *(Row("meander", f"meander-c{c:g}", plume={"meander_gain_coefficient": c}) for c in (0.1, 0.14, 0.17, 0.23)),
    # The moth-inspired navigator at the same gains: the anchor of the simulator's calibration.
    *(Row("meander", f"moth-meander-c{c:g}", plume={"meander_gain_coefficient": c}, method="moth")
      for c in (0.1, 0.14, 0.17, 0.2, 0.23)),
]

PROTOCOLS = {
    "table5": {"zeta": 5.0, "start": TABLE_START, "source": TABLE_SOURCE, "seed": 2024},
    "val5": {"zeta": 5.0, "start": None, "source": None, "seed": 20000},
    "val2": {"zeta": 2.0, "start": None, "source": None, "seed": 10000},
}


def navigator_kwargs(base: dict[str, Any], row: Row) -> dict[str, Any]:
    """Every keyword argument of the Bayesian navigator for ``row``, defaults resolved, so that a cached run
    is not mistaken for one with other defaults; ``sigma_scale`` multiplies the cell size."""
    if row.method != "bayesian":
        return {}
    defaults = {name: p.default for name, p in inspect.signature(BayesianNavigator).parameters.items()
                if name not in ("x_range", "y_range", "zigzag")}
    kwargs = {**defaults, **base, **row.kwargs}
    scale = kwargs.pop("sigma_scale", None)
    cell = BayesianNavigator(shape=kwargs["shape"]).map.cell
    if scale is not None:
        fx, fy = (scale, scale) if np.isscalar(scale) else scale
        kwargs["sigma"] = (fx * cell[0], fy * cell[1])
    elif kwargs["sigma"] is None:
        kwargs["sigma"] = cell
    return kwargs


def build_policy(kwargs: dict[str, Any], map_variant: str | None):
    """A navigator policy; a diagnostic map variant swaps the class of its (freshly built) map."""
    if map_variant is None:
        return PolicySpec("bayesian", kwargs=kwargs).build()
    navigator = BayesianNavigator(**kwargs)
    navigator.map.__class__ = MAP_VARIANTS[map_variant]
    return NavigatorPolicy(navigator)


def run_key(record: dict[str, Any]) -> str:
    return json.dumps([record["method"], record["kwargs"], record["map_variant"], record["plume"],
                       record["protocol"], record["episodes"], record["seed"]], sort_keys=True)


def run_row(row: Row, base: dict[str, Any], protocol: str, episodes: int, seed: int, workers: int) -> dict[str, Any]:
    kwargs = navigator_kwargs(base, row)
    proto = PROTOCOLS[protocol]
    plume = PlumeConfig(**row.plume)
    config = EvaluationConfig(episodes=episodes, zeta=proto["zeta"], start=proto["start"], source=proto["source"],
                              seed=seed, workers=1 if row.map_variant else workers, progress=False,
                              keep_trajectories=False, env_kwargs={"plume_config": plume} if row.plume else {})
    policy = build_policy(kwargs, row.map_variant) if row.map_variant else PolicySpec(row.method, kwargs=kwargs)
    result = evaluate(policy, config, method=f"{row.method}[{row.name}]")
    print(result.summary(), flush=True)
    outcomes = [t.outcome for t in result.trials]
    first = [t.first_detection_time for t in result.trials]
    successes = [t.success for t in result.trials]
    return {
        "group": row.group, "name": row.name, "method": row.method, "kwargs": kwargs, "map_variant": row.map_variant,
        "plume": row.plume,
        "corner_std": plume.corner_noise_std(proto["zeta"]), "protocol": protocol, "zeta": proto["zeta"],
        "episodes": episodes, "seed": seed, "successes": result.successes,
        "mean_search_time": result.mean_search_time, "std_search_time": result.std_search_time,
        "timeouts": outcomes.count("timeout"), "left_area": outcomes.count("left_area"),
        "failures_first_detection": [f for f, ok in zip(first, successes, strict=True) if not ok],
        "first_detection_times": first, "trial_successes": successes,
        "wall_seconds": result.wall_seconds,
    }


def cell(record: dict[str, Any] | None) -> str:
    if record is None:
        return "—"
    text = f"{record['successes']}/{record['episodes']}"
    if record["mean_search_time"] is not None:
        text += f", {record['mean_search_time']:.0f} ± {record['std_search_time']:.0f} s"
    # Failures without any detection never left the zigzag: the map and planner cannot have caused them.
    undetected = sum(f is None for f in record["failures_first_detection"])
    return text + (f" ({undetected} undetected)" if undetected else "")


def plume_statistics(coefficient: float, zeta: float = 5.0) -> dict[str, Any]:
    """Meander statistics of the plume at gain coefficient ``coefficient`` (``simulator.md`` §2.1's measures)."""
    config = PlumeConfig(zeta=zeta, meander_gain_coefficient=coefficient)
    stats = measure_plume_statistics(config)
    return {"coefficient": coefficient, "zeta": zeta, "corner_std": config.corner_noise_std(),
            "wind_direction_std_deg": stats.wind_direction_std_deg, "centre_std": stats.centre_std,
            "detection_rate": {f"{d:g}": r for d, r in stats.detection_rate.items()}}


def plume_table(stats: list[dict[str, Any]]) -> list[str]:
    lines = ["## Plume meander statistics at zeta = 5", "",
             "`measure_plume_statistics` (8 plumes x 300 s, seed 0): wind-direction std at (50, 0), std of the "
             "plume centre's y at x = 60-70 m, fraction of 1-s samples above threshold on the axis 20 / 40 / 60 m "
             "downwind of the source (20, 0).", "",
             "| gain coefficient c | corner std (m/s) | wind direction std (deg) | centre std (m) | "
             "on-axis detection rate |", "|---|---|---|---|---|"]
    for st in sorted(stats, key=lambda x: x["coefficient"]):
        rates = " / ".join(f"{r:.2f}" for r in st["detection_rate"].values())
        lines.append(f"| {st['coefficient']:g} | {st['corner_std']:.2f} | {st['wind_direction_std_deg']:.1f} | "
                     f"{st['centre_std']:.1f} | {rates} |")
    return lines + [""]


def markdown(records: list[dict[str, Any]], sections: list[dict[str, Any]],
             stats: list[dict[str, Any]] | None = None) -> str:
    lines = ["# Bayesian-inference navigator: sensitivity screen ", "",
             "Written by `research/scripts/bayesian_sensitivity.py`; `docs/calibration.md` reads it. Success out of N, "
             "mean ± std search time of the successes. table5: Table protocol at zeta = 5 (start (80, -40), "
             "source (20, 0)); val5 / val2: random starts and sources at zeta = 5 / 2 (the validation "
             "protocol, on which open values are chosen). Each row changes one thing from the section's base. "
             "(k undetected): failures without a single detection, the same for every navigator variant since "
             "all of them zigzag until the first detection.",
             ""]
    index = {run_key(r): r for r in records}
    for section in sections:
        protocols = section["protocols"]
        resolved = navigator_kwargs(section["base"], Row("base", "default"))
        overrides = ", ".join(f"{k} = {json.dumps(v)}" for k, v in sorted(section["base"].items()))
        lines += [f"## Base: the navigator's defaults{', with ' + overrides if overrides else ''}", "",
                  "Resolved: " + ", ".join(f"{k} = {json.dumps(v)}" for k, v in resolved.items()) + ".", "",
                  f"Command: `{section['command']}`", "",
                  "| group | row | change | " + " | ".join(protocols) + " |",
                  "|---|---|---|" + "---|" * len(protocols)]
        for name in section["rows"]:
            row = next(r for r in ROWS if r.name == name)
            change = json.dumps(row.kwargs) if row.kwargs else (row.map_variant or json.dumps(row.plume) or "—")
            if row.plume:
                plume = PlumeConfig(**row.plume)
                change += f" (corner std {plume.corner_noise_std(5.0):.2f} m/s at zeta 5)"
            cells = []
            for protocol in protocols:
                probe = {"method": row.method, "kwargs": navigator_kwargs(section["base"], row),
                         "map_variant": row.map_variant, "plume": row.plume, "protocol": protocol,
                         "episodes": section["episodes"], "seed": section["seeds"][protocol]}
                cells.append(cell(index.get(run_key(probe))))
            lines.append(f"| {row.group} | {row.name} | {change} | " + " | ".join(cells) + " |")
        lines.append("")
    if stats:
        lines += plume_table(stats)
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--protocols", nargs="+", default=["table5", "val5"], choices=list(PROTOCOLS))
    parser.add_argument("--rows", nargs="+", default=None, help="row names (default: all)")
    parser.add_argument("--base", nargs="*", default=[], metavar="KEY=VALUE",
                        help="navigator keyword on top of its defaults, value read as JSON")
    parser.add_argument("--table-seed", type=int, default=PROTOCOLS["table5"]["seed"])
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", type=Path, default=RESULTS / "bayesian_sensitivity")
    parser.add_argument("--force", action="store_true", help="rerun runs already in the JSON")
    parser.add_argument("--plume-stats", type=float, nargs="*", default=None, metavar="C",
                        help="measure the plume's meander statistics at zeta 5 for these gain coefficients")
    args = parser.parse_args()
    base = {key: json.loads(value) for key, value in (item.split("=", 1) for item in args.base)}
    # --plume-stats alone measures the plume and runs no navigator.
    names = args.rows if args.rows is not None else ([] if args.plume_stats is not None else [r.name for r in ROWS])
    unknown = set(names) - {r.name for r in ROWS}
    if unknown:
        parser.error(f"unknown rows {sorted(unknown)}")
    seeds = {p: (args.table_seed if p == "table5" else PROTOCOLS[p]["seed"]) for p in args.protocols}
    command = "python research/scripts/bayesian_sensitivity.py " + shlex.join(sys.argv[1:])
    json_path, md_path = args.out.with_suffix(".json"), args.out.with_suffix(".md")
    store = json.loads(json_path.read_text()) if json_path.exists() else {"runs": [], "sections": []}
    runs = {run_key(r): r for r in store["runs"]}
    section = {"command": command, "base": base, "rows": names, "protocols": args.protocols,
               "episodes": args.episodes, "seeds": seeds}
    if names:
        store["sections"] = [s for s in store["sections"] if s["command"] != command] + [section]
    for name in names:
        row = next(r for r in ROWS if r.name == name)
        for protocol in args.protocols:
            probe = {"method": row.method, "kwargs": navigator_kwargs(base, row), "map_variant": row.map_variant,
                     "plume": row.plume, "protocol": protocol, "episodes": args.episodes, "seed": seeds[protocol]}
            if run_key(probe) in runs and not args.force:
                continue
            record = run_row(row, base, protocol, args.episodes, seeds[protocol], args.workers)
            runs[run_key(record)] = record
            store["runs"] = list(runs.values())
            json_path.write_text(json.dumps(store, indent=1))
            md_path.write_text(markdown(store["runs"], store["sections"], store.get("plume_stats")))
    stats = {st["coefficient"]: st for st in store.get("plume_stats", [])}
    for coefficient in args.plume_stats or []:
        if coefficient not in stats or args.force:
            stats[coefficient] = plume_statistics(coefficient)
            print(stats[coefficient], flush=True)
    store["plume_stats"] = list(stats.values())
    json_path.write_text(json.dumps(store, indent=1))
    md_path.write_text(markdown(store["runs"], store["sections"], store["plume_stats"]))


if __name__ == "__main__":
    main()
