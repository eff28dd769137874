"""scripts/tune_navigator.py and scripts/dagger_navigator.py as a user runs them: results written, bad input refused."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def run_script(name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "scripts" / name), *args], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)


def test_tune_navigator_keeps_the_better_setting_and_writes_every_one_tried(tmp_path):
    out = tmp_path / "tuning.md"
    # The defaults first, then each listed value; the best by the stated rule (successes, then mean time).
    proc = run_script("tune_navigator.py", "--method", "surge-cast", "--param", "wall_margin", "6", "--zetas", "5",
                      "--episodes", "6", "--workers", "1", "--source", "10", "-40", "--seed", "3", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.with_suffix(".json").read_text())
    assert [entry["setting"] for entry in data["tried"]] == [{}, {"wall_margin": 6.0}]
    best = max(data["tried"], key=lambda e: (e["successes"], -e["mean_time"]))
    assert data["best"] == best["setting"]
    assert "| defaults |" in out.read_text() and "| wall_margin=6 |" in out.read_text()


@pytest.mark.parametrize(("script", "args", "message"), [
    ("tune_navigator.py", ["--param", "lost_time", "abc"], "'abc' is not a number"),
    ("tune_navigator.py", ["--param", "wall_margin", "90"], "wall_margin=90.0 m must be None or lie in"),
    ("tune_navigator.py", ["--param", "lost_time", "2", "--start", "foo"], "must be NAME=VALUE"),
    ("dagger_navigator.py", ["--expert-kwargs", '{"wall": 3}'], "unexpected keyword argument 'wall'"),
    ("dagger_navigator.py", ["--self-imitation-rounds", "1", "--noise-std", "0"], "noise_std=0.0 must be in"),
    ("dagger_navigator.py", ["--no-dagger"], "--no-dagger needs --init"),
])
def test_bad_input_is_one_line_naming_the_value(tmp_path, script, args, message):
    proc = run_script(script, *args, "--out", str(tmp_path / "out.md" if script.startswith("tune") else tmp_path))
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr and message in proc.stderr, proc.stderr
