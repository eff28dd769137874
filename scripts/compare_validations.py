"""Paired difference in successes between two entries of ``sb3_plume validate`` JSONs run on the same trials.

    python scripts/compare_validations.py A.json MODEL_A B.json MODEL_B

Both runs must share the protocol (cells, trials, trial seed); each entry's per-trial outcomes are paired trial by
trial, and the difference (A - B) is printed with its 95 % paired bootstrap interval (sb3_plume.experiments.aggregate).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from sb3_plume.experiments.aggregate import paired_difference


def outcomes(path: str, model: str) -> tuple[list[int], list[str]]:
    entries = json.loads(Path(path).read_text())["models"]
    entry = next((e for e in entries if e["model"] == model), None)
    if entry is None:
        raise SystemExit(f"{path}: no model {model!r}; it holds {[e['model'] for e in entries]}")
    cells = entry["cells"]
    return [o for cell in cells.values() for o in cell["outcomes"]], list(cells)


def main() -> int:
    if len(sys.argv) != 5:
        raise SystemExit(__doc__)
    a, cells_a = outcomes(sys.argv[1], sys.argv[2])
    b, cells_b = outcomes(sys.argv[3], sys.argv[4])
    if cells_a != cells_b or len(a) != len(b):
        raise SystemExit(f"different protocols: cells {cells_a} ({len(a)} trials) and {cells_b} ({len(b)})")
    diff, low, high = paired_difference(a, b)
    print(f"{sys.argv[2]} - {sys.argv[4]}: {sum(a)} - {sum(b)} = {diff:+.0f} successes over {len(a)} paired trials "
          f"(95 % paired bootstrap interval {low:+.1f} to {high:+.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
