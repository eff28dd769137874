"""``sb3_plume finetune``: DAgger then RL in one folder, from the installed package's defaults, with its record."""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from pathlib import Path

import torch as th
from test_train_cli import ENV

from sb3_plume.recurrent_td3 import RecurrentTD3

TINY = ["--iterations", "1", "--episodes", "2", "--steps", "2", "--max-episode-seconds", "60", "--rl-episodes", "3",
        "--no-progress"]


def finetune(cwd: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    done = subprocess.run([sys.executable, "-m", "sb3_plume", "finetune", *args], capture_output=True, text=True,
                          env=ENV, timeout=300, cwd=cwd)
    if check and done.returncode != 0:
        raise AssertionError(f"finetune failed ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    return done


def test_finetune_runs_dagger_then_rl_from_an_empty_folder_and_records_every_option(tmp_path: Path) -> None:
    finetune(tmp_path, "--out", "run", *TINY)
    record = json.loads((tmp_path / "run" / "finetune.json").read_text())
    words = shlex.split(record["command"])
    assert words[:4] == ["sb3_plume", "finetune", "--out", "run"]
    for option in ("--expert-kwargs", "--zeta-range", "--exit-weight", "--rl-config", "--rl-warmup-fraction"):
        assert option in words
    student = RecurrentTD3.load(tmp_path / "run" / "dagger" / "model.zip", device="cpu")
    tuned = RecurrentTD3.load(tmp_path / record["model"], device="cpu")
    # The RL job started from the DAgger student's actor and keeps it as its anchor.
    assert all(th.equal(tuned._anchor_weights[k], v) for k, v in student.actor.state_dict().items())
    assert tuned.privileged_state_dim == 7 and student.privileged_state_dim == 0
    run = json.loads((tmp_path / "run" / "rl" / "run.json").read_text())
    assert run["settings"]["init_from"] == "run/dagger/model.zip"


def test_finetune_from_a_given_student_skips_dagger_and_bad_values_are_one_line(tmp_path: Path) -> None:
    finetune(tmp_path, "--out", "run", "--student", "pretrained:rtd3_dagger_plume", *TINY)
    assert not (tmp_path / "run" / "dagger").exists()
    assert json.loads((tmp_path / "run" / "finetune.json").read_text())["dagger_seconds"] is None
    bad = finetune(tmp_path, "--out", "other", "--rl-episodes", "0", check=False)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert "--rl-episodes 0: must be a number of episodes >= 1" in bad.stderr
