"""Paired difference in successes between two entries of ``sb3_plume validate`` JSONs run on the same trials.

    python research/scripts/compare_validations.py A.json MODEL_A B.json MODEL_B [--first N] [--by-zeta] [--by-wind]

Both runs must share the protocol (cells, trials, trial seed); each entry's per-trial outcomes are paired trial by
trial, and the difference (A - B) is printed with its 95 % paired bootstrap interval (sb3_plume.experiments.aggregate).
``--first N`` pairs the first N trials of every cell only: a run with N trials per cell shares its trials with a longer
run from the same trial seed (trial i of a cell has seed ``seed + i`` whatever the count), so the two can be compared.
``--by-zeta`` also prints the difference over the cells of each turbulence (the cells named "zeta = Z", with any wind),
``--by-wind`` over the cells of each wind direction (a compass run's "zeta = Z, wind +A deg").
A MODEL may name several entries, comma-separated (the seeds of one recipe): each trial's outcome is then the number
of them that succeeded, so two recipes of three seeds each compare trial by trial over the same trials. Seeds run
into separate JSONs on the same trials: as many comma-separated JSONs as models, paired in order.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sb3_plume.experiments.aggregate import paired_difference


def cell_outcomes(path: str, model: str, first: int | None = None) -> dict[str, list[int]]:
    """Per-trial outcomes of ``model``'s entry, cell by cell (the first ``first`` of each cell); for several models
    (comma-separated), per trial the number of them that succeeded."""
    if "," in path:  # one JSON per model
        paths, models = path.split(","), split_models(model)
        if len(paths) != len(models):
            raise SystemExit(f"{len(paths)} JSONs ({path}) need as many comma-separated models, got {len(models)}")
        return successes_per_trial([cell_outcomes(p, m, first) for p, m in zip(paths, models, strict=True)])
    data = json.loads(Path(path).read_text())
    names = [e["model"] for e in data["models"]]
    if "," in model and model not in names:  # a navigator's JSON parameters hold commas too
        return successes_per_trial([cell_outcomes(path, name, first) for name in split_models(model)])
    entry = next((e for e in data["models"] if e["model"] == model), None)
    if entry is None:
        raise SystemExit(f"{path}: no model {model!r}; it holds {names}")
    cells = entry["cells"]
    if first is not None:
        short = [name for name, cell in cells.items() if len(cell["outcomes"]) < first]
        if short:
            raise SystemExit(f"{path}: --first {first}: cells {short} hold fewer trials")
    return {name: cell["outcomes"][:first] for name, cell in cells.items()}


def successes_per_trial(parts: list[dict[str, list[int]]]) -> dict[str, list[int]]:
    """Several models' outcomes on the same trials -> per trial the number of them that succeeded."""
    return {cell: [sum(trial) for trial in zip(*(p[cell] for p in parts), strict=True)] for cell in parts[0]}


def split_models(models: str) -> list[str]:
    """'a.zip,b.zip' -> ['a.zip', 'b.zip']; a navigator's JSON parameters (commas inside braces) stay whole."""
    parts, depth, current = [], 0, ""
    for char in models:
        depth += {"{": 1, "}": -1}.get(char, 0)
        if char == "," and depth == 0:
            parts.append(current)
            current = ""
        else:
            current += char
    return [*parts, current]


def zeta_of(cell: str) -> str:
    """'zeta = 5, wind +20 deg' -> 'zeta = 5'."""
    return cell.split(",")[0].strip()


def wind_of(cell: str) -> str:
    """'zeta = 5, wind +45 deg' -> 'wind +45 deg'; 'zeta = 5' (the mean wind unturned) -> 'wind +0 deg'."""
    return cell.split(",")[1].strip() if "," in cell else "wind +0 deg"


def difference_line(label: str, a: list[int], b: list[int]) -> str:
    diff, low, high = paired_difference(a, b)
    return (f"{label}: {sum(a)} - {sum(b)} = {diff:+.0f} successes over {len(a)} paired trials "
            f"(95 % paired bootstrap interval {low:+.1f} to {high:+.1f})")


def whole_number(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"--first {text!r}: must be a whole number of trials >= 1")
    return int(text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a_json")
    parser.add_argument("model_a")
    parser.add_argument("b_json")
    parser.add_argument("model_b")
    parser.add_argument("--first", type=whole_number, help="pair the first N trials of every cell only")
    parser.add_argument("--by-zeta", action="store_true", help="also the difference per turbulence")
    parser.add_argument("--by-wind", action="store_true", help="also the difference per wind direction")
    args = parser.parse_args(argv)
    a = cell_outcomes(args.a_json, args.model_a, args.first)
    b = cell_outcomes(args.b_json, args.model_b, args.first)
    if list(a) != list(b) or [len(v) for v in a.values()] != [len(v) for v in b.values()]:
        raise SystemExit(f"different protocols: cells {list(a)} ({sum(map(len, a.values()))} trials) and {list(b)} "
                         f"({sum(map(len, b.values()))})")
    print(difference_line(f"{args.model_a} - {args.model_b}", [o for v in a.values() for o in v],
                          [o for v in b.values() for o in v]))
    for wanted, group_of in ((args.by_zeta, zeta_of), (args.by_wind, wind_of)):
        if wanted:
            for group in dict.fromkeys(group_of(cell) for cell in a):
                cells = [cell for cell in a if group_of(cell) == group]
                print(difference_line(f"  {group}", [o for c in cells for o in a[c]], [o for c in cells for o in b[c]]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
