"""The validation protocol: how agents and hyperparameters are chosen, never on the Table protocol that reports them.

Each model runs ``episodes`` trials per cell with a random start and a random source per trial (the env's rules),
400 s per trial, trial seeds from ``seed`` (20000 by default: disjoint from the Table's 0-99). A cell is a
turbulence ``zeta`` and a turn of the mean wind U0 = (1, 0) m/s by ``angle`` degrees (counter-clockwise). The
chosen agent has the most successes summed over the cells, then the shortest mean search time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sb3_plume.experiments.aggregate import paired_difference
from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import NAVIGATOR_METHODS, PolicySpec, navigator_arguments

#: First trial seed of the validation protocol (the Table uses 0-99; navigator tuning 30000+).
VALIDATION_SEED = 20_000


@dataclass(frozen=True)
class ValidationProtocol:
    """The cells and trials of a validation run."""

    zetas: tuple[float, ...] = (2.0, 5.0)
    wind_angles: tuple[float, ...] = (0.0,)
    episodes: int = 100
    seed: int = VALIDATION_SEED
    source: tuple[float, float] | None = None  # a fixed source (random starts stay), or None for random ones
    first_trial: int = 0  # run trials first_trial.. of every cell: the rest of a shorter run (join_validations)
    downwind_starts: bool = False  # every start downwind of its source (EvaluationConfig.downwind_start)

    def cells(self) -> list[tuple[float, float]]:
        return [(zeta, angle) for angle in self.wind_angles for zeta in self.zetas]

    def cell_seed(self, zeta: float, angle: float) -> int:
        """The trial seed of a cell: the same for every cell here (each cell meets the same starts and sources)."""
        return self.seed

    def describe(self) -> str:
        start = "Random start downwind of the source (within 45 deg of the mean wind)" if self.downwind_starts \
            else "Random start"
        positions = (f"{start} and random source per trial" if self.source is None else
                     f"{start} per trial, source fixed at ({self.source[0]:g}, {self.source[1]:g}) m")
        trials = (f"{self.episodes} trials per cell" if not self.first_trial else
                  f"trials {self.first_trial} to {self.first_trial + self.episodes - 1} of every cell")
        return (f"{positions}, 400 s, {trials}, trial seeds from {self.seed}. Success and "
                "mean search time (s, over successes).")

    def record(self) -> dict[str, Any]:
        """What the JSON keeps of the protocol, for :func:`join_validations`."""
        return {"zetas": list(self.zetas), "wind_angles": list(self.wind_angles), "episodes": self.episodes,
                "seed": self.seed, "source": None if self.source is None else list(self.source),
                "first_trial": self.first_trial, "downwind_starts": self.downwind_starts}

    @classmethod
    def from_record(cls, record: dict[str, Any]) -> ValidationProtocol:
        """The protocol :meth:`record` wrote."""
        return cls(tuple(record["zetas"]), tuple(record["wind_angles"]), record["episodes"], record["seed"],
                   None if record["source"] is None else tuple(record["source"]), record["first_trial"],
                   record.get("downwind_starts", False))


def cell_name(zeta: float, angle: float) -> str:
    return f"zeta = {zeta:g}" + (f", wind {angle:+g} deg" if angle else "")


def policy_spec(method: str, model: str) -> PolicySpec:
    """The checked spec of a model path (or, for a hand-coded method, a JSON object of its arguments)."""
    if method in NAVIGATOR_METHODS:
        spec = PolicySpec(method, kwargs=navigator_arguments(model, "validation", method))
    else:
        spec = PolicySpec(method, model_path=model)
    spec.check()
    return spec


def validate_model(method: str, model: str, protocol: ValidationProtocol, workers: int | None = None,
                   positions: bool = False) -> dict[str, dict[str, Any]]:
    """Per-cell successes, trials, mean search time and diverged plumes of one model (or navigator arguments);
    with ``positions`` also each trial's start and source (m), which show that two methods met the same trials."""
    spec = policy_spec(method, model)
    cells = {}
    for zeta, angle in protocol.cells():
        wind = (math.cos(math.radians(angle)), math.sin(math.radians(angle)))
        config = EvaluationConfig(episodes=protocol.episodes, zeta=zeta, start=None, source=protocol.source,
                                  downwind_start=protocol.downwind_starts,
                                  seed=protocol.cell_seed(zeta, angle), first_trial=protocol.first_trial,
                                  mean_wind=wind, workers=workers, progress=False, keep_trajectories=False)
        result = evaluate(spec, config, method=method)
        cells[cell_name(zeta, angle)] = {"successes": result.successes, "episodes": result.episodes,
                                         "mean_search_time": result.mean_search_time, "diverged": result.diverged,
                                         # per trial, in trial-seed order: what paired comparisons resample
                                         "outcomes": [int(trial.success) for trial in result.trials]}
        if positions:
            cells[cell_name(zeta, angle)].update(starts=[list(t.start) for t in result.trials],
                                                 sources=[list(t.source) for t in result.trials],
                                                 wall_seconds=result.wall_seconds)
    return cells


