"""The compass protocol: every method on the same trials with the mean wind from eight directions.

A cell is a turbulence zeta in (2, 5, 6) and a direction of the 1 m/s mean wind, 0, 45, ..., 315 deg
(counter-clockwise from +x); each trial has a random start and a random source (the validation protocol's rules),
400 s, and a trial seed that depends only on its cell and its number, so every method meets the same plumes, starts
and sources, and a run of a few cells meets the trials of those cells in the full run. The quarter turns are exact
symmetries of the square area (``tests/test_symmetry.py``); the diagonals are not, and hand-coded navigators differ
between 0 and 45 deg.

The report compares the first method with each other one on the same trials: the difference in successes with its
95 % paired bootstrap interval over all cells, and per direction over the zetas.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sb3_plume.experiments.aggregate import paired_difference
from sb3_plume.experiments.validation import ValidationProtocol, cell_name
from sb3_plume.simulator.config import ZETA_MAX

#: First trial seed of the compass protocol (the Table uses 0-99, validation 20000+, navigator tuning 30000+).
COMPASS_SEED = 40_000
COMPASS_ZETAS = (2.0, 5.0, 6.0)
COMPASS_DIRECTIONS = tuple(float(45 * k) for k in range(8))


@dataclass(frozen=True)
class CompassProtocol(ValidationProtocol):
    """The validation protocol's trials with one trial seed per cell (see the module's docstring)."""

    zetas: tuple[float, ...] = COMPASS_ZETAS
    wind_angles: tuple[float, ...] = COMPASS_DIRECTIONS
    seed: int = COMPASS_SEED

    def __post_init__(self) -> None:
        for angle in self.wind_angles:
            if not (math.isfinite(angle) and 0.0 <= angle < 360.0):
                raise ValueError(f"compass direction {angle!r} deg is outside the accepted range [0, 360)")
        for zeta in self.zetas:
            if not (math.isfinite(zeta) and 0.0 <= zeta <= ZETA_MAX):
                raise ValueError(f"compass zeta {zeta!r} is outside the accepted range [0, {ZETA_MAX:g}]")

    def cell_seed(self, zeta: float, angle: float) -> int:
        """``seed`` + 1000 x (the direction in tenths of a degree) + (zeta in tenths): a cell's trials do not depend
        on which other cells run."""
        return int(self.seed + 1000 * round(10 * angle) + round(10 * zeta))

    def describe(self) -> str:
        return (f"Mean wind 1 m/s from {len(self.wind_angles)} directions, random start and random source per trial, "
                f"400 s, {self.episodes} trials per cell, trial seeds per cell from {self.seed} (the same trials for "
                "every method). Successes per cell; differences on the same trials with 95 % paired bootstrap "
                "intervals.")

    def record(self) -> dict[str, Any]:
        return {**super().record(), "protocol": "compass",
                "cell_seeds": {cell_name(z, a): self.cell_seed(z, a) for z, a in self.cells()}}


def check_same_trials(entries: list[dict[str, Any]]) -> None:
    """``ValueError`` unless every entry holds the same cells with the same starts and sources, trial by trial."""
    first = entries[0]
    for entry in entries[1:]:
        if list(entry["cells"]) != list(first["cells"]):
            raise ValueError(f"{entry['label']} and {first['label']} hold different cells")
        for name, cell in entry["cells"].items():
            if cell["starts"] != first["cells"][name]["starts"] or cell["sources"] != first["cells"][name]["sources"]:
                raise ValueError(f"{entry['label']} and {first['label']} met different trials in {name}")


def _outcomes(entry: dict[str, Any], protocol: CompassProtocol, angle: float | None = None) -> list[int]:
    """The entry's trial outcomes over all cells (or one direction's), in one fixed cell order."""
    return [o for zeta, a in protocol.cells() if angle is None or a == angle
            for o in entry["cells"][cell_name(zeta, a)]["outcomes"]]


def paired_comparisons(entries: list[dict[str, Any]], protocol: CompassProtocol) -> list[dict[str, Any]]:
    """The first entry minus each other one on the same trials: in total and per direction (summed over the zetas),
    each as (difference in successes, 95 % interval low, high)."""
    check_same_trials(entries)
    first = entries[0]
    comparisons = []
    for entry in entries[1:]:
        total = paired_difference(_outcomes(first, protocol), _outcomes(entry, protocol))
        per_direction = {f"{angle:g}": paired_difference(_outcomes(first, protocol, angle),
                                                         _outcomes(entry, protocol, angle))
                         for angle in protocol.wind_angles}
        comparisons.append({"first": first["label"], "other": entry["label"], "total": list(total),
                            "per_direction": {k: list(v) for k, v in per_direction.items()}})
    return comparisons


def direction_successes(entry: dict[str, Any], protocol: CompassProtocol) -> list[int]:
    """Successes per direction, summed over the zetas."""
    return [sum(entry["cells"][cell_name(z, angle)]["successes"] for z in protocol.zetas)
            for angle in protocol.wind_angles]


def _interval(values: list[float]) -> str:
    diff, low, high = values
    return f"{diff:+.0f} [{low:+.1f}, {high:+.1f}]"


def compass_markdown(entries: list[dict[str, Any]], protocol: CompassProtocol, command_line: str,
                     comparisons: list[dict[str, Any]], plot_name: str, cpu: str) -> str:
    """The report: successes per direction and per cell, and the paired differences from the first method."""
    per_direction = protocol.episodes * len(protocol.zetas)
    directions = " | ".join(f"{a:g}°" for a in protocol.wind_angles)
    rule = "|---|" + "---|" * (len(protocol.wind_angles) + 1)
    lines = ["# Compass protocol", "", command_line, "", protocol.describe(), "",
             f"CPU: {cpu}; wall time per method: "
             + ", ".join(f"`{e['label']}` {e['wall_seconds']:.0f} s" for e in entries) + ".", "",
             f"![success against wind direction]({plot_name})", "",
             f"## Successes per wind direction (of {per_direction}: {protocol.episodes} trials x "
             f"{len(protocol.zetas)} zetas)", "", f"| method | {directions} | total |", rule]
    for entry in entries:
        counts = direction_successes(entry, protocol)
        lines.append(f"| `{entry['label']}` | " + " | ".join(map(str, counts)) + f" | {sum(counts)} |")
    for zeta in protocol.zetas:
        lines += ["", f"## zeta = {zeta:g} (successes of {protocol.episodes})", "",
                  f"| method | {directions} | total |", rule]
        for entry in entries:
            counts = [entry["cells"][cell_name(zeta, a)]["successes"] for a in protocol.wind_angles]
            lines.append(f"| `{entry['label']}` | " + " | ".join(map(str, counts)) + f" | {sum(counts)} |")
    if comparisons:
        lines += ["", f"## `{entries[0]['label']}` minus each other method, on the same trials",
                  "", "Difference in successes [95 % paired bootstrap interval], in total and per direction (over "
                  "the zetas).", "", f"| other method | total | {directions} |",
                  "|---|---|" + "---|" * len(protocol.wind_angles)]
        for comparison in comparisons:
            cells = " | ".join(_interval(v) for v in comparison["per_direction"].values())
            lines.append(f"| `{comparison['other']}` | {_interval(comparison['total'])} | {cells} |")
    return "\n".join([*lines, ""])


def plot_compass(entries: list[dict[str, Any]], protocol: CompassProtocol, out: str | Path) -> None:
    """Success rate (over the zetas) against the wind's direction, one line per method, into the PNG ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    per_direction = protocol.episodes * len(protocol.zetas)
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for entry in entries:
        rates = [n / per_direction for n in direction_successes(entry, protocol)]
        ax.plot(protocol.wind_angles, rates, marker="o", label=entry["label"])
    ax.set_xticks(protocol.wind_angles)
    ax.set_xlabel("mean wind direction (deg, counter-clockwise from +x)")
    ax.set_ylabel(f"success rate (zeta {', '.join(f'{z:g}' for z in protocol.zetas)})")
    ax.set_ylim(0.0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
