"""``scripts/beyond_paper.py --keep``: a new agent is measured beside an earlier file's cells, which stay marked."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "beyond_paper.py"
CONDITION = "Table positions, zeta=3"


def earlier_file(folder: Path, episodes: int = 1) -> Path:
    cell = {"condition": CONDITION, "method": "surge-cast", "model": None, "episodes": episodes, "seed": 500,
            "successes": 1, "success_rate": 1.0, "mean_search_time": 77.0, "std_search_time": 0.0, "diverged": 0}
    path = folder / "earlier.json"
    path.write_text(json.dumps({"command": "python scripts/beyond_paper.py --methods surge-cast", "cells": [cell]}))
    return path


def run(folder: Path, keep: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), "--methods", "zigzag", "--conditions", CONDITION,
                           "--episodes", "1", "--workers", "1", "--keep", str(keep), "--out", str(folder / "new.md")],
                          capture_output=True, text=True, timeout=300)


def test_kept_cells_stay_beside_the_new_ones_marked_with_their_command(tmp_path):
    done = run(tmp_path, earlier_file(tmp_path))
    assert done.returncode == 0, done.stderr
    markdown = (tmp_path / "new.md").read_text()
    assert f"| {CONDITION} | zigzag |" in markdown
    assert f"| {CONDITION} | surge-cast [k] | 1/1 | 77 ± 0 |" in markdown
    assert "`python scripts/beyond_paper.py --methods surge-cast`" in markdown
    cells = json.loads((tmp_path / "new.json").read_text())["cells"]
    assert [c["method"] for c in cells] == ["zigzag", "surge-cast"]
    assert cells[1]["command"] == "python scripts/beyond_paper.py --methods surge-cast"


def test_cells_of_other_trials_are_refused_naming_both(tmp_path):
    done = run(tmp_path, earlier_file(tmp_path, episodes=50))
    assert done.returncode != 0
    assert "50 trials from seed 500; this run uses 1 from seed 500" in done.stderr
