"""scripts/compare_validations.py: paired differences of two validations, over all trials or the first N per cell."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def write(path: Path, model: str, cells: dict[str, list[int]]) -> Path:
    path.write_text(json.dumps({"models": [{"model": model, "cells": {k: {"outcomes": v} for k, v in cells.items()}}]}))
    return path


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "compare_validations.py"), *map(str, args)],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)


def test_first_n_pairs_a_shorter_run_with_the_start_of_a_longer_one(tmp_path):
    short = write(tmp_path / "a.json", "A", {"zeta = 2": [1, 1], "zeta = 2, wind +20 deg": [1, 0]})
    long = write(tmp_path / "b.json", "B", {"zeta = 2": [0, 1, 1, 1], "zeta = 2, wind +20 deg": [0, 0, 1, 1]})
    refused = run(short, "A", long, "B")
    assert refused.returncode != 0 and "different protocols" in refused.stderr
    proc = run(short, "A", long, "B", "--first", "2")
    assert proc.returncode == 0, proc.stderr
    # A: 3 of the 4 paired trials; B's first two trials of each cell: 1.
    assert "3 - 1 = +2 successes over 4 paired trials" in proc.stdout
    too_many = run(short, "A", long, "B", "--first", "3")
    assert too_many.returncode != 0 and "hold fewer trials" in too_many.stderr
    assert "must be a whole number" in run(short, "A", long, "B", "--first", "0").stderr


def test_by_zeta_splits_the_difference_by_turbulence_over_its_wind_cells(tmp_path):
    a = write(tmp_path / "a.json", "A", {"zeta = 2": [1, 1], "zeta = 6": [0, 0], "zeta = 6, wind +20 deg": [1, 0]})
    b = write(tmp_path / "b.json", "B", {"zeta = 2": [0, 1], "zeta = 6": [1, 1], "zeta = 6, wind +20 deg": [1, 1]})
    proc = run(a, "A", b, "B", "--by-zeta")
    assert proc.returncode == 0, proc.stderr
    assert "A - B: 3 - 5 = -2 successes over 6 paired trials" in proc.stdout
    assert "zeta = 2: 2 - 1 = +1 successes over 2 paired trials" in proc.stdout
    assert "zeta = 6: 1 - 4 = -3 successes over 4 paired trials" in proc.stdout  # both wind cells of zeta 6
