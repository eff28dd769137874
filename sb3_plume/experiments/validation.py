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

    def cells(self) -> list[tuple[float, float]]:
        return [(zeta, angle) for angle in self.wind_angles for zeta in self.zetas]

    def describe(self) -> str:
        positions = ("Random start and random source per trial" if self.source is None else
                     f"Random start per trial, source fixed at ({self.source[0]:g}, {self.source[1]:g}) m")
        return (f"{positions}, 400 s, {self.episodes} trials per cell, trial seeds from {self.seed}. Success and "
                "mean search time (s, over successes).")


def cell_name(zeta: float, angle: float) -> str:
    return f"zeta = {zeta:g}" + (f", wind {angle:+g} deg" if angle else "")


def policy_spec(method: str, model: str) -> PolicySpec:
    """The checked spec of a model path (or, for a hand-coded method, a JSON object of its arguments)."""
    if method in NAVIGATOR_METHODS:
        spec = PolicySpec(method, kwargs=navigator_arguments(model, "validation", method))
    else:
        spec = PolicySpec(method, model_path=model)
    spec.validate()
    return spec


def validate_model(method: str, model: str, protocol: ValidationProtocol, workers: int | None = None
                   ) -> dict[str, dict[str, Any]]:
    """Per-cell successes, trials, mean search time and diverged plumes of one model (or navigator arguments)."""
    spec = policy_spec(method, model)
    cells = {}
    for zeta, angle in protocol.cells():
        wind = (math.cos(math.radians(angle)), math.sin(math.radians(angle)))
        config = EvaluationConfig(episodes=protocol.episodes, zeta=zeta, start=None, source=protocol.source,
                                  seed=protocol.seed, mean_wind=wind, workers=workers, progress=False,
                                  keep_trajectories=False)
        result = evaluate(spec, config, method=method)
        cells[cell_name(zeta, angle)] = {"successes": result.successes, "episodes": result.episodes,
                                         "mean_search_time": result.mean_search_time, "diverged": result.diverged,
                                         # per trial, in trial-seed order: what paired comparisons resample
                                         "outcomes": [int(trial.success) for trial in result.trials]}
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


def validation_markdown(entries: list[dict[str, Any]], protocol: ValidationProtocol, command: str,
                        chosen: str) -> str:
    header = " | ".join(cell_name(z, a) for z, a in protocol.cells())
    rows = [f"| `{e['model']}` | {format_cells(e['cells'])} |" for e in entries]
    return "\n".join(["# Validation protocol (agent selection)", "", f"Command: `{command}`", "",
                      protocol.describe(), "", f"| model | {header} |", "|---|" + "---|" * len(protocol.cells()),
                      *rows, "", f"Chosen (most successes over the cells, then the shortest mean time): `{chosen}`.",
                      "", *paired_lines(entries, chosen), ""])


def format_cells(cells: dict[str, dict[str, Any]]) -> str:
    return " | ".join(f"{c['successes']}/{c['episodes']}, "
                      f"{'—' if c['mean_search_time'] is None else format(c['mean_search_time'], '.0f')} s"
                      + (f" ({c['diverged']} diverged)" if c["diverged"] else "") for c in cells.values())
