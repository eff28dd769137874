"""The validation protocol's runs in parts: ``--first-trial`` runs the rest of a shorter run, and
research/scripts/join_validations.py joins the two into what one run of all the trials gives."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sb3_plume.cli.main import main
from sb3_plume.experiments.evaluation import trial_seeds
from sb3_plume.experiments.validation import join_validations

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = '{"wall_margin": 6}'


def validate(out: Path, episodes: int, *extra: str) -> dict:
    code = main(["validate", NAVIGATOR, "--method", "surge-cast", "--zetas", "2", "--wind-angles", "0", "20",
                 "--episodes", str(episodes), "--workers", "1", "--out", str(out), *extra])
    assert code == 0
    return json.loads(out.with_suffix(".json").read_text())


def test_trial_seeds_from_a_later_trial_are_the_tail_of_the_longer_sequence():
    spawned = [int(c.generate_state(1)[0]) for c in np.random.SeedSequence(20000).spawn(8)]
    assert trial_seeds(20000, 8) == spawned
    assert trial_seeds(20000, 3, first=5) == spawned[5:]


def test_a_run_completed_later_and_joined_equals_one_run_of_all_trials(tmp_path):
    whole = validate(tmp_path / "whole.md", 4)
    first = validate(tmp_path / "first.md", 3)
    assert first["protocol"]["first_trial"] == 0
    rest = validate(tmp_path / "rest.md", 1, "--first-trial", "3")
    assert rest["protocol"]["first_trial"] == 3
    assert "trials 3 to 3 of every cell" in (tmp_path / "rest.md").read_text()
    joined_md = tmp_path / "joined.md"
    script = ROOT / "research" / "scripts" / "join_validations.py"
    proc = subprocess.run([sys.executable, str(script), str(tmp_path / "first.json"),
                           str(tmp_path / "rest.json"), "--out", str(joined_md)],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    joined = json.loads(joined_md.with_suffix(".json").read_text())
    for name, cell in whole["models"][0]["cells"].items():
        got = joined["models"][0]["cells"][name]
        assert got["outcomes"] == cell["outcomes"] and got["successes"] == cell["successes"]
        assert got["episodes"] == 4
        if cell["mean_search_time"] is None:
            assert got["mean_search_time"] is None
        else:
            assert got["mean_search_time"] == pytest.approx(cell["mean_search_time"])
    assert "4 trials per cell" in joined_md.read_text()


def test_join_refuses_runs_that_do_not_follow_each_other():
    def run(first_trial, episodes, model="M", seed=20000):
        return {"protocol": {"zetas": [2.0], "wind_angles": [0.0], "episodes": episodes, "seed": seed, "source": None,
                             "first_trial": first_trial},
                "models": [{"model": model, "cells": {"zeta = 2": {"successes": 1, "episodes": episodes,
                                                                   "mean_search_time": 100.0, "diverged": 0,
                                                                   "outcomes": [1] + [0] * (episodes - 1)}}}]}
    with pytest.raises(ValueError, match="the first file holds trials 0 to 2, the second starts at trial 4"):
        join_validations(run(0, 3), run(4, 2))
    with pytest.raises(ValueError, match="different models"):
        join_validations(run(0, 3), run(3, 2, model="N"))
    with pytest.raises(ValueError, match="different trial seeds: seed 20000 and 1"):
        join_validations(run(0, 3), run(3, 2, seed=1))
    old_file = {"models": run(0, 3)["models"]}  # written before the protocol record was kept
    assert join_validations(old_file, run(3, 2))["models"][0]["cells"]["zeta = 2"]["outcomes"] == [1, 0, 0, 1, 0]


def test_a_negative_first_trial_is_refused(tmp_path, capsys):
    code = main(["validate", NAVIGATOR, "--method", "surge-cast", "--first-trial", "-1", "--out",
                 str(tmp_path / "v.md")])
    assert code == 2 and "--first-trial -1: must be a trial number >= 0" in capsys.readouterr().err


def test_a_joined_file_joined_again_names_every_command_that_made_its_trials():
    def run(first_trial, episodes):
        return {"command": f"validate --first-trial {first_trial}",
                "protocol": {"zetas": [2.0], "wind_angles": [0.0], "episodes": episodes, "seed": 20000, "source": None,
                             "first_trial": first_trial},
                "models": [{"model": "M", "cells": {"zeta = 2": {"successes": 1, "episodes": episodes,
                                                                 "mean_search_time": 100.0, "diverged": 0,
                                                                 "outcomes": [1] + [0] * (episodes - 1)}}}]}
    twice = join_validations(join_validations(run(0, 2), run(2, 2)), run(4, 3))
    assert twice["commands"] == ["validate --first-trial 0", "validate --first-trial 2", "validate --first-trial 4"]
    assert twice["models"][0]["cells"]["zeta = 2"]["outcomes"] == [1, 0, 1, 0, 1, 0, 0]


def test_validate_with_its_default_out_writes_into_an_empty_current_folder(tmp_path, monkeypatch):
    """A user's first ``sb3_plume validate MODEL`` runs from wherever they are: no results/ folder needed."""
    monkeypatch.chdir(tmp_path)
    assert main(["validate", NAVIGATOR, "--method", "surge-cast", "--zetas", "2", "--episodes", "1",
                 "--workers", "1"]) == 0
    assert "Chosen" in (tmp_path / "validation.md").read_text()
    assert json.loads((tmp_path / "validation.json").read_text())["chosen"] == NAVIGATOR
    nested = tmp_path / "new" / "folder" / "v.md"
    assert main(["validate", NAVIGATOR, "--method", "surge-cast", "--zetas", "2", "--episodes", "1",
                 "--workers", "1", "--out", str(nested)]) == 0 and nested.is_file()
