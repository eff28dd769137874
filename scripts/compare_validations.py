"""Paired difference in successes between two entries of ``sb3_plume validate`` JSONs run on the same trials.

    python scripts/compare_validations.py A.json MODEL_A B.json MODEL_B [--first N]

Both runs must share the protocol (cells, trials, trial seed); each entry's per-trial outcomes are paired trial by
trial, and the difference (A - B) is printed with its 95 % paired bootstrap interval (sb3_plume.experiments.aggregate).
``--first N`` pairs the first N trials of every cell only: a run with N trials per cell shares its trials with a longer
run from the same trial seed (trial i of a cell has seed ``seed + i`` whatever the count), so the two can be compared.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from sb3_plume.experiments.aggregate import paired_difference


def outcomes(path: str, model: str, first: int | None = None) -> tuple[list[int], list[str]]:
    data = json.loads(Path(path).read_text())
    entry = next((e for e in data["models"] if e["model"] == model), None)
    if entry is None:
        raise SystemExit(f"{path}: no model {model!r}; it holds {[e['model'] for e in data['models']]}")
    cells = entry["cells"]
    if first is not None:
        short = [name for name, cell in cells.items() if len(cell["outcomes"]) < first]
        if short:
            raise SystemExit(f"{path}: --first {first}: cells {short} hold fewer trials")
    return [o for cell in cells.values() for o in cell["outcomes"][:first]], list(cells)


def main() -> int:
    args = sys.argv[1:]
    first = None
    if len(args) == 6 and args[4] == "--first":
        if not args[5].isdigit() or int(args[5]) < 1:
            raise SystemExit(f"--first {args[5]!r}: must be a whole number of trials >= 1")
        first, args = int(args[5]), args[:4]
    if len(args) != 4:
        raise SystemExit(__doc__)
    a, cells_a = outcomes(args[0], args[1], first)
    b, cells_b = outcomes(args[2], args[3], first)
    if cells_a != cells_b or len(a) != len(b):
        raise SystemExit(f"different protocols: cells {cells_a} ({len(a)} trials) and {cells_b} ({len(b)})")
    diff, low, high = paired_difference(a, b)
    print(f"{args[1]} - {args[3]}: {sum(a)} - {sum(b)} = {diff:+.0f} successes over {len(a)} paired trials "
          f"(95 % paired bootstrap interval {low:+.1f} to {high:+.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
