"""Paired difference in successes between two entries of ``sb3_plume validate`` JSONs run on the same trials.

    python research/scripts/compare_validations.py A.json MODEL_A B.json MODEL_B [--first N] [--by-zeta] [--by-wind]

Both runs must share the protocol (cells, trials, trial seed); each entry's per-trial outcomes are paired trial by
trial, and the difference (A - B) is printed with its 95 % paired bootstrap interval (sb3_plume.experiments.aggregate).
``--first N`` pairs the first N trials of every cell only: a run with N trials per cell shares its trials with a longer
run from the same trial seed (trial i of a cell has seed ``seed + i`` whatever the count), so the two can be compared.
``--by-zeta`` also prints the difference over the cells of each turbulence (the cells named "zeta = Z", with any wind),
``--by-wind`` over the cells of each wind direction (a compass run's "zeta = Z, wind +A deg"). ``--times`` adds each
side's mean search time over its successes to every line (the cells' means weighted by their successes).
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


def model_entries(path: str, model: str) -> list[tuple[str, dict]]:
    """The validation entries that ``model`` names in ``path``, each with the JSON it came from: one, or one per
    comma-separated model (in one JSON, or in as many comma-separated JSONs). Read once per side: the outcomes and
    the mean times below both come from them."""
    if "," in path:  # one JSON per model
        paths, models = path.split(","), split_models(model)
        if len(paths) != len(models):
            raise SystemExit(f"{len(paths)} JSONs ({path}) need as many comma-separated models, got {len(models)}")
        return [entry for p, m in zip(paths, models, strict=True) for entry in model_entries(p, m)]
    data = json.loads(Path(path).read_text())
    names = [e["model"] for e in data["models"]]
    wanted = split_models(model) if "," in model and model not in names else [model]  # a navigator's JSON has commas
    missing = [name for name in wanted if name not in names]
    if missing:
        raise SystemExit(f"{path}: no model {missing[0]!r}; it holds {names}")
    return [(path, next(e for e in data["models"] if e["model"] == name)) for name in wanted]


def cell_outcomes(entries: list[tuple[str, dict]], first: int | None = None) -> dict[str, list[int]]:
    """Per-trial outcomes of one entry, cell by cell (the first ``first`` of each cell); for several entries, per
    trial the number of them that succeeded."""
    parts = []
    for path, entry in entries:
        cells = entry["cells"]
        if first is not None:
            short = [name for name, cell in cells.items() if len(cell["outcomes"]) < first]
            if short:
                raise SystemExit(f"{path}: --first {first}: cells {short} hold fewer trials")
        parts.append({name: cell["outcomes"][:first] for name, cell in cells.items()})
    return parts[0] if len(parts) == 1 else successes_per_trial(parts)


def mean_time(entries: list[tuple[str, dict]], cells: list[str]) -> float:
    """Mean search time (s) over the successes of the entries (several: pooled) in ``cells``; NaN without any."""
    found = seconds = 0.0
    for _, entry in entries:
        for cell in cells:
            successes = entry["cells"][cell]["successes"]
            found += successes
            seconds += successes * (entry["cells"][cell]["mean_search_time"] or 0.0)
    return seconds / found if found else float("nan")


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
    parser.add_argument("--times", action="store_true", help="also each side's mean search time over its successes")
    args = parser.parse_args(argv)
    entries_a, entries_b = model_entries(args.a_json, args.model_a), model_entries(args.b_json, args.model_b)
    a, b = cell_outcomes(entries_a, args.first), cell_outcomes(entries_b, args.first)
    if list(a) != list(b) or [len(v) for v in a.values()] != [len(v) for v in b.values()]:
        raise SystemExit(f"different protocols: cells {list(a)} ({sum(map(len, a.values()))} trials) and {list(b)} "
                         f"({sum(map(len, b.values()))})")

    def times(cells: list[str]) -> str:
        if not args.times or args.first is not None:  # the cells' mean times are over all their trials
            return ""
        return f"; mean search time {mean_time(entries_a, cells):.1f} s against {mean_time(entries_b, cells):.1f} s"

    print(difference_line(f"{args.model_a} - {args.model_b}", [o for v in a.values() for o in v],
                          [o for v in b.values() for o in v]) + times(list(a)))
    for wanted, group_of in ((args.by_zeta, zeta_of), (args.by_wind, wind_of)):
        if wanted:
            for group in dict.fromkeys(group_of(cell) for cell in a):
                cells = [cell for cell in a if group_of(cell) == group]
                print(difference_line(f"  {group}", [o for c in cells for o in a[c]], [o for c in cells for o in b[c]])
                      + times(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