def paired_lines(entries: list[dict[str, Any]], chosen: str) -> list[str]:
    """Each other model's difference in successes from the chosen one over the same trials, with its 95 % paired
    bootstrap interval (all cells together)."""
    def outcomes(entry):
        return [o for cell in entry["cells"].values() for o in cell["outcomes"]]

    best = next(e for e in entries if e["model"] == chosen)
    lines = []
    for entry in entries:
        if entry is best:
            continue
        diff, low, high = paired_difference(outcomes(entry), outcomes(best))
        lines.append(f"- `{entry['model']}` − chosen: {diff:+.0f} successes (95 % paired bootstrap interval "
                     f"{low:+.1f} to {high:+.1f}{'' if low > 0 or high < 0 else ', includes 0'})")
    return lines


def selection_score(cells: dict[str, dict[str, Any]]) -> tuple[int, float]:
    """Sort key of the choice: most successes over the cells, then the shortest mean of the cells' mean times."""
    times = [c["mean_search_time"] for c in cells.values() if c["mean_search_time"] is not None]
    return (-sum(c["successes"] for c in cells.values()), sum(times) / max(len(times), 1))


def validation_markdown(entries: list[dict[str, Any]], protocol: ValidationProtocol, command_line: str,
                        chosen: str) -> str:
    """The Markdown report; ``command_line`` says how it was made (e.g. "Command: `sb3_plume validate ...`")."""
    header = " | ".join(cell_name(z, a) for z, a in protocol.cells())
    rows = [f"| `{e['model']}` | {format_cells(e['cells'])} |" for e in entries]
    return "\n".join(["# Validation protocol (agent selection)", "", command_line, "",
                      protocol.describe(), "", f"| model | {header} |", "|---|" + "---|" * len(protocol.cells()),
                      *rows, "", f"Chosen (most successes over the cells, then the shortest mean time): `{chosen}`.",
                      "", *paired_lines(entries, chosen), ""])


def format_cells(cells: dict[str, dict[str, Any]]) -> str:
    return " | ".join(f"{c['successes']}/{c['episodes']}, "
                      f"{'—' if c['mean_search_time'] is None else format(c['mean_search_time'], '.0f')} s"
                      + (f" ({c['diverged']} diverged)" if c["diverged"] else "") for c in cells.values())


def _commands_of(record: dict[str, Any]) -> list[str]:
    """The command(s) that made a validation record: a joined record carries the commands of its parts."""
    return list(record["commands"]) if "commands" in record else [record.get("command")]


def join_validations(first: dict[str, Any], rest: dict[str, Any]) -> dict[str, Any]:
    """One validation JSON from two runs of the same models and cells, ``rest`` run with ``--first-trial`` equal to
    ``first``'s trials per cell (the same trial seed): as if all trials had been run at once. A file without a
    ``protocol`` record (written before it was kept) counts as starting at trial 0."""
    start = first.get("protocol", {}).get("first_trial", 0)
    protocol = rest.get("protocol")
    if protocol is None:
        raise ValueError("the second file has no protocol record: run it with sb3_plume validate --first-trial")
    models = {e["model"]: e["cells"] for e in first["models"]}
    if sorted(models) != sorted(e["model"] for e in rest["models"]):
        raise ValueError(f"the two files validate different models: {sorted(models)} and "
                         f"{sorted(e['model'] for e in rest['models'])}")
    for key, what in (("seed", "trial seeds"), ("source", "sources"), ("downwind_starts", "start rules")):
        if "protocol" in first and first["protocol"].get(key, False) != protocol.get(key, False):
            raise ValueError(f"the two files use different {what}: {key} {first['protocol'].get(key, False)!r} "
                             f"and {protocol.get(key, False)!r}")
    entries = []
    for entry in rest["models"]:
        before = models[entry["model"]]
        if list(before) != list(entry["cells"]):
            raise ValueError(f"{entry['model']}: the two files hold different cells: {list(before)} and "
                             f"{list(entry['cells'])}")
        cells = {}
        for name, late in entry["cells"].items():
            early = before[name]
            if start + early["episodes"] != protocol["first_trial"]:
                raise ValueError(f"{entry['model']}, {name}: the first file holds trials {start} to "
                                 f"{start + early['episodes'] - 1}, the second starts at trial "
                                 f"{protocol['first_trial']}")
            found = early["successes"] + late["successes"]
            times = [(c["mean_search_time"], c["successes"]) for c in (early, late) if c["successes"]]
            cells[name] = {"successes": found, "episodes": early["episodes"] + late["episodes"],
                           "mean_search_time": sum(t * n for t, n in times) / found if found else None,
                           "diverged": early["diverged"] + late["diverged"],
                           "outcomes": early["outcomes"] + late["outcomes"]}
        entries.append({"model": entry["model"], "cells": cells})
    chosen = min(entries, key=lambda e: selection_score(e["cells"]))["model"]
    per_cell = next(iter(entries[0]["cells"].values()))["episodes"]
    joined = {**protocol, "first_trial": start, "episodes": per_cell}
    return {"commands": [*_commands_of(first), *_commands_of(rest)], "protocol": joined, "models": entries,
            "chosen": chosen}
